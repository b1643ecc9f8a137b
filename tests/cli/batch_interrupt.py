#!/usr/bin/env python3
"""`sbmpc batch` under a signal (issue 11).

Starts a batch of many copies of a slow-ish scenario (plus one malformed file
first, which must be reported and counted as rejected), waits until a few
results are written, sends SIGINT (or SIGTERM) and checks:
  * the exit status is 130 (SIGINT) / 143 (SIGTERM) and the batch stopped early;
  * every result file present parses as a complete sbmpc-result/1 document;
  * no temp file (`.NAME.tmp-*`) or other stray file is left in the out dir;
  * stderr says it was interrupted and names every finished file, and exactly
    those files have results;
  * the summary on stdout counts the rejected file and the files not started.

    batch_interrupt.py SBMPC SCENARIO.json MALFORMED.json WORK_DIR COPIES JOBS SIGNAL
"""
import json
import pathlib
import re
import shutil
import signal
import subprocess
import sys
import time


def main():
    sbmpc, scenario, malformed, work = sys.argv[1:5]
    copies, jobs, signame = int(sys.argv[5]), int(sys.argv[6]), sys.argv[7]
    sig = {"SIGINT": signal.SIGINT, "SIGTERM": signal.SIGTERM}[signame]
    work = pathlib.Path(work)
    shutil.rmtree(work, ignore_errors=True)
    src, out = work / "scenarios", work / "out"
    src.mkdir(parents=True)
    doc = json.loads(pathlib.Path(scenario).read_text())
    doc.setdefault("planner", {})["time_limit"] = 0
    text = json.dumps(doc)
    files = [src / "000_malformed.json"]
    shutil.copy(malformed, files[0])
    for k in range(1, copies + 1):
        f = src / f"{k:03d}.json"
        f.write_text(text)
        files.append(f)

    p = subprocess.Popen([sbmpc, "batch", *map(str, files), "--out", str(out), "--jobs", str(jobs)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    # Wait for a few results, then signal.
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and p.poll() is None:
        if out.is_dir() and sum(1 for f in out.glob("[0-9]*.json")) >= 3:
            break
        time.sleep(0.01)
    if p.poll() is not None:
        sys.exit(f"the batch ended before the signal (exit {p.returncode}): make the scenario slower")
    p.send_signal(sig)
    try:
        stdout, stderr = p.communicate(timeout=300)
    except subprocess.TimeoutExpired:
        p.kill()
        sys.exit("the batch did not stop within 300 s of the signal")
    stdout, stderr = stdout.decode(), stderr.decode()
    failures = []
    expected = 128 + int(sig)
    if p.returncode != expected:
        failures.append(f"exit {p.returncode}, expected {expected}")

    present = sorted(out.iterdir())
    results = []
    for f in present:
        if f.name.startswith(".") or ".tmp" in f.name or f.suffix != ".json":
            failures.append(f"stray file in the out dir: {f.name}")
            continue
        try:
            r = json.loads(f.read_text())
            if r.get("format") != "sbmpc-result/1" or "trajectory" not in r or "status" not in r:
                failures.append(f"{f.name}: not a complete result")
        except ValueError as e:
            failures.append(f"{f.name}: not complete JSON ({e})")
        results.append(f.name)
    if not 0 < len(results) < copies:
        failures.append(f"{len(results)} of {copies} results: the batch was not interrupted part-way")

    m = re.search(rf"interrupted by {signame}: (\d+) of {len(files)} files finished, (\d+) not started", stderr)
    if not m:
        failures.append("stderr does not say the batch was interrupted")
    else:
        finished, not_started = int(m.group(1)), int(m.group(2))
        if finished != len(results) + 1:  # + the rejected file
            failures.append(f"stderr says {finished} finished, {len(results)} results + 1 rejected present")
        if f"not started:    {not_started} (interrupted)" not in stdout:
            failures.append("the summary does not count the files not started")
    named = set(re.findall(r"^  (\S+): (?:success|no_path|limit_reached|rejected|failed)", stderr, re.M))
    for name in results:
        if str(src / name) not in named:
            failures.append(f"stderr does not name the finished file {name}")
    if str(files[0]) not in named or "obstacles[0].radius" not in stderr:
        failures.append("the malformed file is not reported")
    if not re.search(r"^rejected: +1$", stdout, re.M):
        failures.append("the summary does not count the rejected file")
    if failures:
        sys.exit("\n".join(failures) + f"\n--- stdout\n{stdout}\n--- stderr\n{stderr[-4000:]}")
    print(f"{signame} after {len(results)} of {copies} results: exit {p.returncode}, every result complete, "
          "no temp files, finished files named")


if __name__ == "__main__":
    main()
