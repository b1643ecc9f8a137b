#!/bin/sh
# One family of scenario files planned with some planner settings changed: the
# step the measuring scripts here share (b15_tables.sh, grid_weights_4_2_4.sh).
# Writes a copy of every SRC/*.json into WORK/in with the fields of PLANNER
# (a JSON object, e.g. '{"branching": 15}') set in its `planner` section,
# nothing else changed, then plans them one at a time (`sbmpc -q batch -j 1`,
# so that times are not shared-core times) into WORK/out.
#
# usage: benchmarks/batch_variant.sh SBMPC SRC WORK PLANNER
# Exit status 2 when sbmpc rejects a file or fails; the caller reads WORK/out.
set -eu
[ $# -eq 4 ] || { echo "usage: batch_variant.sh SBMPC SRC WORK PLANNER" >&2; exit 2; }
sbmpc=$1 src=$2 work=$3 planner=$4
[ -x "$sbmpc" ] || { echo "batch_variant.sh: no sbmpc binary at $sbmpc (give its path)" >&2; exit 2; }
mkdir -p "$work/in" "$work/out"
/usr/bin/python3 - "$src" "$work/in" "$planner" <<'PY'
import json, pathlib, sys
src, dst, planner = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2]), json.loads(sys.argv[3])
files = sorted(src.glob("*.json"))
if not files:
    print(f"batch_variant.sh: no scenario files in {src}", file=sys.stderr)
    sys.exit(2)
for f in files:
    d = json.loads(f.read_text())
    d.setdefault("planner", {}).update(planner)
    (dst / f.name).write_text(json.dumps(d))
PY
status=0
"$sbmpc" -q batch -j 1 --out "$work/out" "$work/in"/*.json >/dev/null 2>&1 || status=$?
[ "$status" -le 1 ] || { echo "batch_variant.sh: sbmpc batch failed on $src (status $status)" >&2; exit 2; }
