#!/usr/bin/python3
"""Plot 3-D SBMPC paths with their obstacles and terrain (Figs. 4.7-4.11 style).

usage: plot_3d.py DATA.json OUT.png
DATA: {"title", "cases": [{"label",
        "spheres": [[x, y, z, r]...], "boxes": [[cx, cy, cz, sx, sy, sz, yaw]...],
        "polygons": [{"vertices": [[x, y]...], "z": [z0, z1]}...],
        "terrain": [{"origin": [x0, y0], "cell": c, "depths": [[z...]...]}...],
        "start": [x, y, z], "goal": [x, y, z, r], "path": [[x, y, z]...]}]}
Axes span Table 4.5's x, y in [-5, 30] m and z in [-20, 0] m.
"""
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

OBSTACLE = (0.55, 0.55, 0.58)


def sphere_mesh(x, y, z, r, n=14):
    u = np.linspace(0, 2 * np.pi, n)
    v = np.linspace(0, np.pi, n // 2 + 1)
    return (x + r * np.outer(np.cos(u), np.sin(v)), y + r * np.outer(np.sin(u), np.sin(v)),
            z + r * np.outer(np.ones_like(u), np.cos(v)))


def box_faces(cx, cy, cz, sx, sy, sz, yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    corners = []
    for dz in (-0.5, 0.5):
        for dx, dy in ((-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)):
            lx, ly = dx * sx, dy * sy
            corners.append((cx + c * lx - s * ly, cy + s * lx + c * ly, cz + dz * sz))
    lo, hi = corners[:4], corners[4:]
    faces = [lo, hi]
    for i in range(4):
        j = (i + 1) % 4
        faces.append([lo[i], lo[j], hi[j], hi[i]])
    return faces


def prism_faces(vertices, z0, z1):
    lo = [(x, y, z0) for x, y in vertices]
    hi = [(x, y, z1) for x, y in vertices]
    faces = [lo, hi]
    for i in range(len(vertices)):
        j = (i + 1) % len(vertices)
        faces.append([lo[i], lo[j], hi[j], hi[i]])
    return faces


def draw(ax, case):
    for x, y, z, r in case.get("spheres", []):
        ax.plot_surface(*sphere_mesh(x, y, z, r), color=OBSTACLE, alpha=0.35, linewidth=0, shade=True)
    faces = []
    for b in case.get("boxes", []):
        faces += box_faces(*b)
    for p in case.get("polygons", []):
        faces += prism_faces(p["vertices"], *p["z"])
    if faces:
        ax.add_collection3d(Poly3DCollection(faces, facecolor=OBSTACLE, edgecolor=(0.3, 0.3, 0.3, 0.4),
                                             alpha=0.35, linewidths=0.3))
    for t in case.get("terrain", []):
        z = np.array(t["depths"], dtype=float)
        rows, cols = z.shape
        xs = t["origin"][0] + t["cell"] * np.arange(cols)
        ys = t["origin"][1] + t["cell"] * np.arange(rows)
        X, Y = np.meshgrid(xs, ys)
        ax.plot_surface(X, Y, z, cmap="gist_earth", vmin=-24, vmax=-2, alpha=0.55, linewidth=0.1,
                        edgecolor=(0.2, 0.2, 0.2, 0.15), rstride=1, cstride=1)
    path = case.get("path", [])
    if path:
        p = np.array(path)
        ax.plot(p[:, 0], p[:, 1], p[:, 2], "b-", lw=1.8, label="SBMPC path", zorder=10)
    sx, sy, sz = case["start"]
    ax.scatter([sx], [sy], [sz], c="g", s=40, depthshade=False, label="start")
    gx, gy, gz, gr = case["goal"]
    ax.plot_wireframe(*sphere_mesh(gx, gy, gz, max(gr, 0.3), 10), color="r", linewidth=0.5)
    ax.scatter([gx], [gy], [gz], c="r", marker="*", s=60, depthshade=False, label="goal")
    ax.set_xlim(-5, 30)
    ax.set_ylim(-5, 30)
    ax.set_zlim(-20, 0)
    ax.set_box_aspect((35, 35, 20))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.view_init(elev=22, azim=-62)
    ax.set_title(case["label"], fontsize=9)


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    with open(sys.argv[1]) as f:
        data = json.load(f)
    cases = data["cases"]
    fig = plt.figure(figsize=(6.4 * len(cases), 5.6))
    for i, case in enumerate(cases):
        ax = fig.add_subplot(1, len(cases), i + 1, projection="3d")
        draw(ax, case)
        if i == 0:
            ax.legend(loc="upper left", fontsize=8)
    fig.suptitle(data["title"])
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
