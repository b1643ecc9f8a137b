"""Table 4.3 (Caldwell 2011, sec. 4.1.1) from Python: plan the 100 public scenarios, plot one.

Usage: table_4_3.py [--out table_4_3.png] [--expect-successes N]  (PYTHONPATH=<build>/python)
"""
import argparse, json, pathlib, statistics, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import sbmpc

DATA = pathlib.Path(__file__).resolve().parents[2] / "tests" / "data" / "scenarios" / "table-4.3"
ap = argparse.ArgumentParser(description=__doc__)
ap.add_argument("--out", default="table_4_3.png")
ap.add_argument("--expect-successes", type=int, help="exit 1 unless exactly this many plans succeed")
args = ap.parse_args()

files = sorted(DATA.glob("*.json"))
results = [sbmpc.plan(f) for f in files]
ok = [r for r in results if r.status == "success"]
times = [r.planning_time_s for r in results]
print(f"{len(ok)}/{len(results)} success, mean distance {statistics.mean(r.path_length for r in ok):.2f} m, "
      f"mean cost {statistics.mean(r.cost for r in ok):.2f}, planning time median "
      f"{1e3 * statistics.median(times):.1f} ms, mean {1e3 * statistics.mean(times):.1f} ms "
      f"(dissertation: 100 %, 30.62 m)")

fig, (a, b) = plt.subplots(1, 2, figsize=(11, 5))
scenario, r = json.loads(files[0].read_text()), results[0]
for o in scenario["obstacles"]:
    a.add_patch(plt.Circle(o["center"], o["radius"], color="0.6"))
a.add_patch(plt.Circle(scenario["goal"]["position"], scenario["goal"]["radius"], fill=False, color="g"))
a.plot(r.trajectory[:, 0], r.trajectory[:, 1], "b-", label=f"SBMPO path, {r.path_length:.2f} m")
a.set(aspect="equal", xlim=(-1, 22), ylim=(-1, 22), title=files[0].name, xlabel="x [m]", ylabel="y [m]")
a.legend(loc="lower right")
b.hist([r.path_length for r in ok], bins=20)
b.set(title=f"path length, {len(ok)} successes", xlabel="m", ylabel="scenarios")
fig.tight_layout()
fig.savefig(args.out, dpi=80)
print("wrote", args.out)
sys.exit(0 if args.expect_successes in (None, len(ok)) else 1)
