"""Typed access: models, World, Settings, Problem, Planner (plan / on_world_changed / replan), Controller."""
import math

import numpy as np
import pytest

import sbmpc
from conftest import TABLE_4_3, euler_replay, kinematic2d_derivative, load_json


def point_segment_distance(p, a, b):
    ab = b - a
    t = 0.0 if not ab.any() else np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0)
    return np.linalg.norm(a + t * ab - p)


def min_distance_to(trajectory_xy, centre):
    return min(point_segment_distance(centre, a, b) for a, b in zip(trajectory_xy[:-1], trajectory_xy[1:]))


# ---------------------------------------------------------------- models

def test_model_dimensions_and_dynamics():
    k = sbmpc.Kinematic2D()
    assert (k.state_dim, k.input_dim, k.position_dim, k.name) == (3, 2, 2, "kinematic2d")
    x, u = np.array([1.0, 2.0, 0.3]), np.array([1.5, -0.1])
    np.testing.assert_allclose(k.derivative(x, u), kinematic2d_derivative(x, u), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(k.position(x), x[:2])
    lo, hi = k.default_state_bounds()
    np.testing.assert_allclose(lo, [-5, -5, -2 * math.pi])
    np.testing.assert_allclose(k.default_input_bounds()[1], [2.0, math.radians(15)])
    s = k.default_settings()
    assert s.branching == 10 and s.integrator == "euler"
    np.testing.assert_array_equal(s.grid_resolution, [0.1, 0.1, 0.0])
    with pytest.raises(ValueError, match="^x: expected 3 numbers, got 2"):
        k.derivative([1.0, 2.0], u)

    k3 = sbmpc.Kinematic3D()
    assert (k3.state_dim, k3.input_dim, k3.position_dim) == (6, 6, 3)
    r = sbmpc.Kinematic3D.rotation(0.1, -0.2, 0.7)
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-14)
    # At zero angles the body velocities are the world velocities.
    np.testing.assert_allclose(k3.derivative(np.zeros(6), [1, 0.1, -0.1, 0, 0, 0])[:3], [1, 0.1, -0.1], atol=1e-15)
    assert k3.valid(np.zeros(6)) and not k3.valid([0, 0, 0, 0, math.radians(86), 0])
    assert sbmpc.Kinematic3D.default_settings(k3).branching == 25

    full = sbmpc.NpsAuv2Full()
    np.testing.assert_allclose(full.inverse_mass @ sbmpc.NpsAuv2Full.mass_matrix(), np.eye(6), atol=1e-10)
    assert (full.state_dim, full.input_dim, full.position_dim) == (12, 5, 3)
    rounded = sbmpc.NpsAuv2Full(sbmpc.NpsAuv2Full.mss_rounded_inverse_mass())
    assert rounded.inverse_mass[0, 0] == 1.662e-4
    with pytest.raises(ValueError, match="inverse_mass"):
        sbmpc.NpsAuv2Full(np.eye(3))
    assert full.input_sampling.sampled == [True] * 5

    dec = sbmpc.NpsAuv2Decoupled()
    assert dec.input_sampling.sampled == [True, True, False, False, True]
    x = np.zeros(12)
    x[0] = 1.0
    n = np.array([0, 0, 0, 0, 1000.0])
    p = dec.params
    # Eq. 2.27 written here: u' = -alpha u|u| + alpha beta n|n|.
    assert dec.derivative(x, n)[0] == pytest.approx(-p.alpha + p.alpha * p.beta() * 1000.0**2, rel=1e-14)
    p.alpha *= 2
    faster = sbmpc.NpsAuv2Decoupled(p)
    assert faster.derivative(x, n)[0] == pytest.approx(2 * dec.derivative(x, n)[0], rel=1e-14)
    assert dec.default_settings().control_period == 10.0


# ---------------------------------------------------------------- world

