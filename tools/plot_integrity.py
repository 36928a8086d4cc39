#!/usr/bin/python3
"""Integrity figures from an `imgiv run --integrity` epochs.csv.

(a) HPE and HPEB over time with the injected fault windows shaded and the alert limit, in the
    style of the paper's Figs. 4-12 (the paper variant's HPEB dashed when the run has it:
    `imgiv run --peb both`, or every run of `imgiv table`; solution separation's HPL dotted
    with `--solution-separation`);
(b) a Stanford diagram: 2-D histogram of (HPE, HPEB) over the epochs with an integrity
    evaluation, the diagonal and the AL lines, and the count of each region among the epochs
    the monitor declared available (`available`: HPEB < AL and no fault left detected):
      nominal                HPE <= HPEB <  AL
      misleading             HPEB < HPE  <  AL
      hazardously misleading HPEB <  AL <= HPE
      unavailable            not available (HPEB >= AL, or an alarm: a fault detected and not
                             excluded); HPE > HPEB among them counted apart
    (the runner's `misleading` column is HPE > HPEB whatever the availability; `hazardous` is
    HPE > AL >= HPEB).

(c) the trajectory, east against north, coloured by the epochs' status.
The time series also draws the horizontal σ (√(σ_e² + σ_n²)) and, in a strip below, each
epoch's status (ok, degraded, not_initialized, failed).

Without a truth (no hpe column: the dataset had no groundtruth.csv) every figure but the
Stanford diagram is drawn: HPEB, σ, statuses and the trajectory. Without the integrity columns
(a run without --integrity) the time series has σ and the statuses alone.

Usage: tools/plot_integrity.py RUN/epochs.csv [--faults DATASET/faults.yaml] [--al 6]
                               [--out PREFIX] [--title TEXT]
Writes PREFIX_timeseries.png, PREFIX_trajectory.png and, with a truth, PREFIX_stanford.png
(and PREFIX_stanford_paper.png, PREFIX_stanford_ss.png for the bounds the run has; default
PREFIX: RUN/integrity) and prints their paths.
"""
import argparse
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402

from epochs_csv import read_epochs_csv  # noqa: E402


def number(s):
    if s is None or s == "":
        return math.nan
    if s in ("inf", "+inf"):
        return math.inf
    return float(s)


STATUS_COLOURS = {"ok": "tab:green", "degraded": "tab:orange", "not_initialized": "tab:grey", "failed": "tab:red"}


def read_epochs(path):
    epochs = read_epochs_csv(path, required=("t_gps_s", "status", "e", "n", "sigma_e", "sigma_n"))
    rows, fields = epochs.rows, set(epochs.fields)
    cols = {}
    for name in ("t_gps_s", "hpe", "hpeb", "hpeb_paper", "hpl_ss", "e", "n", "sigma_e", "sigma_n"):
        cols[name] = np.array([number(r.get(name)) for r in rows])
    cols["status"] = np.array([r["status"] for r in rows])
    cols["has_integrity"] = "integrity_evaluated" in fields
    cols["has_truth"] = "hpe" in fields
    cols["evaluated"] = np.array([r.get("integrity_evaluated") == "1" for r in rows])
    cols["available"] = np.array([r.get("available") == "1" for r in rows])
    cols["available_paper"] = np.array([r.get("available_paper") == "1" for r in rows])
    cols["available_ss"] = np.array([r.get("available_ss") == "1" for r in rows])
    cols["has_paper"] = "hpeb_paper" in fields
    cols["has_ss"] = "hpl_ss" in fields
    return cols


def read_faults(path):
    """Fault windows [(label, start_gps_s, end_gps_s)] and the dataset's start (GPS s) or None."""
    if not path:
        return [], None
    try:
        with open(path) as f:
            y = yaml.safe_load(f) or {}
    except (OSError, yaml.YAMLError) as e:
        sys.exit(f"{path}: {e}")
    start = y.get("start_t_ns")
    start = start * 1e-9 if start is not None else None
    out = []
    for i, fl in enumerate(y.get("faults") or []):
        try:
            label = fl["sensor"]
            extra = fl.get("observable") or fl.get("component")
            if extra:
                label += "/" + str(extra)
            if fl.get("satellites"):
                label += " " + " ".join(fl["satellites"])
            out.append((label, float(fl["start_gps_s"]), float(fl["end_gps_s"])))
        except (KeyError, TypeError, ValueError) as e:
            sys.exit(f"{path}: faults[{i}]: missing or bad field {e}")
    return out, start


