"""The one simulated clock of a domain (vla_plant.lockstep), stepped with a fake wall clock."""

import pytest

from vla_plant.lockstep import LockstepClock

PLANTS = ('/ea01/plant', '/ea02/plant', '/ea03/plant')


def test_advances_only_when_every_plant_answered():
    c = LockstepClock(PLANTS, 0.02, 100.0, timeout_s=5.0)
    assert not c.due(0.0)                       # nothing published yet
    c.published(0.0)
    c.answer('/ea01/plant', 100.0)
    c.answer('/ea02/plant', 100.0)
    assert not c.due(0.1) and c.missing() == ['/ea03/plant']
    c.answer('/ea03/plant', 99.98)               # an old answer does not count
    assert not c.due(0.1)
    c.answer('/ea03/plant', 100.0)
    assert c.due(0.1)
    assert c.advance() == pytest.approx(100.02)
    assert c.late == [] and not c.due(0.1)      # the new tick is not out yet
    c.published(0.1)
    assert c.missing() == list(PLANTS)


def test_a_dead_plant_delays_the_others_by_the_timeout_only():
    c = LockstepClock(PLANTS, 0.02, 0.0, timeout_s=2.0)
    c.published(10.0)
    for p in PLANTS[:2]:
        c.answer(p, 0.0)
    assert not c.due(11.9)
    assert c.due(12.0)
    c.advance()
    assert c.late == ['/ea03/plant']


def test_unknown_answers_are_ignored_and_pacing_holds():
    c = LockstepClock(PLANTS[:1], 0.02, 0.0, timeout_s=5.0, max_real_time_factor=1.0)
    c.published(0.0)
    c.answer('/intruder/plant', 0.0)
    assert c.missing() == ['/ea01/plant']
    c.answer('/ea01/plant', 0.0)
    assert not c.due(0.019)                     # 0.02 s of sim time needs 0.02 s of wall
    assert c.due(0.02)


@pytest.mark.parametrize('bad', [dict(participants=()), dict(period_s=0.0),
                                 dict(timeout_s=-1.0), dict(max_real_time_factor=float('nan')),
                                 dict(start_s=float('inf'))],
                         ids=['no-plants', 'zero-period', 'negative-timeout', 'nan-pace',
                              'inf-start'])
def test_bad_parameters_are_refused(bad):
    kw = dict(participants=PLANTS, period_s=0.02, start_s=0.0)
    kw.update(bad)
    with pytest.raises(ValueError):
        LockstepClock(**kw)
