#!/bin/sh
# The B = 15 figures of the section 4.1 comparison: `sbmpc batch` on the public
# Table 4.3 and Table 4.4 scenario files (tests/data/scenarios/table-4.3, -4.4)
# with the planner's branching overridden (copies written to a temp dir, nothing
# else changed), then per family: success count, median / mean planning time
# (wall clock, the result files' planning_time_s) and mean path length of the
# successes, and the files not solved.
#
# usage: benchmarks/b15_tables.sh [SBMPC] [B]
#   SBMPC  the command-line binary (default: build/release/sbmpc)
#   B      branching (default 15; 10 gives the files' own Table 4.2 setting)
# Plans one file at a time (-j 1) so that the times are not shared-core times.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
sbmpc=${1:-$root/build/release/sbmpc}
branching=${2:-15}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM

echo "sbmpc batch, branching B = $branching (files' other settings unchanged), -j 1"
for family in table-4.3 table-4.4; do
  "$root/benchmarks/batch_variant.sh" "$sbmpc" "$root/tests/data/scenarios/$family" "$tmp/$family" \
    "{\"branching\": $branching}"
  /usr/bin/python3 - "$family" "$tmp/$family/out" <<'PY'
import json, pathlib, statistics, sys
family, out = sys.argv[1], pathlib.Path(sys.argv[2])
results = [json.loads(f.read_text()) for f in sorted(out.glob("*.json"))]
ok = [r for r in results if r["status"] == "success"]
times = [r["planning_time_s"] for r in results]
print(f"{family}: {len(ok)}/{len(results)} solved ({100.0 * len(ok) / len(results):.0f} %), "
      f"median time {1e3 * statistics.median(times):.2f} ms, mean time {1e3 * statistics.mean(times):.2f} ms, "
      f"mean distance {statistics.mean(r['path_length'] for r in ok) if ok else 0.0:.2f} m")
for r in results:
    if r["status"] != "success":
        print(f"  not solved: {r['scenario'].split(' ')[0]}: {r['status']} after {r['expansions']} expansions")
PY
done
