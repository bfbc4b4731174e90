"""The fault scenarios (src/vla_bringup/scenarios): every one ends in its safe outcome
through the batch, the live-marked ones on the live graph too; the loader refuses a bad
file by name; and the judging catches a safety reaction that is missing."""

import math

import pytest

from vla_bringup import scenario
from vla_bringup.harness import AntennaCores
from vla_plant.drive_guard import DriveGuard

FILES = scenario.scenario_files()
LIVE = [p for p in FILES if scenario.load(p).live]


def test_the_repository_holds_at_least_15_scenarios_covering_every_fault_kind():
    assert len(FILES) >= 15
    scenarios = [scenario.load(p) for p in FILES]
    kinds = {e.kind for sc in scenarios for e in sc.events}
    assert kinds >= set(scenario.EVENT_KINDS)
    parts = {e.target.part for sc in scenarios for e in sc.events if e.kind == 'fault'}
    assert parts >= {'encoder', 'tach', 'current', 'brake', 'supply', 'motor'}
    nodes = {e.target for sc in scenarios for e in sc.events if e.kind in ('kill', 'freeze')}
    assert nodes >= {'supervisor', 'az_servo', 'el_servo', 'plant', 'ephemeris'}
    assert len(LIVE) >= 4


@pytest.mark.parametrize('path', FILES, ids=[p.stem for p in FILES])
def test_each_scenario_ends_in_its_safe_outcome_in_the_batch(path):
    sc = scenario.load(path)
    _, findings = scenario.run_batch(sc)
    assert len(findings) >= sum(len(e.axes) for e in sc.expect) + 2     # + invariants
    failed = [f for f in findings if not f.passed]
    assert not failed, scenario.report(sc, findings, 'batch')


@pytest.mark.parametrize('path', LIVE, ids=[p.stem for p in LIVE])
def test_live_marked_scenarios_end_in_their_safe_outcome_on_the_live_graph(path, tmp_path):
    from vla_bringup.scenario_live import run_live
    sc = scenario.load(path)
    rec, findings = run_live(sc, log_dir=tmp_path)
    assert rec.t_s and rec.t_s[-1] > sc.duration_s - 1.0       # recorded to the end
    failed = [f for f in findings if not f.passed]
    assert not failed, scenario.report(sc, findings, 'live')


def test_the_judging_catches_a_drive_without_its_watchdog(monkeypatch):
    # the plant node's watchdogs removed: a killed servo's drive keeps its last command
    monkeypatch.setattr(DriveGuard, 'apply', lambda self, plant, now_s, wall_s=None: [])
    sc = scenario.load(scenario.scenario_dir() / '13_servo_killed.yaml')
    _, findings = scenario.run_batch(sc)
    braked = [f for f in findings if 'braked: True' in f.what]
    assert braked and not braked[0].passed


@pytest.mark.parametrize('text,why', [
    ('name: x\nduration_s: 5\nstart_deg: {az: 0, el: 40}\ntarget_deg: {az: 0, el: 40}\n'
     'events: []\nexpect: []\ncolour: red\n', 'unknown keys'),
    ('name: x\nduration_s: 5\nstart_deg: {az: 0, el: 40}\ntarget_deg: {az: 0, el: 40}\n'
     'events: [{at_s: 1, fault: "az.encoder:melted"}]\nexpect: []\n', 'melted'),
    ('name: x\nduration_s: 5\nstart_deg: {az: 0, el: 40}\ntarget_deg: {az: 0, el: 40}\n'
     'events: [{at_s: 1, kill: gree}]\nexpect: []\n', 'node'),
    ('name: x\nduration_s: 5\nstart_deg: {az: 0, el: 40}\ntarget_deg: {az: 0, el: 40}\n'
     'events: [{at_s: 1, kill: plant, rogue: az}]\nexpect: []\n', 'one of'),
    ('name: x\nduration_s: 5\nstart_deg: {az: 0, el: 40}\n'
     'events: []\nexpect: []\n', 'target_deg'),
    ('name: x\nduration_s: 5\nstart_deg: {az: 0, el: 40}\ntarget_deg: {az: 0, el: 40}\n'
     'events: []\nexpect: [{axis: az, interlock: gremlins}]\n', 'interlock'),
    ('name: x\nduration_s: .nan\nstart_deg: {az: 0, el: 40}\ntarget_deg: {az: 0, el: 40}\n'
     'events: []\nexpect: []\n', 'finite'),
    ('name: x\nduration_s: 5\nplant: {az.axis_inertia_kg_m2: -5}\nstart_deg: {az: 0, el: 40}\n'
     'target_deg: {az: 0, el: 40}\nevents: []\nexpect: []\n', 'inertia'),
])
def test_a_bad_scenario_file_is_refused_by_name(tmp_path, text, why):
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    with pytest.raises(ValueError, match=why) as err:
        scenario.load(path)
    assert 'bad.yaml' in str(err.value)


def test_a_batch_only_event_is_refused_live():
    from vla_bringup.scenario_live import live_events_supported
    sc = scenario.load(scenario.scenario_dir() / '19_drive_commands_dropped.yaml')
    assert 'batch only' in live_events_supported(sc)


def test_the_harness_freezes_and_kills_nodes_as_processes():
    from vla_plant.params import PlantParams
    cores = AntennaCores(PlantParams.from_dict({'fidelity': 'rigid', 'wind.preset': 'calm'}),
                         0, 0.5, 0.8)
    for _ in range(10):
        cores.sample()
    servo = cores.servos['az']
    cores.kill('az')
    cores.sample()
    assert cores.stepped == ['el']
    cores.resume('az')                     # SIGCONT: the same core carries on
    assert cores.servos['az'] is servo
    cores.kill('az')
    cores.restart('az')                    # a respawn: a new core
    assert cores.servos['az'] is not servo
    with pytest.raises(ValueError, match='node'):
        cores.kill('gree')
    t = cores.t
    cores.kill('plant')
    cores.sample()
    assert cores.t == pytest.approx(t + 0.02) and cores.stepped == ()
    assert math.isfinite(cores.plant.truth().az_axis_rad)
