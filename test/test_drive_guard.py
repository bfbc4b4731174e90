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


def _exchange(g, t_s):
    """One exchange in lockstep: the sample at ``t_s`` goes out, both servos answer it."""
    g.published(round(t_s * 1e9))
    for axis in ('az', 'el'):
        g.command(axis, t_s + 0.002, round(t_s * 1e9))


def test_a_silent_servo_trips_the_watchdog_its_timeout_after_its_last_command():
    g, p = DriveGuard(0.1, 0.3), _plant()
    g.enable(0.0, False, True, True)
    for k in range(5):
        _exchange(g, 0.02 * k)               # last command at 0.082 s
    for k in range(5, 10):                   # samples go out, nothing answers
        g.published(round(0.02 * k * 1e9))
        g.apply(p, 0.02 * k + 0.001)
        g.enable(0.02 * k, False, True, True)
    assert not p.command_lost('az')          # at 0.181 s: 0.099 s since the command
    events = g.apply(p, 0.183)
    assert p.command_lost('az') and p.command_lost('el') and len(events) == 2


def test_a_drive_that_stood_still_blames_no_servo_for_it():
    # the plant's own process stopped 0.15 s (every sample before it answered): on resume
    # no sample is unanswered, so no trip; the next sample unanswered a cycle later trips
    g, p = DriveGuard(0.1, 0.3), _plant()
    g.enable(0.0, False, True, True)
    for k in range(5):
        _exchange(g, 0.02 * k)
    g.enable(0.23, False, True, True)
    assert g.apply(p, 0.23) == [] and not p.command_lost('az')
    g.published(round(0.23 * 1e9))           # the resume sample: its answer is due
    assert g.apply(p, 0.231) == [] and not p.command_lost('az')
    g.published(round(0.25 * 1e9))           # a later one out, the resume sample unanswered
    g.apply(p, 0.25)
    assert p.command_lost('az')
    g.command('az', 0.252, round(0.25 * 1e9))   # answered again: released
    g.apply(p, 0.253)
    assert not p.command_lost('az') and p.command_lost('el')


def test_an_answer_to_an_old_sample_does_not_count_for_a_newer_one():
    g, p = DriveGuard(0.1, 0.3), _plant()
    g.enable(0.0, False, True, True)
    _exchange(g, 0.0)
    g.published(round(0.02 * 1e9))
    g.published(round(0.04 * 1e9))
    g.command('az', 0.15, 0)                 # late answer to the sample at 0
    g.apply(p, 0.26)                         # 0.11 s after it, samples 0.02 on unanswered
    assert p.command_lost('az')


def test_an_answer_to_a_sample_never_published_does_not_disarm_the_watchdog():
    # a command stamped on another clock (wall time against sim time: 1.79e9 against 1.7e9
    # s) answers no sample: silence after it trips the watchdog as before
    g, p, t0 = DriveGuard(0.1, 0.3), _plant(), 1.7e9

    def ns(t):
        return round((t0 + t) * 1e9)
    for k in range(5):
        g.enable(t0 + 0.02 * k, False, True, True)
        g.published(ns(0.02 * k))
        g.command('az', t0 + 0.02 * k + 0.002, ns(0.02 * k))
    g.command('az', t0 + 0.085, round(1.79e9 * 1e9))
    for k in range(5, 30):
        g.published(ns(0.02 * k))
        g.enable(t0 + 0.02 * k, False, True, True)
        g.apply(p, t0 + 0.02 * k + 0.001)
    assert p.command_lost('az')


def test_a_servo_stuck_on_an_old_sample_trips_the_watchdog():
    # it keeps publishing, every command answering the sample at 0.08 s: no answer to the
    # samples after it, and its repeats do not restart the age
    g, p = DriveGuard(0.1, 0.3), _plant()
    for k in range(5):
        g.enable(0.02 * k, False, True, True)
        _exchange(g, 0.02 * k)               # the answer to 0.08 s came at 0.082 s
    for k in range(5, 12):
        g.enable(0.02 * k, False, True, True)
        g.published(round(0.02 * k * 1e9))
        g.command('az', 0.02 * k + 0.002, round(0.08 * 1e9))
        g.command('el', 0.02 * k + 0.002, round(0.02 * k * 1e9))
        g.apply(p, 0.02 * k + 0.003)
    assert p.command_lost('az') and not p.command_lost('el')


def test_after_a_backward_clock_step_the_new_samples_need_answers():
    g, p = DriveGuard(0.1, 0.3), _plant()
    for k in range(5):
        g.enable(10.0 + 0.02 * k, False, True, True)
        _exchange(g, 10.0 + 0.02 * k)
    # the clock steps back 5 s: the servo answers the new samples, then goes silent
    for k in range(5):
        g.enable(5.1 + 0.02 * k, False, True, True)
        _exchange(g, 5.1 + 0.02 * k)
        g.apply(p, 5.1 + 0.02 * k + 0.003)
    assert not p.command_lost('az')
    for k in range(5, 12):
        g.enable(5.1 + 0.02 * k, False, True, True)
        g.published(round((5.1 + 0.02 * k) * 1e9))
        g.apply(p, 5.1 + 0.02 * k + 0.003)
    assert p.command_lost('az') and p.command_lost('el')


def test_a_servo_silent_across_a_backward_clock_step_trips_its_timeout_after_the_step():
    g, p = DriveGuard(0.1, 0.3), _plant()
    for k in range(5):
        g.enable(10.0 + 0.02 * k, False, True, True)
        _exchange(g, 10.0 + 0.02 * k)
    for k in range(8):                       # 5 s back, the servo silent from the step on
        t = 5.1 + 0.02 * k
        g.enable(t, False, True, True)
        g.published(round(t * 1e9))
        g.apply(p, t + 0.003)
        if k <= 4:
            assert not p.command_lost('az')  # 0.083 s after the step: within the timeout
    assert p.command_lost('az') and p.command_lost('el')   # 0.143 s after it


def test_a_servo_stuck_on_a_sample_from_before_a_backward_step_trips_the_watchdog():
    # review finding: after a 5 s step back, the last sample before the step is stamped
    # ahead of every sample out, so a servo stuck repeating it looked like a commander on
    # another clock and restarted the age for 5 s; a commander stamping the present time
    # (on the stepped clock) still keeps it fresh. Guard time runs on (steady) without a step
    g, p = DriveGuard(0.1, 0.3), _plant()
    for k in range(5):
        g.enable(0.02 * k, False, True, True)
        g.published(round((10.0 + 0.02 * k) * 1e9))
        for axis in ('az', 'el'):
            g.command(axis, 0.02 * k + 0.002, round((10.0 + 0.02 * k) * 1e9))
    stuck = round((10.0 + 0.08) * 1e9)
    for k in range(5, 14):
        t = 0.02 * k
        g.enable(t, False, True, True)
        g.published(round((5.0 + t) * 1e9))        # stamps 5 s back
        g.command('az', t + 0.002, stuck)
        g.command('el', t + 0.002, round((5.0 + t + 0.001) * 1e9))   # "now"
        g.apply(p, t + 0.003)
    assert p.command_lost('az') and not p.command_lost('el')
