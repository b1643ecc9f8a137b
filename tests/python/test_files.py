"""File level: sbmpc.plan / simulate / run against the sbmpc command line and independent truths."""
import json
import re

import numpy as np
import pytest

import sbmpc
from conftest import LOOP_2D, TABLE_4_3, euler_replay, kinematic2d_derivative, load_json

TIMING = re.compile(r'"planning_time_s":[^,}]*')


def without_timing(text):
    return TIMING.sub('"planning_time_s":T', text)


@pytest.mark.parametrize("name", ["000.json", "007.json", "042.json"])
def test_plan_equals_cli_result_file(cli, tmp_path, name):
    path = TABLE_4_3 / name
    out = tmp_path / "cli.json"
    cli("plan", path, "-o", out)
    cli_text = out.read_text()
    r = sbmpc.plan(path)
    # The whole document, every digit, except the wall-clock time.
    assert without_timing(r.to_json()) == without_timing(cli_text)
    doc = json.loads(cli_text)
    # The typed attributes say what the document says.
    assert r.status == doc["status"] == "success"
    assert r.scenario == doc["scenario"] and r.model == doc["model"] == "kinematic2d"
    assert r.cost == doc["cost"] and r.path_length == doc["path_length"]
    assert r.expansions == doc["expansions"] and r.nodes == doc["nodes"]
    assert r.integrator == doc["integrator"] and r.integration_step == doc["integration_step"]
    np.testing.assert_array_equal(r.trajectory, np.array([s["state"] for s in doc["trajectory"]]))
    np.testing.assert_array_equal(r.times, np.array([s["t"] for s in doc["trajectory"]]))
    np.testing.assert_array_equal(r.controls, np.array([c["input"] for c in doc["controls"]]))
    np.testing.assert_array_equal(r.control_durations, np.array([c["duration"] for c in doc["controls"]]))
    np.testing.assert_array_equal(r.control_times, np.array([c["t"] for c in doc["controls"]]))
    d = r.to_dict()
    del d["planning_time_s"], doc["planning_time_s"]
    assert d == doc


def test_trajectory_is_the_euler_integral_of_the_controls():
    path = TABLE_4_3 / "003.json"
    s = load_json(path)
    r = sbmpc.plan(path)
    assert r.status == "success"
    dt = s["planner"]["integration_step"]
    ref = euler_replay(s["start"]["state"], r.controls, r.control_durations, dt, kinematic2d_derivative)
    assert r.trajectory.shape == ref.shape == (len(r.times), 3)
    np.testing.assert_allclose(r.trajectory, ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.diff(r.times), dt, rtol=0, atol=1e-9)
    # The last state is in the goal ball; cost of the distance cost = path length here.
    goal = np.array(s["goal"]["position"])
    assert np.linalg.norm(ref[-1, :2] - goal) <= s["goal"]["radius"]
    assert r.path_length == pytest.approx(np.sum(np.linalg.norm(np.diff(ref[:, :2], axis=0), axis=1)), abs=1e-9)


def test_dict_equals_path():
    path = TABLE_4_3 / "011.json"
    a = sbmpc.plan(path)
    b = sbmpc.plan(load_json(path))
    assert without_timing(a.to_json()) == without_timing(b.to_json())
    # numpy arrays inside the dict are accepted (serialised as lists).
    d = load_json(path)
    d["start"]["state"] = np.array(d["start"]["state"])
    c = sbmpc.plan(d)
    np.testing.assert_array_equal(c.trajectory, a.trajectory)


def test_missing_name_is_the_file_stem(tmp_path):
    d = load_json(TABLE_4_3 / "000.json")
    del d["name"]
    f = tmp_path / "unnamed.json"
    f.write_text(json.dumps(d))
    assert sbmpc.plan(f).scenario == "unnamed"
    assert sbmpc.plan(d).scenario == ""


@pytest.mark.parametrize(
    "edit, field",
    [
        (lambda d: d["goal"].__setitem__("radius", -1), "goal.radius"),
        (lambda d: d["obstacles"][2].__setitem__("radius", -0.5), "obstacles[2].radius"),
        (lambda d: d.pop("model"), "model"),
        (lambda d: d["start"].__setitem__("state", [0, 0]), "start.state"),
        (lambda d: d["planner"].__setitem__("integrator", "leapfrog"), "planner.integrator"),
        (lambda d: d["obstacles"][0].__setitem__("center", [0.0, 0.0]), "start.state"),
    ],
)
def test_invalid_scenario_raises_naming_the_field(cli, tmp_path, edit, field):
    d = load_json(TABLE_4_3 / "000.json")
    edit(d)
    with pytest.raises(sbmpc.ScenarioError) as e:
        sbmpc.plan(d)
    assert str(e.value).startswith(field + ":"), str(e.value)
    assert isinstance(e.value, ValueError)
    # The same message as the command line's (exit 2).
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(d))
    p = cli("plan", f, check=False)
    assert p.returncode == 2 and str(e.value) in p.stderr


