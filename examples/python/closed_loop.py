"""Closed loop from Python: sbmpc.run on the 20 loop-2d scenarios (current, hidden and moving obstacles).

Usage: closed_loop.py [--out closed_loop.png] [--expect-goal-reached N]  (PYTHONPATH=<build>/python)
"""
import argparse, collections, json, pathlib, statistics, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import sbmpc

DATA = pathlib.Path(__file__).resolve().parents[2] / "tests" / "data" / "scenarios" / "loop-2d"
ap = argparse.ArgumentParser(description=__doc__)
ap.add_argument("--out", default="closed_loop.png")
ap.add_argument("--expect-goal-reached", type=int, help="exit 1 unless exactly this many runs reach the goal")
args = ap.parse_args()

files = sorted(DATA.glob("*.json"))
runs = [sbmpc.run(f) for f in files]
ends = collections.Counter(r.status for r in runs)
docs = [r.to_dict() for r in runs]
print(f"{ends['goal_reached']}/{len(runs)} goal_reached {dict(ends)}; mean path "
      f"{statistics.mean(d['path_length'] for d in docs):.2f} m, least clearance "
      f"{min(d['min_clearance'] for d in docs):.3g} m, {sum(len(d['replans']) for d in docs)} controller steps")

scenario, run = json.loads(files[0].read_text()), runs[0]
fig, ax = plt.subplots(figsize=(6, 6))
for o in scenario["obstacles"]:
    style = dict(fill=False, ls="--", color="0.4") if o.get("hidden") else dict(color="0.6")
    ax.add_patch(plt.Circle(o["center"], o["radius"], **style))
    if "velocity" in o:
        ax.arrow(*o["center"], *(5 * v for v in o["velocity"]), color="r", width=0.05)
ax.add_patch(plt.Circle(scenario["goal"]["position"], scenario["goal"]["radius"], fill=False, color="g"))
ax.plot(run.trajectory[:, 0], run.trajectory[:, 1], "b-", label=f"plant, {run.status}, {run.times[-1]:.0f} s")
ax.set(aspect="equal", xlim=(-1, 22), ylim=(-1, 22), xlabel="x [m]", ylabel="y [m]",
       title=f"{files[0].name}: dashed = hidden until sensed, red = moving")
ax.legend(loc="lower right")
fig.tight_layout()
fig.savefig(args.out, dpi=80)
print("wrote", args.out)
sys.exit(0 if args.expect_goal_reached in (None, ends["goal_reached"]) else 1)
