#!/usr/bin/python3
"""Plot 3-D AUV paths with spherical obstacles (Figs. 2.3, 2.4, 4.12-4.15 style).

usage: plot_paths_3d.py DATA.json OUT.png

DATA:
  {"title": str, "columns": int (optional, default: all panels in one row),
   "zlabel": str (optional, default: NED numbers),
   "panels": [{"title": str,
               "view": "3d" | "xz" | "xy" | "yz"   (optional, default "3d"),
               "spheres": [[x, y, z, r], ...]        (optional),
               "paths": [{"label": str, "color": str, "style": str (optional),
                          "points": [[x, y, z], ...]}, ...],
               "points": [{"label": str, "xyz": [x, y, z], "color": str,
                           "marker": str}, ...]       (optional),
               "goal": [x, y, z, r]                   (optional)}]}

Coordinates are the library's NED numbers (z down). The z axis is drawn with
z increasing upward, as the dissertation's figures draw their z numbers, so a
path whose z decreases (a rise in NED) goes down the page, as in Figs. 2.3a
and 4.14; the axis label says so.
"""
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ZLABEL = "z [m] (NED numbers, + down)"
AXES = {"x": 0, "y": 1, "z": 2}


def sphere_mesh(x, y, z, r, n=10):
    u = np.linspace(0, 2 * math.pi, n + 1)
    v = np.linspace(0, math.pi, n // 2 + 1)
    return (x + r * np.outer(np.cos(u), np.sin(v)), y + r * np.outer(np.sin(u), np.sin(v)),
            z + r * np.outer(np.ones_like(u), np.cos(v)))


def draw_3d(ax, panel, zlabel):
    for x, y, z, r in panel.get("spheres", []):
        sx, sy, sz = sphere_mesh(x, y, z, r)
        ax.plot_surface(sx, sy, sz, color="0.6", alpha=0.35, linewidth=0, shade=True)
    goal = panel.get("goal")
    if goal:
        sx, sy, sz = sphere_mesh(*goal, n=12)
        ax.plot_wireframe(sx, sy, sz, color="r", linewidth=0.4)
    for p in panel.get("paths", []):
        pts = np.asarray(p["points"], dtype=float).reshape(-1, 3)
        ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], p.get("style", "-"), color=p.get("color", "b"), lw=1.6,
                label=p.get("label"))
    for q in panel.get("points", []):
        ax.scatter(*q["xyz"], color=q.get("color", "k"), marker=q.get("marker", "o"), s=30, label=q.get("label"))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel(zlabel)
    equalize(ax, panel)


def equalize(ax, panel):
    """Equal scale on x, y, z (a path's climb angle looks like what it is)."""
    pts = [np.asarray(p["points"], dtype=float).reshape(-1, 3) for p in panel.get("paths", []) if p["points"]]
    pts += [np.array([[x - r, y - r, z - r], [x + r, y + r, z + r]]) for x, y, z, r in panel.get("spheres", [])]
    if panel.get("goal"):
        x, y, z, r = panel["goal"]
        pts.append(np.array([[x - r, y - r, z - r], [x + r, y + r, z + r]]))
    if not pts:
        return
    allp = np.vstack(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    mid = 0.5 * (lo + hi)
    half = max(0.5 * float((hi - lo).max()), 1.0)
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    try:
        ax.set_box_aspect((1, 1, 1))
    except AttributeError:
        pass


def draw_2d(ax, panel, view, zlabel):
    i, j = AXES[view[0]], AXES[view[1]]
    for s in panel.get("spheres", []):
        ax.add_patch(plt.Circle((s[i], s[j]), s[3], color="0.6", alpha=0.5))
    goal = panel.get("goal")
    if goal:
        ax.add_patch(plt.Circle((goal[i], goal[j]), goal[3], color="r", fill=False, lw=1.2))
    for p in panel.get("paths", []):
        pts = np.asarray(p["points"], dtype=float).reshape(-1, 3)
        ax.plot(pts[:, i], pts[:, j], p.get("style", "-"), color=p.get("color", "b"), lw=1.6, label=p.get("label"))
    for q in panel.get("points", []):
        ax.plot(q["xyz"][i], q["xyz"][j], q.get("marker", "o"), color=q.get("color", "k"), label=q.get("label"))
    names = {0: "x [m]", 1: "y [m]", 2: zlabel}
    ax.set_xlabel(names[i])
    ax.set_ylabel(names[j])
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, lw=0.3)


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    with open(sys.argv[1]) as f:
        data = json.load(f)
    panels = data["panels"]
    zlabel = data.get("zlabel", ZLABEL)
    cols = int(data.get("columns", len(panels))) or 1
    rows = (len(panels) + cols - 1) // cols
    fig = plt.figure(figsize=(5.6 * cols, 5.0 * rows))
    for k, panel in enumerate(panels):
        view = panel.get("view", "3d")
        if view == "3d":
            ax = fig.add_subplot(rows, cols, k + 1, projection="3d")
            draw_3d(ax, panel, zlabel)
        else:
            ax = fig.add_subplot(rows, cols, k + 1)
            draw_2d(ax, panel, view, zlabel)
        ax.set_title(panel.get("title", ""), fontsize=9)
        handles, labels = ax.get_legend_handles_labels()
        if handles:
            ax.legend(fontsize=7, loc="best")
    fig.suptitle(data.get("title", ""), fontsize=10)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=100)
    return 0


if __name__ == "__main__":
    sys.exit(main())
