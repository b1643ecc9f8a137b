#!/usr/bin/python3
"""Plot one closed-loop run (sbmpc-run/1) over its scenario, top view (x, y).

usage: plot_run.py SCENARIO.json RUN.json OUT.png [--title TEXT] [--horizons N]

Draws the executed path, start and goal; obstacles known from the start in
grey; hidden ones dashed where they are, filled orange from the moment they
were revealed (time printed); moving ones at t = 0 (dotted), at the end of
the run (solid) and their track; the planned horizon (the plan's positions at
its control boundaries) of N replans spread over the run (default 4).
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def shape_patch(o, offset, **kw):
    dx, dy = offset
    t = o["type"]
    if t == "sphere":
        return plt.Circle((o["center"][0] + dx, o["center"][1] + dy), o["radius"], **kw)
    if t == "box":
        import matplotlib.transforms as mt

        cx, cy = o["center"][0] + dx, o["center"][1] + dy
        w, h = o["size"][0], o["size"][1]
        p = plt.Rectangle((cx - w / 2, cy - h / 2), w, h, **kw)
        p.set_transform(mt.Affine2D().rotate_around(cx, cy, o.get("yaw", 0.0)))
        return p
    if t == "polygon":
        return plt.Polygon([(v[0] + dx, v[1] + dy) for v in o["vertices"]], closed=True, **kw)
    return None


def main() -> int:
    args = sys.argv[1:]
    title, horizons = None, 4
    if "--title" in args:
        i = args.index("--title")
        title = args[i + 1]
        del args[i : i + 2]
    if "--horizons" in args:
        i = args.index("--horizons")
        horizons = int(args[i + 1])
        del args[i : i + 2]
    if len(args) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    with open(args[0]) as f:
        sc = json.load(f)
    with open(args[1]) as f:
        run = json.load(f)
    model = sc["model"]
    pos = (0, 1) if model.startswith("kinematic") else (6, 7)
    xs = [p["state"][pos[0]] for p in run["trajectory"]]
    ys = [p["state"][pos[1]] for p in run["trajectory"]]
    t_end = run["trajectory"][-1]["t"]
    revealed = {r["obstacle"]: r["t"] for r in run.get("revealed", [])}

    fig, ax = plt.subplots(figsize=(7.2, 6.6))
    for i, o in enumerate(sc.get("obstacles", [])):
        if o["type"] == "heightmap":
            continue
        v = o.get("velocity")
        if v:
            ax.add_patch(shape_patch(o, (0, 0), fill=False, ls=":", ec="tab:purple", lw=1.2))
            ax.add_patch(shape_patch(o, (v[0] * t_end, v[1] * t_end), color="tab:purple", alpha=0.5))
            c = o.get("center", [0, 0])
            ax.annotate("", xy=(c[0] + v[0] * t_end, c[1] + v[1] * t_end), xytext=(c[0], c[1]),
                        arrowprops=dict(arrowstyle="->", color="tab:purple", lw=1))
        elif o.get("hidden") and sc.get("sensing"):
            if i in revealed:
                ax.add_patch(shape_patch(o, (0, 0), color="tab:orange", alpha=0.6))
                c = o.get("center", o.get("vertices", [[0, 0]])[0])
                ax.text(c[0], c[1], "%.0f s" % revealed[i], fontsize=6, ha="center", va="center")
            else:
                ax.add_patch(shape_patch(o, (0, 0), fill=False, ls="--", ec="tab:orange", lw=1))
        else:
            ax.add_patch(shape_patch(o, (0, 0), color="0.6"))
    planned = [r for r in run["replans"] if "horizon" in r]
    if planned and horizons > 0:
        step = max(1, len(planned) // horizons)
        for k, r in enumerate(planned[::step][:horizons]):
            hx = [p[0] for p in r["horizon"]]
            hy = [p[1] for p in r["horizon"]]
            ax.plot(hx, hy, "--", lw=0.9, color="tab:green", alpha=0.8,
                    label="planned horizon (a few replans)" if k == 0 else None)
            ax.plot(hx[0], hy[0], ".", color="tab:green")
            ax.text(hx[0], hy[0], " t=%.0f" % r["t"], fontsize=6, color="tab:green")
    ax.plot(xs, ys, "b-", lw=1.6, label="executed path (%s)" % run["status"])
    ax.plot(xs[0], ys[0], "go", label="start")
    g = sc["goal"]
    ax.add_patch(plt.Circle((g["position"][0], g["position"][1]), g["radius"], color="r", fill=False, lw=1.5))
    ax.plot(g["position"][0], g["position"][1], "r*", label="goal")
    cur = sc.get("current")
    if cur:
        ax.annotate("current", xy=(1 + 10 * cur["velocity"][0], 21 + 10 * cur["velocity"][1]), xytext=(1, 21),
                    arrowprops=dict(arrowstyle="->", color="tab:cyan", lw=1.5), color="tab:cyan", fontsize=8)
    ax.plot([], [], "s", color="0.6", label="known obstacle")
    ax.plot([], [], "s", color="tab:orange", alpha=0.6, label="hidden, revealed at t")
    ax.plot([], [], "s", color="tab:purple", alpha=0.5, label="moving (dotted: t = 0, filled: end)")
    ax.set_aspect("equal")
    ax.set_xlim(min(-2, min(xs) - 1), max(23, max(xs) + 1))
    ax.set_ylim(min(-2, min(ys) - 1), max(23, max(ys) + 1))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, lw=0.3)
    ax.set_title(title or "%s: %s, %.1f m" % (run["scenario"], run["status"], run["path_length"]))
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(args[2], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
