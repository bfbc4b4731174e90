"""A small sample of the safety fuzz (``make fuzz`` runs 1e5 sequences): no violation, and
the harness does find one when a safety reaction is removed."""

from vla_bringup import fuzz
from vla_plant.plant import AntennaPlant


def test_a_sample_of_random_sequences_keeps_every_invariant():
    res = fuzz.run(60, seed=20261217)
    assert res.sequences == 60 and res.samples > 60 * 20
    assert res.violations == []


def test_the_fuzz_finds_a_drive_that_ignores_the_interlock_chain(monkeypatch):
    # Without the plant's inhibit, a drive left powered by a servo that has not yet seen
    # the new mode keeps its brakes released for a sample: invariant 1 must catch it.
    monkeypatch.setattr(AntennaPlant, 'set_drive_inhibit', lambda self, axis, inhibit: None)
    res = fuzz.run(200, seed=7, stop_at_first=True)
    assert any('brakes' in v for v in res.violations), res.violations
