#!/usr/bin/python3
"""Plot 2-D SBMPC paths with their circular obstacles (Fig. 4.2 style).

usage: plot_paths_2d.py DATA.json OUT.png
DATA: {"title", "goal": [x, y, r], "cases": [{"label", "circles": [[x, y, r]...], "path": [[x, y]...]}]}
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    with open(sys.argv[1]) as f:
        data = json.load(f)
    cases = data["cases"]
    fig, axes = plt.subplots(1, len(cases), figsize=(4.2 * len(cases), 4.4), squeeze=False)
    gx, gy, gr = data["goal"]
    for ax, case in zip(axes[0], cases):
        for x, y, r in case["circles"]:
            ax.add_patch(plt.Circle((x, y), r, color="0.55"))
        xs = [p[0] for p in case["path"]]
        ys = [p[1] for p in case["path"]]
        ax.plot(xs, ys, "b-", lw=1.5, label="SBMPC path")
        ax.plot(xs[0], ys[0], "go", label="start")
        ax.add_patch(plt.Circle((gx, gy), gr, color="r", fill=False, lw=1.5))
        ax.plot(gx, gy, "r*", label="goal")
        ax.set_xlim(-2, 22)
        ax.set_ylim(-2, 22)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(case["label"])
        ax.grid(True, lw=0.3)
    axes[0][0].legend(loc="upper left", fontsize=8)
    fig.suptitle(data["title"])
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
