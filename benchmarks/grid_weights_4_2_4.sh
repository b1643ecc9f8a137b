#!/bin/sh
# docs/kinematic3d.md, "Which grid and weights reproduce the dissertation": plans
# the 100 public section 4.2.4 files (tests/data/scenarios/sec-4.2.4) once per
# row with the row's grid and priority weights written into copies of the
# files, with refinement (the default, max_refinements 5) and without it
# (max_refinements 0, the dissertation's search), and prints per row the
# success rate, the median, mean and slowest planning time (`planning_time_s`;
# "limit" when a plan hit the budget), the median expansions and the failures
# by status. Each plan gets the expansion budget MAX (default 50000); a file
# that hits it counts as a failure (docs/kinematic3d.md used MAX = 1000000).
#
# usage: benchmarks/grid_weights_4_2_4.sh [SBMPC] [MAX]
#   SBMPC  the command-line binary (default: build/release/sbmpc; a Release build)
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
sbmpc=${1:-$root/build/release/sbmpc}
budget=${2:-50000}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
py=/usr/bin/python3
# row: name, position grid (m), psi cell (deg, 0 = not gridded), g_weight
rows="0.1m|0.1|0|0.8 0.1m|0.1|0|1.0 0.2m|0.2|0|0.8 0.5m|0.5|0|0.8 0.5m|0.5|0|1.0 0.5m+psi15|0.5|15|0.8 0.5m+psi30|0.5|30|0.8"
printf '%-12s %-9s %-11s %9s %9s %9s %9s %10s  %s\n' grid f refinement success median mean slowest "median exp." "failures"
for row in $rows; do
  IFS='|' read -r name res psi gw <<EOF
$row
EOF
  for refine in 5 0; do
    dir="$tmp/$name-$gw-$refine"
    grid=$("$py" -c "import math, sys; print([$res] * 3 + [0.0, 0.0, math.radians($psi)])")
    "$root/benchmarks/batch_variant.sh" "$sbmpc" "$root/tests/data/scenarios/sec-4.2.4" "$dir" \
      "{\"grid_resolution\": $grid, \"g_weight\": $gw, \"h_weight\": 1.0, \"max_refinements\": $refine, \"max_expansions\": $budget}"
    "$py" - "$dir/out" "$name" "$gw" "$refine" <<'PY'
import json, pathlib, statistics, sys
out, name, gw, refine = sys.argv[1:]
rs = [json.loads(f.read_text()) for f in sorted(pathlib.Path(out).glob("*.json"))]
t = sorted(r["planning_time_s"] for r in rs)
ok = sum(r["status"] == "success" for r in rs)
slowest = "limit" if any(r["status"] == "limit_reached" for r in rs) else f"{1e3 * t[-1]:.0f} ms"
f = "g + h" if float(gw) == 1.0 else f"{float(gw):g} g + h"
print(f"{name:12s} {f:9s} {'on' if refine != '0' else 'off':11s} {100.0 * ok / len(rs):8.0f}% "
      f"{1e3 * statistics.median(t):6.1f} ms {1e3 * statistics.fmean(t):6.1f} ms {slowest:>9s} "
      f"{statistics.median(r['expansions'] for r in rs):10.0f}  "
      + ", ".join(f"{n} {s}" for s in ("no_path", "limit_reached")
                  if (n := sum(r["status"] == s for r in rs))))
PY
  done
done
