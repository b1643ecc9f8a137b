#!/usr/bin/python3
"""Plot the section 4.4 tuning sweeps (Figs. 4.17, 4.19, 4.20, 4.21 style).

usage: plot_sweeps.py DATA.json OUT.png
DATA (written by examples/04_sec_4_4_tuning):
 {"scenario", "budget",
  "single": {"samples": [[B, ok, time_s, cost, expansions]...], "grids": [[grid, ...]...]},
  "family": {"n", "samples": [[B, success_pct, t10, t25, t50, t75, t90, c25, c50, c75, exp50]...],
             "grids": [...]}}   (family optional)
Top row: the one scenario (failed plans marked x at their budget time).
Bottom row: every scenario: median with the interquartile band and the
10-90 % band of time, median and IQR of cost / straight-line distance, and
the success rate.
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def single(ax_t, ax_c, rows, xlabel, fig_t, fig_c):
    xs = [r[0] for r in rows]
    ok = [r for r in rows if r[1]]
    bad = [r for r in rows if not r[1]]
    ax_t.plot(xs, [1e3 * r[2] for r in rows], "b-", lw=1)
    ax_t.plot([r[0] for r in ok], [1e3 * r[2] for r in ok], "bo", ms=4)
    if bad:
        ax_t.plot([r[0] for r in bad], [1e3 * r[2] for r in bad], "rx", ms=7, label="budget hit")
        ax_t.legend(fontsize=7)
    ax_t.set_xlabel(xlabel)
    ax_t.set_ylabel("computation time [ms]")
    ax_t.set_title(fig_t, fontsize=9)
    ax_c.plot([r[0] for r in ok], [r[3] for r in ok], "go-", ms=4, lw=1)
    ax_c.set_xlabel(xlabel)
    ax_c.set_ylabel("path cost [m]")
    ax_c.set_title(fig_c, fontsize=9)
    for ax in (ax_t, ax_c):
        ax.grid(True, lw=0.3)


def family(ax_t, ax_c, rows, xlabel, n, what):
    xs = [r[0] for r in rows]
    ms = lambda i: [1e3 * r[i] for r in rows]  # noqa: E731
    ax_t.fill_between(xs, ms(2), ms(6), color="b", alpha=0.12, label="10-90 %")
    ax_t.fill_between(xs, ms(3), ms(5), color="b", alpha=0.25, label="IQR")
    ax_t.plot(xs, ms(4), "b-o", ms=3, lw=1.2, label="median")
    ax_t.set_yscale("log")
    ax_t.set_xlabel(xlabel)
    ax_t.set_ylabel("computation time [ms]")
    ax_t.set_title(f"{what}: time over {n} scenarios", fontsize=9)
    ax_t.legend(fontsize=7, loc="upper right")
    rate = ax_t.twinx()
    rate.plot(xs, [r[1] for r in rows], "k--", lw=0.8)
    rate.set_ylim(0, 105)
    rate.set_ylabel("success [%] (dashed)", fontsize=8)
    ax_c.fill_between(xs, [r[7] for r in rows], [r[9] for r in rows], color="g", alpha=0.25, label="IQR")
    ax_c.plot(xs, [r[8] for r in rows], "g-o", ms=3, lw=1.2, label="median")
    ax_c.set_xlabel(xlabel)
    ax_c.set_ylabel("cost / straight-line distance")
    ax_c.set_title(f"{what}: cost over the successes", fontsize=9)
    ax_c.legend(fontsize=7)
    for ax in (ax_t, ax_c):
        ax.grid(True, lw=0.3)


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    with open(sys.argv[1]) as f:
        data = json.load(f)
    fam = data.get("family")
    nrows = 2 if fam else 1
    fig, axes = plt.subplots(nrows, 4, figsize=(17, 4.2 * nrows), squeeze=False)
    s = data["single"]
    single(axes[0][0], axes[0][1], s["samples"], "sample number B (grid 0.1 m)", "time vs B (Fig. 4.17)",
           "cost vs B (Fig. 4.19)")
    single(axes[0][2], axes[0][3], s["grids"], "grid resolution [m] (B = 25)", "time vs grid (Fig. 4.20)",
           "cost vs grid (Fig. 4.21)")
    if fam:
        family(axes[1][0], axes[1][1], fam["samples"], "sample number B (grid 0.1 m)", fam["n"], "B")
        family(axes[1][2], axes[1][3], fam["grids"], "grid resolution [m] (B = 25)", fam["n"], "grid")
    fig.suptitle(f"Section 4.4 tuning sweeps: {data['scenario']} (top), sec. 4.2.4 family (bottom); "
                 f"budget {data['budget']} expansions per plan")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=100)
    return 0


if __name__ == "__main__":
    sys.exit(main())
