#!/usr/bin/python3
"""Draws the figures of `imgiv consistency` from its consistency.json.

Top row: the pooled NEES histogram of all epochs against the chi-square(3) density, and the
per-seed mean NEES with the pooled mean and its 95 % interval. Bottom row: the normalized
errors e/sigma of E, N and U against N(0, 1). With an outage section, its NEES histogram is
drawn over the whole run's.

usage: plot_consistency.py consistency.json [--out consistency.png]
"""
import argparse
import json
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def density(hist):
    counts = np.asarray(hist["counts"], dtype=float)
    edges = np.linspace(hist["lo"], hist["hi"], len(counts) + 1)
    total = counts.sum() + hist["below"] + hist["above"]
    width = edges[1] - edges[0]
    return edges, counts / max(total, 1.0) / width


def chi2_3(x):
    # chi-square density with 3 degrees of freedom: sqrt(x) exp(-x/2) / sqrt(2 pi)
    return np.sqrt(x) * np.exp(-x / 2.0) / math.sqrt(2.0 * math.pi)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("json")
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    with open(a.json) as f:
        j = json.load(f)
    out = a.out or a.json.rsplit(".", 1)[0] + ".png"
    fig, ax = plt.subplots(2, 3, figsize=(14, 8))
    c = j["config"]
    title = f"imgiv consistency: seeds {c['seeds']}, {c['duration_s']:g} s, faults {c['faults']}"
    if c.get("gnss_outage_s"):
        title += f", GNSS outage {c['gnss_outage_s'][0]:g}-{c['gnss_outage_s'][1]:g} s"
    fig.suptitle(title)

    edges, d = density(j["all"]["histograms"]["nees"])
    ax[0, 0].stairs(d, edges, label=f"all epochs (mean {j['all']['nees_mean']:.2f})")
    if "outage" in j and j["outage"]["epochs"]:
        e2, d2 = density(j["outage"]["histograms"]["nees"])
        ax[0, 0].stairs(d2, e2, label=f"outage + after (mean {j['outage']['nees_mean']:.2f})")
    x = np.linspace(0.01, edges[-1], 400)
    ax[0, 0].plot(x, chi2_3(x), "k--", label="χ²(3)")
    ax[0, 0].set_xlabel("NEES eᵀP⁻¹e (3-D ENU position)")
    ax[0, 0].set_ylabel("density")
    ax[0, 0].legend()

    seeds = [r["seed"] for r in j["per_seed"]]
    nees = [r["nees_mean"] if r["nees_mean"] is not None else np.nan for r in j["per_seed"]]
    ax[0, 1].plot(seeds, nees, "o", ms=3, label="per seed")
    ax[0, 1].axhline(3.0, color="k", ls="--", label="3")
    lo, hi = j["all"]["nees_mean_95"]
    ax[0, 1].axhline(j["all"]["nees_mean"], color="C1", label="pooled")
    if lo is not None and hi is not None:
        ax[0, 1].axhspan(lo, hi, color="C1", alpha=0.2, label="95 % over seeds")
    ax[0, 1].set_xlabel("seed")
    ax[0, 1].set_ylabel("mean NEES of the run")
    ax[0, 1].legend()
    ax[0, 2].axis("off")
    lines = [f"epochs {j['all']['epochs']}, runs {j['all']['runs']}",
             f"mean H error {j['h_mean_m']:.3f} m;",
             f"  where SPP has a fix {j.get('h_mean_where_spp_m', math.nan):.3f} m (SPP {j['spp_h_mean_m']:.3f} m)"]
    for chk in j["checks"]:
        lines.append(f"{'pass' if chk['pass'] else 'FAIL'}  {chk['what']}: {chk['value']:.4g}")
    ax[0, 2].text(0.0, 1.0, "\n".join(lines), va="top", family="monospace", fontsize=9)

    g = np.linspace(-6, 6, 400)
    for i, axis in enumerate("enu"):
        e, dn = density(j["all"]["histograms"]["normalized_error"][axis])
        r = j["all"]["ratio"][axis]
        ax[1, i].stairs(dn, e, label=f"{axis.upper()}: RMS(e)/RMS(σ) {r:.2f}")
        ax[1, i].plot(g, np.exp(-g * g / 2) / math.sqrt(2 * math.pi), "k--", label="N(0, 1)")
        ax[1, i].set_xlabel(f"e_{axis.upper()} / σ_{axis.upper()}")
        ax[1, i].legend()
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
