#!/usr/bin/python3
"""Browser test of `sbmpc view` (CTest label `browser`).

usage: view_browser.py --sbmpc EXE --scenario FILE --mode plan|run --work DIR [--time T] [--chromium EXE]

Plans (`sbmpc plan`) or runs (`sbmpc run`) the scenario with the built command line, makes its
view (`sbmpc view SCENARIO DOC -o view.html`), renders the page once in headless Chromium
(SwiftShader WebGL, 1200 x 800, DOM dump and screenshot from the same load) and fails when
  * the page's status (body data-view-status) is not "ready" or a JavaScript error was recorded;
  * the 3-D canvas area of the screenshot is blank: too few distinct colours or non-background pixels;
  * no pixel of the 3-D canvas area has the first legend entry's exact colour (the first path);
  * for a run: the page has no replanned horizon to show.
Exit 77 (CTest SKIP_RETURN_CODE) when no Chromium is installed (cmake/install-deps.sh installs it).
Standard library only, plus PIL when present (else the PNG is decoded here with zlib).
"""
import argparse
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import zlib

SKIP = 77
BACKGROUND = (0xF4, 0xF6, 0xF9)  # the renderer's clear colour (viewer.js)


def decode_png(path):
    """(width, height, rows of (r, g, b)) of an 8-bit RGB/RGBA non-interlaced PNG."""
    try:
        from PIL import Image  # noqa: PLC0415
        im = Image.open(path).convert("RGB")
        w, h = im.size
        px = list(im.getdata())
        return w, h, [px[y * w:(y + 1) * w] for y in range(h)]
    except ImportError:
        pass
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG")
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        chunk = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", chunk)
            if depth != 8 or ctype not in (2, 6) or interlace:
                raise ValueError(f"{path}: unsupported PNG (depth {depth}, colour type {ctype})")
            bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += chunk
        pos += 12 + n
    raw, stride, prev, rows = zlib.decompress(idat), w * bpp, bytearray(w * bpp), []
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append([tuple(line[x * bpp:x * bpp + 3]) for x in range(w)])
        prev = line
    return w, h, rows


