#!/usr/bin/env python3
"""Determinism of `sbmpc plan` and `sbmpc batch` (issue 11).

The same scenario gives a byte-identical result file apart from wall-clock
fields (every `*time_s` field, e.g. `planning_time_s`): planned twice with
`sbmpc plan`, and with `sbmpc batch --jobs 1`, `--jobs 2` and `--jobs 3` (each
thread reuses one planner workspace across files, in whatever order the
threads take them). The scenarios are copied under unique names with
`planner.time_limit` 0 (budgets in expansions only: a search that ends on the
clock is the one documented source of run-to-run differences).

    determinism.py SBMPC WORK_DIR SCENARIO.json...
"""
import json
import pathlib
import re
import shutil
import subprocess
import sys

TIMING = re.compile(rb'"([A-Za-z_]*time_s)":(-?[0-9][0-9.eE+-]*)')


def strip_timing(data: bytes) -> bytes:
    return TIMING.sub(rb'"\1":0', data)


def run(cmd):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    if p.returncode not in (0, 1):
        sys.exit(f"{' '.join(map(str, cmd))}: exit {p.returncode}\n{p.stderr.decode()}")
    return p


def main():
    sbmpc, work = sys.argv[1], pathlib.Path(sys.argv[2])
    scenarios = [pathlib.Path(s) for s in sys.argv[3:]]
    if not scenarios:
        sys.exit("no scenarios")
    shutil.rmtree(work, ignore_errors=True)
    src = work / "scenarios"
    src.mkdir(parents=True)
    inputs = []
    for k, s in enumerate(scenarios):
        d = json.loads(s.read_text())
        d.setdefault("planner", {})["time_limit"] = 0
        f = src / f"{k:03d}_{s.parent.name}_{s.stem}.json"
        f.write_text(json.dumps(d))
        inputs.append(f)

    results = {}  # label -> {stem: stripped bytes}
    for label in ("plan-1", "plan-2"):
        out = work / label
        out.mkdir()
        for f in inputs:
            run([sbmpc, "-q", "plan", str(f), "-o", str(out / f.name)])
        results[label] = {f.stem: strip_timing((out / f.name).read_bytes()) for f in inputs}
    for jobs in (1, 2, 3):
        label = f"batch-jobs-{jobs}"
        out = work / label
        run([sbmpc, "-q", "batch", *map(str, inputs), "--out", str(out), "--jobs", str(jobs)])
        results[label] = {f.stem: strip_timing((out / f.name).read_bytes()) for f in inputs}

    failures = []
    reference = results["plan-1"]
    for label, got in results.items():
        for stem, data in got.items():
            if data != reference[stem]:
                failures.append(f"{label}/{stem}.json differs from plan-1/{stem}.json (timing fields stripped)")
    # The timing fields are the only thing stripped: the files still carry a result.
    for stem, data in reference.items():
        if b'"planning_time_s":0' not in data or b'"trajectory"' not in data:
            failures.append(f"plan-1/{stem}.json: not a result file")
    if failures:
        sys.exit("\n".join(failures))
    print(f"{len(inputs)} scenarios: plan x2 and batch --jobs 1/2/3 give byte-identical results "
          "apart from the timing fields")


if __name__ == "__main__":
    main()