def test_world_obstacles_and_queries():
    w = sbmpc.World(2, vehicle_radius=0.1)
    a = w.add(sbmpc.Sphere([5.0, 5.0], 1.0))
    b = w.add(sbmpc.Box(center=[10.0, 0.0], size=[4.0, 1.0], yaw=math.pi / 2))  # 1 wide in x, 4 long in y
    c = w.add(sbmpc.Polygon([(20, 0), (22, 0), (22, 2), (21, 1), (20, 2)]))   # non-convex, notch at the top
    assert len(w) == 3 and a in w and (a, b, c) == (0, 1, 2)
    assert not w.point_free([5.0, 6.05]) and w.point_free([5.0, 6.15])      # radius 1 + vehicle 0.1
    assert not w.point_free([10.0, 1.9]) and w.point_free([11.0, 0.0])      # the yawed box
    assert w.point_free([21.0, 1.5]) and not w.point_free([20.5, 1.5])      # inside the notch / inside the polygon
    assert not w.segment_free([0.0, 5.0], [10.0, 5.0]) and w.segment_free([0.0, 7.0], [10.0, 7.0])
    assert w.point_free_fcl([5.0, 6.15]) and not w.segment_free_fcl([0.0, 5.0], [10.0, 5.0])
    lo, hi = w.bounds(a)
    np.testing.assert_allclose(lo[:2], [3.9, 3.9]) and np.testing.assert_allclose(hi[:2], [6.1, 6.1])
    assert isinstance(w.obstacle(b), sbmpc.Box) and w.obstacle(b).yaw == pytest.approx(math.pi / 2)
    w.remove(a)
    assert a not in w and w.point_free([5.0, 5.0])
    with pytest.raises(IndexError):
        w.remove(a)
    with pytest.raises(ValueError, match="^radius: must be >= 0"):
        w.add(sbmpc.Sphere([0, 0], -1.0))
    with pytest.raises(ValueError, match="^type"):
        w.add(sbmpc.Heightmap(origin=(0, 0), cell=1.0, depths=[[0, 0], [0, 0]]))
    with pytest.raises(ValueError, match="^center: expected 2 or 3 numbers"):
        sbmpc.Sphere([1.0], 1.0)
    assert len(w) == 2

    w3 = sbmpc.World(3)
    t = w3.add(sbmpc.Heightmap(origin=(0, 0), cell=1.0, depths=[[-10, -10], [-10, -8]]))
    assert not w3.point_free([0.5, 0.5, -9.9]) and w3.point_free([0.5, 0.5, -8.0])
    assert w3.obstacle(t).height(1.0, 1.0) == -8.0
    with pytest.raises(ValueError, match=r"^depths\[1\]"):
        w3.add(sbmpc.Heightmap(origin=(0, 0), cell=1.0, depths=[[0, 0], [0]]))


# ---------------------------------------------------------------- planner

def world_of(scenario):
    w = sbmpc.World(2, scenario.get("vehicle", {}).get("radius", 0.0))
    for o in scenario["obstacles"]:
        assert o["type"] == "sphere"
        w.add(sbmpc.Sphere(o["center"], o["radius"]))
    return w


def problem_of(model, scenario):
    p = sbmpc.default_problem(model, scenario["start"]["state"], scenario["goal"]["position"],
                              scenario["goal"]["radius"])
    p.state_bounds = (np.array(scenario["state_bounds"]["min"]), np.array(scenario["state_bounds"]["max"]))
    p.input_bounds = (np.array(scenario["input_bounds"]["min"]), np.array(scenario["input_bounds"]["max"]))
    return p


def test_typed_planner_equals_the_file_path():
    path = TABLE_4_3 / "004.json"
    s = load_json(path)
    model = sbmpc.Kinematic2D()
    planner = sbmpc.Planner(model, world_of(s))
    r = planner.plan(problem_of(model, s))
    f = sbmpc.plan(path)
    assert r.status == f.status == "success"
    assert (r.cost, r.expansions, r.nodes) == (f.cost, f.expansions, f.nodes)
    np.testing.assert_array_equal(r.trajectory, f.trajectory)
    np.testing.assert_array_equal(r.controls, f.controls)
    assert planner.check_invariants() == ""
    assert planner.settings.branching == 10 and planner.node_count() == r.nodes