def stanford_counts(hpe, hpeb, available, al):
    av = available & (hpeb < al)
    nominal = np.sum(av & (hpe <= hpeb))
    misleading = np.sum(av & (hpeb < hpe) & (hpe < al))
    hazardous = np.sum(av & (hpe >= al))
    unavailable = np.sum(~av)
    unavailable_mi = np.sum(~av & (hpe > hpeb))
    return int(nominal), int(misleading), int(hazardous), int(unavailable), int(unavailable_mi)


def plot_statuses(ax, t, status):
    for name, c in STATUS_COLOURS.items():
        sel = status == name
        if np.any(sel):
            ax.vlines(t[sel], 0, 1, color=c, lw=1.0, label=f"{name} ({int(sel.sum())})")
    ax.set_yticks([])
    ax.set_ylim(0, 1)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -1.6), ncol=4, fontsize=8, frameon=False)


def plot_timeseries(ep, faults, t0, al, title, path):
    t = ep["t_gps_s"] - t0
    ev = ep["evaluated"]
    fig, (ax, strip) = plt.subplots(2, 1, figsize=(10, 4.8), sharex=True, gridspec_kw={"height_ratios": [6, 1]})
    colours = plt.cm.Set2.colors
    windows = {}  # faults of the same window (accelerometer + gyroscope) shaded once
    for label, a, b in faults:
        windows.setdefault((a, b), []).append(label)
    seen = {}
    for (a, b), labels in sorted(windows.items()):
        label = " + ".join(labels)
        c = seen.get(label, colours[len(seen) % len(colours)])
        ax.axvspan(a - t0, b - t0, color=c, alpha=0.3, lw=0, label=None if label in seen else f"fault: {label}")
        seen[label] = c
    if ep["has_truth"]:
        ax.plot(t, ep["hpe"], color="tab:blue", lw=0.8, label="HPE")
    sigma_h = np.hypot(ep["sigma_e"], ep["sigma_n"])
    solved = np.isin(ep["status"], ("ok", "degraded"))
    ax.plot(t, np.where(solved, sigma_h, np.nan), color="tab:green", lw=0.8, label="σ_h")
    hpeb = np.where(ev, ep["hpeb"], np.nan)
    finite = np.isfinite(hpeb)
    ax.plot(t[ev], np.where(finite, hpeb, np.nan)[ev], color="tab:red", lw=1.0, label="HPEB")
    if ep["has_paper"]:
        hp = np.where(ev, ep["hpeb_paper"], np.nan)
        ax.plot(t[ev], np.where(np.isfinite(hp), hp, np.nan)[ev], color="tab:purple", lw=0.9, ls="--",
                label="HPEB (paper variant)")
    if ep["has_ss"]:
        hs = np.where(ev, ep["hpl_ss"], np.nan)
        ax.plot(t[ev], np.where(np.isfinite(hs), hs, np.nan)[ev], color="tab:orange", lw=0.9, ls=":",
                label="HPL (solution separation)")
    inf_t = t[ev & ~np.isfinite(ep["hpeb"])]
    drawn = np.concatenate([ep["hpe"], np.where(ev, ep["hpeb"], np.nan), np.where(solved, sigma_h, np.nan)])
    drawn = drawn[np.isfinite(drawn)]
    top = max(2.0 * al, drawn.max() * 1.05 if drawn.size else al)
    top = min(top, 10.0 * al)
    if inf_t.size:
        ax.plot(inf_t, np.full(inf_t.shape, top * 0.98), "|", color="grey", ms=6, label="HPEB ∞ (unavailable)")
    mis = ev & (ep["hpe"] > ep["hpeb"])
    if np.any(mis):
        ax.plot(t[mis], np.minimum(ep["hpe"][mis], top * 0.98), "x", color="black", ms=4,
                label=f"HPE > HPEB ({int(mis.sum())})")
    ax.axhline(al, color="k", ls=":", lw=1, label=f"AL {al:g} m")
    ax.set_ylim(0, top)
    ax.set_xlim(np.nanmin(t), np.nanmax(t))
    strip.set_xlabel("time since the start of the dataset [s]" if t0 != ep["t_gps_s"][0] else "time [s]")
    ax.set_ylabel("horizontal [m]")
    ax.set_title(title if ep["has_truth"] else f"{title} (no truth)")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=8, ncol=2)
    plot_statuses(strip, t, ep["status"])
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_trajectory(ep, title, path):
    fig, ax = plt.subplots(figsize=(6.4, 6.0))
    has = np.isfinite(ep["e"]) & np.isfinite(ep["n"]) & np.isin(ep["status"], ("ok", "degraded"))
    for name, c in STATUS_COLOURS.items():
        sel = has & (ep["status"] == name)
        if np.any(sel):
            ax.plot(ep["e"][sel], ep["n"][sel], ".", color=c, ms=2, label=f"{name} ({int(sel.sum())})")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_title(f"{title}: trajectory (ENU at the run's origin)", fontsize=10)
    ax.grid(alpha=0.3)
    if np.any(has):
        ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


