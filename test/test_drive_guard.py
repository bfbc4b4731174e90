"""The drive's own watchdogs (vla_plant.drive_guard) on the plant core."""

from vla_plant.drive_guard import DriveGuard
from vla_plant.params import PlantParams
from vla_plant.plant import AntennaPlant


def _plant():
    return AntennaPlant(PlantParams.from_dict({'fidelity': 'rigid', 'wind.preset': 'calm'}),
                        seed=0)


def test_nothing_is_enabled_before_the_first_enable():
    g, p = DriveGuard(0.1, 0.3), _plant()
    g.command('az', 0.0)
    g.apply(p, 0.05)
    assert p.drive_inhibited('az') and p.drive_inhibited('el')


def test_an_enable_that_ages_or_says_emergency_off_inhibits():
    g, p = DriveGuard(0.1, 0.3), _plant()
    g.enable(0.0, False, True, False)
    g.apply(p, 0.2)
    assert not p.drive_inhibited('az') and p.drive_inhibited('el')
    events = g.apply(p, 0.31)                   # older than 0.3 s
    assert p.drive_inhibited('az') and any('no drive_enable' in e for e in events)
    g.enable(0.4, True, True, True)             # emergency off beats the axis enables
    g.apply(p, 0.41)
    assert p.drive_inhibited('az') and p.drive_inhibited('el')


def test_in_sim_time_a_fresh_wall_clock_keeps_a_lagging_supervisors_enable():
    g = DriveGuard(0.1, 0.3)
    g.enable(0.0, False, True, True, wall_s=100.0)
    assert g.enable_fresh(1.0, wall_s=100.1)        # 1 s of sim time, 0.1 s of wall time
    assert not g.enable_fresh(1.0, wall_s=100.5)    # old on both clocks: dead
    assert not g.enable_fresh(1.0)                  # live: one clock


def test_the_command_watchdog_sets_the_brakes():
    g, p = DriveGuard(0.1, 0.3), _plant()
    g.enable(0.0, False, True, True)
    g.command('az', 0.0)
    g.apply(p, 0.1)
    assert not p.command_lost('az')
    events = g.apply(p, 0.11)
    assert p.command_lost('az') and any('older than 0.100 s' in e for e in events)
    assert g.apply(p, 0.12) == []                   # each trip said once