def test_settings_and_problem_fields():
    s = sbmpc.Settings(branching=20, integrator="rk4", time_limit=1.5)
    assert (s.branching, s.integrator, s.time_limit, s.grid_resolution) == (20, "rk4", 1.5, None)
    assert sbmpc.Settings().control_period == 1.0
    with pytest.raises(TypeError, match="unknown field 'brancing'"):
        sbmpc.Settings(brancing=3)
    with pytest.raises(ValueError, match="^integrator"):
        s.integrator = "leapfrog"
    model = sbmpc.Kinematic2D()
    w = sbmpc.World(2)
    with pytest.raises(ValueError, match=r"^settings\.grid_resolution: expected 3 numbers, got 2"):
        sbmpc.Planner(model, w, sbmpc.Settings(grid_resolution=[0.1, 0.1]))
    planner = sbmpc.Planner(model, w)
    with pytest.raises(ValueError, match=r"^problem\.start: expected 3 numbers, got 2"):
        planner.plan(sbmpc.Problem(start=[0, 0], goal_position=[1, 1]))
    with pytest.raises(ValueError, match="^start: expected 3"):
        sbmpc.default_problem(model, [0, 0], [5, 5])
    w.add(sbmpc.Sphere([0, 0], 1.0))
    with pytest.raises(sbmpc.ProblemError, match=r"^start\.state"):
        planner.plan(sbmpc.default_problem(model, [0, 0, 0], [5, 5]))
    with pytest.raises(sbmpc.ProblemError, match=r"^branching"):
        sbmpc.Planner(model, w, sbmpc.Settings(branching=0))
    with pytest.raises(TypeError, match="^model: expected a model"):
        sbmpc.Planner("kinematic2d", w)
    with pytest.raises(TypeError, match="^world"):
        sbmpc.Planner(model, None)


def test_refinement_settings_reach_the_search():
    # Table 4.4's 021 has no path in its B = 10 graph; refining on a stall solves it
    # in a few thousand expansions instead of flooding 107 k first.
    s = sbmpc.Settings(max_refinements=3, stall_expansions=1000)
    assert (s.max_refinements, s.stall_expansions) == (3, 1000)
    assert (sbmpc.Settings().max_refinements, sbmpc.Settings().stall_expansions) == (5, 0)
    doc = load_json(TABLE_4_3.parent / "table-4.4" / "021.json")
    doc["planner"]["stall_expansions"] = 1000
    doc["planner"]["time_limit"] = 0
    r = sbmpc.plan(doc)
    assert r.status == "success" and r.refinements >= 1 and r.expansions < 10000
    with pytest.raises(sbmpc.ProblemError, match="^max_refinements"):
        sbmpc.Planner(sbmpc.Kinematic2D(), sbmpc.World(2), sbmpc.Settings(max_refinements=31))