# The bounds a run can have: column, its availability column, the axis label.
BOUNDS = {"hpeb": ("available", "HPEB (fused)"),
          "hpeb_paper": ("available_paper", "HPEB, paper variant"),
          "hpl_ss": ("available_ss", "HPL, solution separation")}


def plot_stanford(ep, al, title, path, variant="hpeb"):
    ev = ep["evaluated"] & np.isfinite(ep["hpe"])
    hpe = ep["hpe"][ev]
    hpeb = ep[variant][ev]
    available = ep[BOUNDS[variant][0]][ev]
    lim = 2.5 * al
    n_bins = 100
    # Clip into the last bin so that every epoch is drawn (∞ bounds and large errors at the edge).
    x = np.minimum(hpe, lim * (1 - 1e-9))
    y = np.minimum(np.where(np.isnan(hpeb), lim, hpeb), lim * (1 - 1e-9))
    fig, ax = plt.subplots(figsize=(6.4, 5.6))
    if hpe.size:
        h = ax.hist2d(x, y, bins=n_bins, range=[[0, lim], [0, lim]], norm=LogNorm(), cmap="viridis", cmin=1)
        fig.colorbar(h[3], ax=ax, label="epochs")
    ax.plot([0, lim], [0, lim], "k-", lw=0.8)
    ax.axvline(al, color="k", ls=":", lw=1)
    ax.axhline(al, color="k", ls=":", lw=1)
    nom, mis, haz, una, una_mi = stanford_counts(hpe, hpeb, available, al)
    box = dict(boxstyle="round", fc="white", alpha=0.8)
    ax.text(0.3 * al, 0.75 * al, f"nominal\n{nom}", ha="center", fontsize=9, bbox=box)
    ax.text(0.75 * al, 0.3 * al, f"misleading\n{mis}", ha="center", fontsize=9, bbox=box)
    ax.text(1.7 * al, 0.5 * al, f"hazardously\nmisleading\n{haz}", ha="center", fontsize=9, bbox=box)
    ax.text(0.9 * al, 1.9 * al, f"unavailable or alarm\n{una} (of which HPE > HPEB: {una_mi})", ha="center",
            fontsize=9, bbox=box)
    ax.set_xlim(0, lim)
    ax.set_ylim(0, lim)
    ax.set_xlabel("HPE [m]")
    ax.set_ylabel(BOUNDS[variant][1] + " [m]")
    ax.set_title(f"{title}\n{hpe.size} epochs; values beyond {lim:g} m drawn at the edge", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return nom, mis, haz, una, una_mi


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("epochs_csv")
    ap.add_argument("--faults", help="the dataset's faults.yaml (shades the fault windows)")
    ap.add_argument("--al", type=float, default=6.0, help="horizontal alert limit [m] (default 6)")
    ap.add_argument("--out", help="output prefix (default: the run folder's integrity)")
    ap.add_argument("--title", default=None)
    a = ap.parse_args()
    ep = read_epochs(a.epochs_csv)
    faults, start = read_faults(a.faults)
    t0 = start if start is not None else ep["t_gps_s"][0]
    prefix = a.out or os.path.join(os.path.dirname(os.path.abspath(a.epochs_csv)), "integrity")
    title = a.title or os.path.relpath(os.path.dirname(os.path.abspath(a.epochs_csv)))
    ts = prefix + "_timeseries.png"
    tr = prefix + "_trajectory.png"
    plot_timeseries(ep, faults, t0, a.al, title, ts)
    plot_trajectory(ep, title, tr)
    print(ts)
    print(tr)
    if not ep["has_integrity"] or not np.any(ep["evaluated"]):
        print(f"  {title}: no epoch with an integrity evaluation: no HPEB drawn", file=sys.stderr)
    if not ep["has_truth"]:
        print(f"  {title}: no truth (no hpe column): no HPE and no Stanford diagram", file=sys.stderr)
        return
    st = prefix + "_stanford.png"
    counts = plot_stanford(ep, a.al, title, st)
    print(st)
    for variant, has, suffix in (("hpeb_paper", "has_paper", "paper"), ("hpl_ss", "has_ss", "ss")):
        if ep[has]:
            path = f"{prefix}_stanford_{suffix}.png"
            plot_stanford(ep, a.al, title, path, variant)
            print(path)
    nom, mis, haz, una, una_mi = counts
    print(f"  {title}: Stanford (fused, AL {a.al:g} m): nominal {nom}, misleading {mis}, hazardously misleading {haz}, "
          f"unavailable or alarm {una} (HPE > HPEB among them: {una_mi})", file=sys.stderr)


if __name__ == "__main__":
    main()
