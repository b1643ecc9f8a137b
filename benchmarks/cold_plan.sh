#!/bin/sh
# Cold start of the command line on the Table 4.3 family (issue 13's row "one
# cold `sbmpc plan` in a fresh process vs the warm median, target <= 1.5x"):
# for each public file (tests/data/scenarios/table-4.3) runs
#   SBMPC -q plan FILE -o OUT
# RUNS times, each in a fresh process, and takes each file's median; prints the
# median over the files of
#   cold wall        the whole process's wall time (start-up, parsing, planning,
#                    writing the result, exit), from spawn to reap
#   cold planning    the result file's planning_time_s (the first plan of a fresh
#                    process: a new planner, nothing allocated yet)
#   warm planning    planning_time_s of the same files planned in one process by
#                    `SBMPC -q batch -j 1` (one planner rebound to each file, as
#                    bench_planner's BM_PlanTable43), run RUNS times
#   process floor    the wall time of `SBMPC --help` (loading and starting the
#                    binary, no scenario)
#   spawn floor      the wall time of /bin/true measured the same way (what the
#                    machine and this measurement add to any process)
# and the ratios cold wall / warm planning (the row's figure) and cold planning /
# warm planning. The runs go file by file within each round (round 1 over all
# files, then round 2, ...), so a drift of the machine's speed spreads over all
# files. Timing is done by /usr/bin/python3 (os.posix_spawn, os.wait4,
# time.perf_counter_ns). One file's whole-process wall time can be checked with
# public tools, e.g. `perf stat -r 5 --null SBMPC -q plan FILE -o OUT` (wall) or
# `/usr/bin/time -v SBMPC -q plan FILE -o OUT` (peak memory; wall in 10 ms steps).
# The machine's load average is printed: on a loaded machine quote the ratios,
# not the absolute times.
#
# usage: benchmarks/cold_plan.sh [SBMPC] [RUNS] [N]
#   SBMPC  the command-line binary (default: build/release/sbmpc; a Release build)
#   RUNS   fresh processes per file, and warm batch passes (default 5)
#   N      number of files, the first N in name order (default 100: all)
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
sbmpc=${1:-$root/build/release/sbmpc}
runs=${2:-5}
count=${3:-100}
[ -x "$sbmpc" ] || { echo "cold_plan.sh: no sbmpc binary at $sbmpc (give its path)" >&2; exit 2; }
case $runs$count in *[!0-9]*) echo "cold_plan.sh: RUNS and N must be positive integers" >&2; exit 2 ;; esac
[ "$runs" -ge 1 ] && [ "$count" -ge 1 ] || { echo "cold_plan.sh: RUNS and N must be >= 1" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM

/usr/bin/python3 - "$sbmpc" "$runs" "$count" "$root/tests/data/scenarios/table-4.3" "$tmp" <<'PY'
import glob, json, os, statistics, subprocess, sys, time

sbmpc, runs, count, family, tmp = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4], sys.argv[5]
files = sorted(glob.glob(os.path.join(family, "*.json")))[:count]
if not files:
    sys.exit(f"cold_plan.sh: no scenario files in {family}")
devnull = os.open(os.devnull, os.O_RDWR)
quiet = [(os.POSIX_SPAWN_DUP2, devnull, 0), (os.POSIX_SPAWN_DUP2, devnull, 1), (os.POSIX_SPAWN_DUP2, devnull, 2)]

def run(argv):
    """Wall seconds of one fresh process running argv, and its exit code."""
    t0 = time.perf_counter_ns()
    pid = os.posix_spawn(argv[0], argv, os.environ, file_actions=quiet)
    _, status, _ = os.wait4(pid, 0)
    wall = (time.perf_counter_ns() - t0) * 1e-9
    return wall, os.waitstatus_to_exitcode(status)

def planning_time(path):
    with open(path) as f:
        return json.load(f)["planning_time_s"]

med = statistics.median
load = os.getloadavg()
print(f"cold_plan.sh: {len(files)} table-4.3 files, {runs} runs each, {sbmpc}")
print(f"load average at start: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} ({os.cpu_count()} cores)")

for _ in range(3):  # warm the page cache (binary, libraries), not counted
    run([sbmpc, "--help"])
floor = med([run([sbmpc, "--help"])[0] for _ in range(max(runs, 5) * 4)])
spawn = med([run(["/bin/true"])[0] for _ in range(max(runs, 5) * 4)]) if os.access("/bin/true", os.X_OK) else float("nan")

# Warm: each batch pass plans every file in one process, one planner rebound to each.
warm = {f: [] for f in files}
for r in range(runs):
    out = os.path.join(tmp, f"warm{r}")
    code = subprocess.run([sbmpc, "-q", "batch", "-j", "1", "--out", out] + files,
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if code.returncode > 1:
        sys.exit(f"cold_plan.sh: sbmpc batch failed ({code.returncode}): {code.stderr.strip()}")
    for f in files:
        warm[f].append(planning_time(os.path.join(out, os.path.basename(f))))

# Cold: one fresh `sbmpc plan` per file and run.
wall = {f: [] for f in files}
cold = {f: [] for f in files}
out = os.path.join(tmp, "cold.json")
for r in range(runs):
    for f in files:
        t, code = run([sbmpc, "-q", "plan", f, "-o", out])
        if code > 1:
            sys.exit(f"cold_plan.sh: sbmpc plan {f} failed ({code})")
        wall[f].append(t)
        cold[f].append(planning_time(out))
        os.remove(out)

cold_wall = med([med(v) for v in wall.values()])
cold_plan = med([med(v) for v in cold.values()])
warm_plan = med([med(v) for v in warm.values()])
load = os.getloadavg()
print(f"load average at end:   {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
print(f"median over files of each file's median of {runs}:")
print(f"  cold wall      (sbmpc plan, whole process)   {1e3 * cold_wall:8.3f} ms")
print(f"  cold planning  (its planning_time_s)         {1e3 * cold_plan:8.3f} ms")
print(f"  warm planning  (sbmpc batch -j 1)            {1e3 * warm_plan:8.3f} ms")
print(f"  process floor  (sbmpc --help, median)        {1e3 * floor:8.3f} ms")
print(f"  spawn floor    (/bin/true, median)           {1e3 * spawn:8.3f} ms")
print(f"cold wall / warm planning      {cold_wall / warm_plan:7.2f}  (target <= 1.5)")
print(f"cold planning / warm planning  {cold_plan / warm_plan:7.2f}")
PY