def find_chromium(given):
    for name in ([given] if given else []) + [os.environ.get("SBMPC_CHROMIUM", ""), "chromium", "chromium-browser",
                                               "google-chrome"]:
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def run(cmd, expect=(0,)):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    if p.returncode not in expect:
        sys.exit(f"FAIL: {' '.join(cmd)} exited {p.returncode}\n{p.stderr}")
    return p


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sbmpc", required=True)
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--mode", choices=("plan", "run"), required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--time", default="end", help="the page's time at load (#t=...)")
    ap.add_argument("--chromium")
    args = ap.parse_args()

    chromium = find_chromium(args.chromium)
    if not chromium:
        print("SKIP: no Chromium found (chromium, chromium-browser, google-chrome or $SBMPC_CHROMIUM); "
              "cmake/install-deps.sh installs the Debian package chromium")
        return SKIP

    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    doc = os.path.join(args.work, args.mode + ".json")
    html = os.path.join(args.work, "view.html")
    run([args.sbmpc, "-q", args.mode, args.scenario, "-o", doc])
    run([args.sbmpc, "-q", "view", args.scenario, doc, "-o", html])
    print(f"page: {html} ({os.path.getsize(html)} bytes)")

    shot = os.path.join(args.work, "screenshot.png")
    profile = tempfile.mkdtemp(prefix="chromium-", dir=args.work)
    cmd = [chromium, "--headless", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
           "--window-size=1200,800", "--hide-scrollbars", "--virtual-time-budget=2500", "--no-first-run",
           f"--user-data-dir={profile}", f"--screenshot={shot}", "--dump-dom",
           "file://" + os.path.abspath(html) + f"#t={args.time}"]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        cmd.insert(1, "--no-sandbox")  # Chromium refuses to run as root with its sandbox (CI containers)
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    print(f"chromium: {time.monotonic() - t0:.1f} s, exit {p.returncode}")
    dom = p.stdout
    m = re.search(r"<body([^>]*)>", dom)
    if p.returncode != 0 or not m:
        sys.exit(f"FAIL: chromium exit {p.returncode}, no DOM\n{p.stderr[-3000:]}")
    attrs = dict(re.findall(r'([\w-]+)="([^"]*)"', m.group(1)))
    status = attrs.get("data-view-status", "(none)")
    errors = attrs.get("data-view-errors")
    print(f"status: {status}")
    if status != "ready" or errors:
        sys.exit(f"FAIL: the page is not ready: status {status!r}, errors {errors!r}")

    try:
        t = float(attrs.get("data-view-time", "nan"))
    except ValueError:
        t = float("nan")
    if not t >= 0.0:
        sys.exit(f"FAIL: the page's time is {attrs.get('data-view-time')!r}")
    legend = re.findall(r'class="overlay" data-color="(#[0-9a-fA-F]{6})"', dom)
    if not legend:
        sys.exit("FAIL: no legend entry in the panel")
    path_rgb = tuple(int(legend[0][i:i + 2], 16) for i in (1, 3, 5))
    if args.mode == "run":
        horizons = [int(x) for x in attrs.get("data-view-horizons", "0").split(",") if x]
        print(f"horizons: {horizons}")
        if not horizons or horizons[0] < 1:
            sys.exit("FAIL: the run's replanned horizons are not on the page")
        # Hidden obstacles appear when the run revealed them: as many as were revealed by time t.
        with open(doc) as f:
            revealed = json.load(f)["revealed"]
        want_known = len({r["obstacle"] for r in revealed if r["t"] <= t})
        got_known = int(attrs.get("data-view-revealed", "-1"))
        print(f"revealed by t = {t}: {got_known} drawn, {want_known} in the run")
        if got_known != want_known or not revealed:
            sys.exit(f"FAIL: {got_known} hidden obstacles drawn as sensed at t = {t}, the run revealed {want_known}")
        # Moving obstacles are drawn where their velocity has taken them (spheres and boxes: the centre).
        with open(args.scenario) as f:
            obstacles = json.load(f)["obstacles"]
        moving = [k for k, o in enumerate(obstacles) if any(v != 0 for v in o.get("velocity", []))]
        if moving and obstacles[moving[0]]["type"] in ("sphere", "box"):
            k, o = moving[0], obstacles[moving[0]]
            centre = [o["center"][i] + o["velocity"][i] * t for i in (0, 1)]
            try:
                got = [float(v) for v in attrs.get("data-view-moving", "").split(",")]
                assert len(got) == 3 and got[0] == got[0]
            except (ValueError, AssertionError):
                sys.exit(f"FAIL: the page reports no moving obstacle ({attrs.get('data-view-moving')!r})")
            print(f"moving obstacle {k} at t = {t}: drawn at {got[1:]}, expected {centre}")
            if int(got[0]) != k or max(abs(got[1 + i] - centre[i]) for i in (0, 1)) > 1e-6:
                sys.exit("FAIL: the moving obstacle is not where its velocity takes it")

    if not os.path.exists(shot):
        sys.exit(f"FAIL: no screenshot written\n{p.stderr[-3000:]}")
    w, h, rows = decode_png(shot)
    x0, y0, cw, ch = (int(v) for v in attrs["data-view-canvas"].split(","))
    x1, y1 = min(w, x0 + cw), min(h, y0 + ch)
    if x1 - x0 < 100 or y1 - y0 < 100:
        sys.exit(f"FAIL: the 3-D canvas is {cw} x {ch} at ({x0}, {y0}) in a {w} x {h} screenshot")
    colours, non_background, exact = set(), 0, 0
    for y in range(y0, y1):
        row = rows[y]
        for x in range(x0, x1):
            c = row[x]
            colours.add(c)
            if max(abs(c[i] - BACKGROUND[i]) for i in range(3)) > 8:
                non_background += 1
            if c == path_rgb:
                exact += 1
    area = (x1 - x0) * (y1 - y0)
    print(f"canvas {x1 - x0} x {y1 - y0}: {len(colours)} colours, {100.0 * non_background / area:.1f}% "
          f"non-background, {exact} pixels of the first path's colour {legend[0]}")
    if len(colours) < 64 or non_background < 0.02 * area:
        sys.exit("FAIL: the 3-D view looks blank")
    if exact < 150:
        sys.exit(f"FAIL: the first path ({legend[0]}) is not drawn: {exact} pixels of its colour")
    print("ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
