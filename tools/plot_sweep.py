#!/usr/bin/python3
"""Figure of `imgiv sweep` results: maximum HPE and minimum HPEB against the fault magnitude.

One panel per sweep.json given (a mode, a shape, a risk level), one colour per fault direction:
the largest HPE over the seeds' fault epochs (the fault window and the 5 s after it; solid, dots)
and the smallest HPEB there (dashed, squares). A magnitude with an epoch of HPE > HPEB and no alarm (hazardously misleading) is
marked with a red cross at its maximum HPE, and the panel's title gives the total HMI count.

Usage: tools/plot_sweep.py SWEEP/sweep.json [MORE/sweep.json ...] [--out FILE.png] [--al 6]
Writes FILE.png (default: sweep.png beside the first sweep.json) and prints its path.
"""
import argparse
import json
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

UNITS = {"gnss": "m", "imu": "m/s²", "vision": "px"}


def number(x):
    return math.nan if x is None else float(x)


def panel(ax, sweep, al):
    cfg = sweep["config"]
    by_direction = {}
    for r in sweep["results"]:
        by_direction.setdefault(r["direction"], []).append(r)
    hmi_total = 0
    for i, (direction, rows) in enumerate(by_direction.items()):
        rows.sort(key=lambda r: r["magnitude"])
        m = [r["magnitude"] for r in rows]
        colour = f"C{i}"
        ax.plot(m, [number(r["fault_hpe_max_m"]) for r in rows], "o-", color=colour, label=f"{direction}: max HPE")
        ax.plot(m, [number(r["fault_hpeb_min_m"]) for r in rows], "s--", color=colour, label=f"{direction}: min HPEB")
        for r in rows:
            hmi_total += r["hazardously_misleading"]
            if r["hazardously_misleading"] > 0:
                ax.plot(r["magnitude"], number(r["fault_hpe_max_m"]), "x", color="red", markersize=12, mew=2)
    if al:
        ax.axhline(al, color="grey", lw=0.8, ls=":", label=f"AL {al:g} m")
    unit = UNITS.get(cfg["mode"], "")
    ax.set_xlabel(f"fault magnitude [{unit}]" + (" (gyroscope × %g rad/s)" % cfg["gyro_per_accel"] if cfg["mode"] == "imu" else ""))
    ax.set_ylabel("m")
    ax.set_title(f"{cfg['mode']} {cfg['shape']} {cfg['fault_start_s']:g}-{cfg['fault_end_s']:g} s, "
                 f"risk {cfg['risk']}, seeds {cfg['seeds']}: {hmi_total} HMI", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("sweeps", nargs="+", help="sweep.json files of imgiv sweep")
    ap.add_argument("--out", help="output PNG (default: sweep.png beside the first sweep.json)")
    ap.add_argument("--al", type=float, default=6.0, help="horizontal alert limit drawn [m] (0: none)")
    a = ap.parse_args()
    sweeps = []
    for path in a.sweeps:
        with open(path) as f:
            sweeps.append(json.load(f))
    cols = min(3, len(sweeps))
    rows = (len(sweeps) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(5.5 * cols, 4.2 * rows), squeeze=False)
    for ax, s in zip(axes.flat, sweeps):
        panel(ax, s, a.al)
    for ax in list(axes.flat)[len(sweeps):]:
        ax.axis("off")
    fig.tight_layout()
    out = a.out or os.path.join(os.path.dirname(os.path.abspath(a.sweeps[0])), "sweep.png")
    fig.savefig(out, dpi=120)
    print(out)


if __name__ == "__main__":
    main()
