"""The GIL is released while the library plans, simulates and runs."""
import sys
import threading
import time

import sbmpc
from conftest import TABLE_4_3


def long_planner():
    """A plan that searches for a while: a wall across the whole space, the goal behind it."""
    model = sbmpc.Kinematic2D()
    world = sbmpc.World(2)
    world.add(sbmpc.Box(center=[12.5, 10.0], size=[100.0, 1.0]))
    settings = model.default_settings()
    settings.grid_resolution = [0.05, 0.05, 0.0]
    settings.max_expansions = 10**9
    settings.time_limit = 0.5
    problem = sbmpc.default_problem(model, [0.0, 0.0, 0.0], [20.0, 20.0], 0.5)
    return sbmpc.Planner(model, world, settings), problem


def counter_advance_during(call):
    """How far a second Python thread counts while call() runs in this one.

    The switch interval is made huge, so this thread is never pre-empted: the
    counter can move between the two reads only if call() releases the GIL
    (the counting thread releases it at every step with sleep(0)).
    """
    count = [0]
    stop = threading.Event()

    def counter():
        while not stop.is_set():
            count[0] += 1
            time.sleep(0)

    old = sys.getswitchinterval()
    t = threading.Thread(target=counter)
    t.start()
    try:
        while count[0] < 100:  # the counter runs
            time.sleep(0.001)
        sys.setswitchinterval(1000.0)
        before = count[0]
        out = call()
        after = count[0]
    finally:
        sys.setswitchinterval(old)
        stop.set()
        t.join()
    return after - before, out


def test_planning_releases_the_gil():
    planner, problem = long_planner()
    advance, r = counter_advance_during(lambda: planner.plan(problem))
    assert r.status in ("no_path", "limit_reached") and r.expansions > 1000
    assert advance > 100, f"the other thread counted {advance} times during a {r.planning_time_s:.3f} s plan"


def test_plan_and_run_of_files_release_the_gil():
    wall = {"format": "sbmpc-scenario/1", "model": "kinematic2d", "start": {"state": [0, 0, 0]},
            "goal": {"position": [20, 20], "radius": 0.5},
            "obstacles": [{"type": "box", "center": [12.5, 10], "size": [100, 1]}],
            "planner": {"grid_resolution": 0.05, "max_expansions": 10**9, "time_limit": 0.5}}
    scenario = sbmpc.load_scenario(wall)  # parsed outside: only planning is measured
    advance, r = counter_advance_during(lambda: sbmpc.plan(scenario))
    assert r.status in ("no_path", "limit_reached") and r.expansions > 1000 and advance > 100
    # A closed loop that keeps searching: 5 steps of 0.1 s budget each, then timeout.
    wall["loop"] = {"max_time": 5, "replan_budget": 0.1, "replan_expansions": 10**9}
    scenario = sbmpc.load_scenario(wall)
    advance, run = counter_advance_during(lambda: sbmpc.run(scenario))
    assert run.status == "timeout" and len(run.to_dict()["replans"]) == 5 and advance > 100


def test_two_planners_in_two_threads_give_the_single_thread_plans():
    files = [TABLE_4_3 / f"{i:03d}.json" for i in range(8)]
    serial = [sbmpc.plan(f) for f in files]
    results = [None] * len(files)

    def work(k):
        for i in range(k, len(files), 2):
            results[i] = sbmpc.plan(files[i])

    threads = [threading.Thread(target=work, args=(k,)) for k in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(serial, results):
        assert (a.cost, a.expansions) == (b.cost, b.expansions)
        assert (a.trajectory == b.trajectory).all()


def test_controller_step_releases_the_gil():
    model = sbmpc.Kinematic2D()
    problem = sbmpc.default_problem(model, [0.0, 0.0, 0.0], [20.0, 20.0], 0.5)
    options = sbmpc.ControllerOptions()
    options.replan_budget = 0.4
    options.replan_expansions = 10**9
    options.retry_branching = 0
    settings = model.default_settings()
    settings.grid_resolution = [0.05, 0.05, 0.0]
    ctl = sbmpc.Controller(model, problem, settings, options=options)
    wall = [sbmpc.KnownObstacle(0, sbmpc.Box(center=[12.5, 10.0], size=[100.0, 1.0]))]
    advance, c = counter_advance_during(lambda: ctl.step(problem.start, 0.0, wall))
    assert c.planned and c.status in ("no_path", "limit_reached") and advance > 100


def test_python_model_planning_in_a_thread_beside_a_cpp_plan():
    """A PythonModel plan (taking the GIL at every derivative) and C++ plans run side by side."""
    import math
    model = sbmpc.Kinematic2D()
    py = sbmpc.PythonModel(3, 2, 2, derivative=lambda x, u: (u[0] * math.cos(x[2]), u[0] * math.sin(x[2]), u[1]),
                           state_bounds=model.default_state_bounds(), input_bounds=model.default_input_bounds())
    problem = sbmpc.default_problem(model, [0.0, 0.0, 0.0], [15.0, 10.0], 0.5)
    world = sbmpc.World(2)
    world.add(sbmpc.Sphere([7.0, 5.0], 2.0))
    expected = sbmpc.Planner(model, world).plan(problem)
    out = {}
    t = threading.Thread(target=lambda: out.setdefault("py", sbmpc.Planner(py, world).plan(problem)))
    t.start()
    cpp = [sbmpc.Planner(model, world).plan(problem) for _ in range(5)]
    t.join()
    for r in cpp + [out["py"]]:
        assert r.status == "success" and r.cost == expected.cost
        assert (r.trajectory == expected.trajectory).all()


def test_planner_queries_during_a_python_model_plan_do_not_deadlock():
    """planner.settings / node_count / bind wait for a plan in another thread without holding the
    GIL, which that plan's Python model needs at every step (else: deadlock; the watchdog exits)."""
    import faulthandler
    import math
    model = sbmpc.Kinematic2D()
    started = threading.Event()

    def f(x, u):
        started.set()
        return (u[0] * math.cos(x[2]), u[0] * math.sin(x[2]), u[1])

    py = sbmpc.PythonModel(3, 2, 2, derivative=f, state_bounds=model.default_state_bounds(),
                           input_bounds=model.default_input_bounds())
    world = sbmpc.World(2)
    world.add(sbmpc.Sphere([7.0, 5.0], 2.0))
    planner = sbmpc.Planner(py, world)
    problem = sbmpc.default_problem(py, [0.0, 0.0, 0.0], [15.0, 10.0], 0.5)
    out = {}
    faulthandler.dump_traceback_later(120, exit=True)
    try:
        t = threading.Thread(target=lambda: out.setdefault("r", planner.plan(problem)))
        t.start()
        started.wait()
        nodes = planner.node_count()   # waits for the plan to finish
        settings = planner.settings
        planner.bind(sbmpc.World(2))
        t.join()
    finally:
        faulthandler.cancel_dump_traceback_later()
    assert out["r"].status == "success" and nodes == out["r"].nodes and settings.branching == 10
    assert planner.node_count() == 0  # bind discarded the graph
