#!/usr/bin/env python3
"""Digest of sbmpc result files without their timing fields, for the
"same results as before" regression test (tests/CMakeLists.txt, cli:same-results-*).

  result_digest.py write REF.json RESULT_DIR...   # record a reference
  result_digest.py check REF.json RESULT_DIR...   # exit 1 on any difference

Per result: status, cost, path_length, expansions, nodes exactly, and a SHA-256
of controls and trajectory (Python's shortest round-trip float text, so equal
doubles give equal digests)."""
import hashlib
import json
import pathlib
import sys


def digest(doc):
    payload = json.dumps([doc["controls"], doc["trajectory"]], separators=(",", ":"))
    return {
        "status": doc["status"],
        "cost": doc["cost"],
        "path_length": doc["path_length"],
        "expansions": doc["expansions"],
        "nodes": doc["nodes"],
        "controls_trajectory_sha256": hashlib.sha256(payload.encode()).hexdigest(),
    }


def collect(dirs):
    out = {}
    for d in dirs:
        d = pathlib.Path(d)
        for f in sorted(d.glob("*.json")):
            out[f"{d.name}/{f.name}"] = digest(json.loads(f.read_text()))
    return out


def main():
    mode, ref, dirs = sys.argv[1], pathlib.Path(sys.argv[2]), sys.argv[3:]
    now = collect(dirs)
    if mode == "write":
        ref.write_text(json.dumps(now, indent=1, sort_keys=True) + "\n")
        print(f"recorded {len(now)} results")
        return 0
    want = json.loads(ref.read_text())
    families = {pathlib.Path(d).name for d in dirs}
    want = {k: v for k, v in want.items() if k.split("/")[0] in families}
    bad = 0
    for key in sorted(set(want) | set(now)):
        if want.get(key) != now.get(key):
            bad += 1
            print(f"DIFFERENT {key}:\n  reference {want.get(key)}\n  now       {now.get(key)}")
    print(f"{len(now)} results compared with the reference, {bad} different")
    return 1 if bad or not now else 0


if __name__ == "__main__":
    sys.exit(main())
