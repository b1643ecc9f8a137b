"""Python-side measurements quoted in the README ("Python"):

1. PythonModel against the same model in C++: Kinematic2D's eq. 4.1 written in
   Python, planning the Table 4.3 base scenario (table-4.3/000.json) with both
   through sbmpc.Planner; the plans must be identical. Median of --repeat runs
   of the thread's CPU time.
2. GIL release: the 100 Table 4.3 scenarios planned by sbmpc.plan in one
   thread, then split over two threads; speedup = one-thread time / two-thread
   time, median of --repeat rounds.

Usage: PYTHONPATH=<build>/python /usr/bin/python3 benchmarks/python/bench_python.py [--repeat 5]
"""
import argparse
import json
import math
import os
import pathlib
import statistics
import threading
import time

import numpy as np

import sbmpc

DATA = pathlib.Path(__file__).resolve().parents[2] / "tests" / "data" / "scenarios" / "table-4.3"


def k2d(x, u):
    return (u[0] * math.cos(x[2]), u[0] * math.sin(x[2]), u[1])


def timed(f):
    t0 = time.perf_counter()
    out = f()
    return time.perf_counter() - t0, out


def timed_cpu(f):
    """(wall, process CPU time) of f()."""
    t0, c0 = time.perf_counter(), time.process_time()
    f()
    return time.perf_counter() - t0, time.process_time() - c0


def python_model_ratio(repeat):
    s = json.loads((DATA / "000.json").read_text())
    world = sbmpc.World(2)
    for o in s["obstacles"]:
        world.add(sbmpc.Sphere(o["center"], o["radius"]))
    cpp = sbmpc.Kinematic2D()
    py = sbmpc.PythonModel(3, 2, 2, derivative=k2d, state_bounds=cpp.default_state_bounds(),
                           input_bounds=cpp.default_input_bounds())
    times = {}
    plans = {}
    for name, model in (("C++ Kinematic2D", cpp), ("PythonModel", py)):
        planner = sbmpc.Planner(model, world)
        p = sbmpc.default_problem(model, s["start"]["state"], s["goal"]["position"], s["goal"]["radius"])
        runs = []
        for _ in range(repeat):  # CPU time of this (single) thread: less sensitive to other load than wall time
            c0 = time.thread_time()
            r = planner.plan(p)
            runs.append((time.thread_time() - c0, r))
        times[name] = statistics.median(t for t, _ in runs)
        plans[name] = runs[-1][1]
    a, b = plans.values()
    identical = a.cost == b.cost and a.expansions == b.expansions and np.array_equal(a.trajectory, b.trajectory)
    ratio = times["PythonModel"] / times["C++ Kinematic2D"]
    print(f"table-4.3/000 ({a.expansions} expansions), CPU time: C++ {1e3 * times['C++ Kinematic2D']:.2f} ms, "
          f"PythonModel {1e3 * times['PythonModel']:.1f} ms -> {ratio:.0f}x slower; plans identical: {identical}")
    return identical


def thread_speedup(repeat):
    files = sorted(DATA.glob("*.json"))
    scenarios = [sbmpc.load_scenario(f) for f in files]  # parsed once: only planning is timed

    def plan_all(items):
        for s in items:
            sbmpc.plan(s)

    def two_threads():
        ts = [threading.Thread(target=plan_all, args=(scenarios[k::2],)) for k in (0, 1)]
        for t in ts:
            t.start()
        for t in ts:
            t.join()

    one, two = [], []
    for _ in range(repeat):
        one.append(timed_cpu(lambda: plan_all(scenarios)))
        two.append(timed_cpu(two_threads))
    t1, t2 = statistics.median(w for w, _ in one), statistics.median(w for w, _ in two)
    # Cores the process actually got (CPU time / wall time): on a machine busy with other
    # work the two threads cannot get more than the share left over, whatever the GIL does.
    c1 = statistics.median(c / w for w, c in one)
    c2 = statistics.median(c / w for w, c in two)
    print(f"{len(files)} Table 4.3 plans: one thread {1e3 * t1:.0f} ms ({c1:.2f} cores used), two threads "
          f"{1e3 * t2:.0f} ms ({c2:.2f} cores used) -> speedup {t1 / t2:.2f} (cpu_count {os.cpu_count()}, "
          f"load average {os.getloadavg()[0]:.1f})")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    ok = python_model_ratio(args.repeat)
    thread_speedup(args.repeat)
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
