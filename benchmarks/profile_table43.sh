#!/bin/sh
# Where the instructions go when `sbmpc batch` plans Table 4.3 files: runs
# valgrind --tool=callgrind on one batch thread over the first N public files
# (tests/data/scenarios/table-4.3) and prints, from callgrind_annotate's
# inclusive counts, the share of
#   collision  World::segment_free + World::point_free (broad phase, exact tests)
#   model      libm sincos (the Kinematic2D derivative; its arithmetic is inlined
#              into the planner and counted there)
#   planner    the rest of ScenarioPlanner::plan_typed (search, grid, heap, result)
#   I/O        load_scenario + write_result (JSON parsing and writing)
# in the whole program and in planning (plan_typed) alone.
#
# usage: benchmarks/profile_table43.sh [SBMPC] [N]
#   SBMPC  the command-line binary (default: build/release/sbmpc; a Release build)
#   N      number of files (default 30)
# Needs valgrind and callgrind_annotate (apt-get install valgrind).
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
sbmpc=${1:-$root/build/release/sbmpc}
count=${2:-30}
[ -x "$sbmpc" ] || { echo "profile_table43.sh: no sbmpc binary at $sbmpc (give its path)" >&2; exit 2; }
for tool in valgrind callgrind_annotate; do
  command -v "$tool" >/dev/null || { echo "profile_table43.sh: $tool not found (apt-get install valgrind)" >&2; exit 2; }
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM

files=$(ls "$root"/tests/data/scenarios/table-4.3/*.json | head -n "$count")
status=0
valgrind --tool=callgrind --callgrind-out-file="$tmp/callgrind.out" "$sbmpc" -q batch -j 1 --out "$tmp/out" $files \
  >/dev/null 2>"$tmp/valgrind.log" || status=$?
[ "$status" -le 1 ] || { cat "$tmp/valgrind.log" >&2; echo "profile_table43.sh: sbmpc batch failed ($status)" >&2; exit 2; }
callgrind_annotate --inclusive=yes --threshold=100 "$tmp/callgrind.out" >"$tmp/annotate.txt"
/usr/bin/python3 - "$tmp/annotate.txt" "$count" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
total = int(re.search(r"^\s*([\d,]+)\s.*PROGRAM TOTALS", text, re.M).group(1).replace(",", ""))
rows = []  # (Ir, function line)
for line in text.splitlines():
    m = re.match(r"^\s*([\d,]+) \(\s*[\d.]+%\)\s+(.*)$", line)
    if m:
        rows.append((int(m.group(1).replace(",", "")), m.group(2)))
def ir(pattern):
    """Inclusive Ir of the one function whose line matches `pattern` (0 when none)."""
    hits = [n for n, f in rows if re.search(pattern, f)]
    return max(hits) if hits else 0
planning = ir(r"ScenarioPlanner::plan_typed<")
collision = ir(r"collision::World::segment_free\(") + ir(r"collision::World::point_free\(")
model = ir(r"s_sincos\.c:__sincos_fma \[") + ir(r"models::Kinematic2D::")
io = ir(r"sbmpc::io::load_scenario\(") + ir(r"sbmpc::io::write_result\(")
planner = planning - collision - model
print(f"callgrind, sbmpc batch -j 1 on {sys.argv[2]} table-4.3 files: {total:,} instructions "
      f"(planning {100.0 * planning / total:.1f} %)")
print(f"{'':12s} {'of program':>11s} {'of planning':>12s}")
for name, n in (("collision", collision), ("model", model), ("planner", planner), ("I/O", io)):
    print(f"{name:12s} {100.0 * n / total:10.1f} % {100.0 * n / planning if planning else 0.0:11.1f} %"
          if name != "I/O" else f"{name:12s} {100.0 * n / total:10.1f} % {'-':>12s}")
PY