def test_unknown_fields_warn_or_fail_with_strict():
    d = load_json(TABLE_4_3 / "000.json")
    d["planner"]["brancing"] = 3
    with pytest.warns(sbmpc.ScenarioWarning, match=r"planner\.brancing.*branching"):
        assert sbmpc.plan(d).status == "success"
    with pytest.raises(sbmpc.ScenarioError, match=r"^planner\.brancing"):
        sbmpc.plan(d, strict=True)


def test_bad_arguments():
    with pytest.raises(sbmpc.ScenarioError, match="cannot open"):
        sbmpc.plan("/nonexistent/scenario.json")
    with pytest.raises(TypeError, match="scenario"):
        sbmpc.plan(42)
    with pytest.raises(TypeError, match="controls"):
        sbmpc.simulate(TABLE_4_3 / "000.json", 3.5)


def test_simulate_replays_the_plan_and_matches_cli(cli, tmp_path):
    path = TABLE_4_3 / "005.json"
    plan_file = tmp_path / "plan.json"
    cli("plan", path, "-o", plan_file)
    r = sbmpc.plan(path)
    sims = [sbmpc.simulate(path, r), sbmpc.simulate(path, plan_file), sbmpc.simulate(path, load_json(plan_file))]
    sim_file = tmp_path / "sim.json"
    cli("simulate", path, "--controls", plan_file, "-o", sim_file)
    for s in sims:
        assert s.status == "simulated" and s.violation is None and s.goal_reached is True
        # Replay exactness: the open-loop integration reproduces the search's states bit for bit.
        np.testing.assert_array_equal(s.trajectory, r.trajectory)
        assert s.to_json() == sim_file.read_text()
    assert r.goal_reached is None and r.violation is None


def test_simulate_reports_the_first_violation():
    path = TABLE_4_3 / "000.json"
    controls = {"integrator": "euler", "integration_step": 0.1,
                "controls": [{"t": 0, "duration": 1.0, "input": [1.0, 0.0]},
                             {"t": 1, "duration": 1.0, "input": [5.0, 0.0]}]}
    s = sbmpc.simulate(path, controls)
    assert s.violation == {"t": 1.0, "kind": "input_bounds"}
    assert s.goal_reached is False
    assert s.trajectory.shape == (21, 3)
    assert s.trajectory[-1, 0] == pytest.approx(1.0 + 5.0, abs=1e-12)  # straight ahead, both controls applied
    bad = dict(controls, controls=[{"t": 0, "duration": 1.0, "input": [1.0]}])
    with pytest.raises(sbmpc.ScenarioError, match=r"^controls\[0\]\.input"):
        sbmpc.simulate(path, bad)


def test_run_matches_cli(cli, tmp_path):
    path = LOOP_2D / "000.json"
    out = tmp_path / "run.json"
    p = cli("run", path, "-o", out)
    doc = load_json(out)
    r = sbmpc.run(path)
    d = r.to_dict()
    assert r.status == d["status"] == doc["status"] == "goal_reached" and p.returncode == 0
    assert d["format"] == "sbmpc-run/1"
    np.testing.assert_array_equal(r.trajectory, np.array([s["state"] for s in doc["trajectory"]]))
    np.testing.assert_array_equal(r.times, np.array([s["t"] for s in doc["trajectory"]]))
    np.testing.assert_array_equal(r.controls, np.array([c["input"] for c in doc["controls"]]))
    assert d["path_length"] == doc["path_length"]
    # The plant reached the goal ball.
    s = load_json(path)
    assert np.linalg.norm(r.trajectory[-1, :2] - np.array(s["goal"]["position"])) <= s["goal"]["radius"]


def test_run_needs_max_time():
    d = load_json(LOOP_2D / "000.json")
    del d["loop"]
    with pytest.raises(sbmpc.ScenarioError, match=r"^loop\.max_time"):
        sbmpc.run(d)


def test_docstrings():
    for name in sbmpc.__all__:
        obj = getattr(sbmpc, name)
        if callable(obj):
            assert obj.__doc__ and len(obj.__doc__.strip()) > 20, name
        if isinstance(obj, type):  # every public method and property of the classes
            for key, member in vars(obj).items():
                if not key.startswith("_") and (callable(member) or isinstance(member, property)):
                    assert member.__doc__ and len(member.__doc__.strip()) > 10, f"{name}.{key}"
    assert "sbmpc-result/1" in sbmpc.plan.__doc__ and "ScenarioError" in sbmpc.plan.__doc__
    assert "state_dim = 3" in sbmpc.Kinematic2D.__doc__ and sbmpc.Kinematic2D.state_dim == 3
    assert sbmpc.NpsAuv2Full().input_dim == 5 and sbmpc.Kinematic3D.name == "kinematic3d"