def test_world_change_and_replan_avoid_a_new_obstacle():
    model = sbmpc.Kinematic2D()
    world = sbmpc.World(2)
    planner = sbmpc.Planner(model, world)
    problem = sbmpc.default_problem(model, [0, 0, math.pi / 4], [12, 12], 0.5)
    first = planner.plan(problem)
    assert first.status == "success"
    xy = first.trajectory[:, :2]
    centre = xy[len(xy) // 2]          # an obstacle right on the path
    radius = 1.0
    assert min_distance_to(xy, centre) < radius
    oid = world.add(sbmpc.Sphere(centre, radius))
    planner.on_world_changed(world.bounds(oid))
    second = planner.replan()
    assert second.status == "success" and planner.check_invariants() == ""
    assert min_distance_to(second.trajectory[:, :2], centre) > radius
    # Still an executable plan: Euler replay of its controls from the start is its trajectory.
    ref = euler_replay(problem.start, second.controls, second.control_durations, 0.1, kinematic2d_derivative)
    np.testing.assert_allclose(second.trajectory, ref, rtol=0, atol=1e-12)
    # The same obstacle through the cheaper additions-only repair, on a fresh graph.
    world.remove(oid)
    assert planner.plan(problem).cost == first.cost
    oid = world.add(sbmpc.Sphere(centre, radius))
    assert planner.on_obstacles_added(world.bounds(oid)) > 0
    third = planner.replan()
    assert third.status == "success" and min_distance_to(third.trajectory[:, :2], centre) > radius
    # Removing it again and repairing keeps a valid graph and a collision-free plan (states are
    # path-dependent, so the repaired plan need not be the first one).
    world.remove(oid)
    planner.on_world_changed((centre - radius, centre + radius))
    fourth = planner.replan()
    assert fourth.status == "success" and planner.check_invariants() == ""
    xy = fourth.trajectory[:, :2]
    assert all(world.segment_free(a, b) for a, b in zip(xy[:-1], xy[1:]))


def test_without_dormant_edges_the_same_plan_and_a_fresh_replan():
    model = sbmpc.Kinematic2D()
    world = sbmpc.World(2)
    for c in ([4, 3], [7, 8], [3, 9]):
        world.add(sbmpc.Sphere(c, 1.0))
    problem = sbmpc.default_problem(model, [0, 0, math.pi / 4], [12, 12], 0.5)
    assert sbmpc.Settings().keep_dormant_edges is True
    kept = sbmpc.Planner(model, world).plan(problem)
    lean = sbmpc.Planner(model, world, sbmpc.Settings(keep_dormant_edges=False))
    plan = lean.plan(problem)
    assert plan.status == "success" and lean.check_invariants() == ""
    assert (plan.cost, plan.expansions) == (kept.cost, kept.expansions)
    np.testing.assert_array_equal(plan.controls, kept.controls)
    # A world change: the lean planner plans afresh, as a new planner on the changed world does.
    xy = plan.trajectory[:, :2]
    oid = world.add(sbmpc.Sphere(xy[len(xy) // 2], 1.0))
    lean.on_world_changed(world.bounds(oid))
    again = lean.replan()
    fresh = sbmpc.Planner(model, world).plan(problem)
    assert again.status == "success" and (again.cost, again.expansions) == (fresh.cost, fresh.expansions)
    np.testing.assert_array_equal(again.controls, fresh.controls)


def test_planner_keeps_its_world_alive():
    model = sbmpc.Kinematic2D()
    planner = sbmpc.Planner(model, sbmpc.World(2))   # no other reference to the world
    import gc
    gc.collect()
    problem = sbmpc.default_problem(model, [0, 0, 0], [12, 0])
    straight = planner.plan(problem)
    assert straight.status == "success" and planner.world.dimension == 2
    w2 = sbmpc.World(2)
    w2.add(sbmpc.Box([6, 0], [1, 4]))  # a wall across the straight line
    assert not all(w2.point_free(p) for p in straight.trajectory[:, :2])
    planner.bind(w2)
    r = planner.plan(problem)
    assert r.status == "success" and all(w2.point_free(p) for p in r.trajectory[:, :2])


# ---------------------------------------------------------------- controller

def test_controller_step():
    path = TABLE_4_3 / "000.json"
    s = load_json(path)
    model = sbmpc.Kinematic2D()
    problem = problem_of(model, s)
    known = [sbmpc.KnownObstacle(i, sbmpc.Sphere(o["center"], o["radius"])) for i, o in enumerate(s["obstacles"])]
    options = sbmpc.ControllerOptions()
    options.reroot_tolerance = 1e-9  # numpy's Euler below may differ from the library's in the last bit
    ctl = sbmpc.Controller(model, problem, model.default_settings(), vehicle_radius=0.0, options=options)
    lo, hi = problem.input_bounds
    x = np.array(s["start"]["state"])
    modes = []
    for k in range(3):
        c = ctl.step(x, float(k), known)
        assert not c.stuck and c.duration == pytest.approx(1.0)
        assert np.all(c.input >= lo) and np.all(c.input <= hi)
        assert c.status == "success" and c.known_obstacles == len(known)
        modes.append(c.mode)
        # Apply the command exactly (Euler, as the planner predicts): the next step can re-root.
        x = euler_replay(x, [c.input], [c.duration], 0.1, kinematic2d_derivative)[-1]
    assert modes[0] == "fresh" and modes[1:] == ["reroot", "reroot"]
    assert ctl.plan.status == "success" and ctl.plan_start == 2.0
    with pytest.raises(ValueError, match="^measured_state: expected 3 numbers"):
        ctl.step([0, 0], 3.0, known)
    with pytest.raises(ValueError, match="^radius"):
        ctl.step(x, 3.0, [sbmpc.KnownObstacle(99, sbmpc.Sphere([1, 1], -1))])
    with pytest.raises(TypeError, match="PythonModel"):
        pm = sbmpc.PythonModel(3, 2, 2, derivative=kinematic2d_derivative, input_bounds=problem.input_bounds)
        sbmpc.Controller(pm, problem)
    o = sbmpc.ControllerOptions()
    o.replan_budget = 0.1
    o.input_change = [0.5, 0.1]
    assert sbmpc.Controller(model, problem, options=o).options.input_change == [0.5, 0.1]


def test_readme_python_example_runs(monkeypatch):
    """The usage example of the README's "Python" section runs as written (from the source root)."""
    root = TABLE_4_3.parents[3]
    text = (root / "README.md").read_text()
    block = text.split("## Python\n", 1)[1].split("```python\n", 1)[1].split("```", 1)[0]
    monkeypatch.chdir(root)
    env = {}
    exec(compile(block, "README.md", "exec"), env)
    assert env["r"].status == "success" and env["plan"].status == "success"
    assert env["command"].mode == "fresh" and not env["command"].stuck
