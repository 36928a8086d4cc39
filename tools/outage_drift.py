#!/usr/bin/python3
"""Drift, consistency and integrity of `imgiv run` outputs through a GNSS outage.

Reads each run folder's epochs.csv (a run on a simulated dataset, whose truth columns the run
writes) and prints, per run and pooled over the runs:

  drift     horizontal error at the last epoch before the outage end, over the horizontal
            distance the truth walked from the outage start to that epoch (%)
  E/N/U     RMS error / RMS sigma per axis over the outage epochs, pooled (sum of squared
            errors over sum of squared sigmas, each run's epochs counted once)
  before    the same over the HOLD s before the outage (what the outage starts from)
  growth    the same for what the outage adds: the error minus the error at the outage's
            first epoch, against sqrt(sigma^2 - sigma0^2) (sigma0 that epoch's sigma; epochs
            whose sigma is below sigma0 are left out). With no information on the absolute
            position in the outage, the error at an outage epoch is the start's error plus
            the error grown since, independent of it: a U ratio far above one with a growth
            ratio near one is an optimistic sigma inherited from before the outage
  reconv    re-convergence after GNSS returns: the time from the outage end to the first
            epoch from which the horizontal error stays, for HOLD s (10), within MARGIN m
            (0.5) of the largest horizontal error of the HOLD s before the outage; "never"
            when it does not within the run
  solve     keyframe solve_ms p50 / p99 of the whole run (keyframe rows)
  integrity with --integrity runs: over the outage epochs whose integrity was evaluated (the
            keyframes), how many were available and how many misleading (horizontal error >
            HPEB while available), and the largest horizontal error / HPEB of the available ones

Outage times are seconds from the run's first epoch, as `imgiv run --gnss-outage` counts them.

usage: outage_drift.py RUN_DIR... [--outage START END] [--hold S] [--margin M]
"""
import argparse
import math
import os
import sys

from epochs_csv import read_epochs_csv


def read_epochs(run_dir):
    """The epoch rows of run_dir/epochs.csv as dicts of floats (non-numbers kept as text)."""
    rows = []
    for raw in read_epochs_csv(os.path.join(run_dir, "epochs.csv")).rows:
        row = {}
        for key, text in raw.items():
            try:
                row[key] = float(text)
            except (TypeError, ValueError):
                row[key] = text
        rows.append(row)
    if not rows or "err_e" not in rows[0]:
        raise SystemExit(f"{run_dir}: epochs.csv has no truth columns (a run on a simulated dataset?)")
    return rows


def finite(row, *keys):
    return all(isinstance(row.get(k), float) and math.isfinite(row[k]) for k in keys)


def horizontal_error(row):
    return math.hypot(row["err_e"], row["err_n"])


def percentile(values, q):
    """Linear interpolation between order statistics (numpy's default)."""
    if not values:
        return float("nan")
    s = sorted(values)
    pos = q / 100.0 * (len(s) - 1)
    lo = math.floor(pos)
    hi = min(lo + 1, len(s) - 1)
    return s[lo] + (s[hi] - s[lo]) * (pos - lo)


def drift_percent(outage_rows):
    """H error at the last outage epoch over the truth's horizontal path length in the outage."""
    walked = 0.0
    for a, b in zip(outage_rows, outage_rows[1:]):
        walked += math.hypot(b["truth_e"] - a["truth_e"], b["truth_n"] - a["truth_n"])
    if walked <= 0.0:
        return float("nan"), walked
    return 100.0 * horizontal_error(outage_rows[-1]) / walked, walked


def squared_sums(rows):
    """Per axis, (sum of squared errors, sum of squared sigmas) over the rows with a sigma."""
    sums = {}
    for axis in "enu":
        valid = [r for r in rows if finite(r, "sigma_" + axis)]
        sums[axis] = (sum(r["err_" + axis] ** 2 for r in valid), sum(r["sigma_" + axis] ** 2 for r in valid))
    return sums


def growth_sums(outage_rows):
    """squared_sums of what the outage adds: e - e0 against sigma^2 - sigma0^2 (first outage epoch)."""
    first = outage_rows[0]
    sums = {}
    for axis in "enu":
        e0, s0 = first["err_" + axis], first.get("sigma_" + axis)
        grown = [(r["err_" + axis] - e0, r["sigma_" + axis] ** 2 - s0 ** 2) for r in outage_rows[1:]
                 if finite(r, "sigma_" + axis) and isinstance(s0, float) and r["sigma_" + axis] >= s0]
        sums[axis] = (sum(d * d for d, _ in grown), sum(v for _, v in grown))
    return sums


def reconvergence_s(rows, t_of, start, end, hold, margin):
    """Seconds after `end` until the H error stays within margin of the pre-outage maximum."""
    before = [horizontal_error(r) for r in rows if start - hold <= t_of(r) < start]
    if not before:
        return float("nan")
    level = max(before) + margin
    after = [r for r in rows if t_of(r) >= end]
    for i, r in enumerate(after):
        window = [a for a in after[i:] if t_of(a) < t_of(r) + hold]
        if t_of(after[-1]) < t_of(r) + hold:
            break  # not enough run left to hold for `hold` seconds
        if all(horizontal_error(a) <= level for a in window):
            return t_of(r) - end
    return float("inf")


def integrity_counts(outage_rows):
    """(evaluated, available, misleading, max H error / HPEB) over the outage epochs, or None
    without integrity columns."""
    if not outage_rows or "hpeb" not in outage_rows[0]:
        return None
    evaluated = [r for r in outage_rows if r.get("integrity_evaluated", 1.0) == 1.0]
    available = [r for r in evaluated if r.get("available") == 1.0 and finite(r, "hpeb")]
    misleading = sum(1 for r in available if horizontal_error(r) > r["hpeb"])
    worst = max((horizontal_error(r) / r["hpeb"] for r in available), default=float("nan"))
    return len(evaluated), len(available), misleading, worst


def evaluate_run(run_dir, start, end, hold, margin):
    rows = [r for r in read_epochs(run_dir) if finite(r, "err_e", "err_n", "err_u", "truth_e", "truth_n")]
    t0 = rows[0]["t_gps_s"]

    def t_of(r):
        return r["t_gps_s"] - t0

    outage = [r for r in rows if start <= t_of(r) < end]
    if len(outage) < 2:
        raise SystemExit(f"{run_dir}: fewer than two epochs in the outage [{start}, {end}) s")
    drift, walked = drift_percent(outage)
    before = [r for r in rows if start - hold <= t_of(r) < start]
    solve = [r["solve_ms"] for r in rows if r.get("keyframe") == 1.0 and finite(r, "solve_ms")]
    return {
        "run": run_dir,
        "drift_pct": drift,
        "walked_m": walked,
        "sums": squared_sums(outage),
        "sums_before": squared_sums(before),
        "sums_growth": growth_sums(outage),
        "reconv_s": reconvergence_s(rows, t_of, start, end, hold, margin),
        "solve_p50": percentile(solve, 50),
        "solve_p99": percentile(solve, 99),
        "integrity": integrity_counts(outage),
        "outage_epochs": len(outage),
    }


def ratio(err2, sig2):
    return math.sqrt(err2 / sig2) if sig2 > 0 else float("nan")


def print_report(results):
    print("run,drift_pct,walked_m,ratio_e,ratio_n,ratio_u,before_u,growth_u,reconv_s,solve_p50_ms,solve_p99_ms,"
          "outage_epochs,evaluated,available,misleading,max_hpe_over_hpeb")
    for r in results:
        ratios = [ratio(*r["sums"][a]) for a in "enu"] + [ratio(*r["sums_before"]["u"]), ratio(*r["sums_growth"]["u"])]
        integrity = ",".join(f"{x:.3g}" for x in r["integrity"]) if r["integrity"] else ",,,"
        print(f"{r['run']},{r['drift_pct']:.2f},{r['walked_m']:.1f}," + ",".join(f"{x:.3f}" for x in ratios) +
              f",{r['reconv_s']:.1f},{r['solve_p50']:.1f},{r['solve_p99']:.1f},{r['outage_epochs']},{integrity}")
    drifts = [r["drift_pct"] for r in results]
    reconv = [r["reconv_s"] for r in results]
    print(f"pooled over {len(results)} runs:")
    print(f"  drift median / worst: {percentile(drifts, 50):.2f} / {max(drifts):.2f} %")
    for label, key in (("outage", "sums"), ("before the outage", "sums_before"), ("growth in the outage", "sums_growth")):
        pooled = [ratio(sum(r[key][a][0] for r in results), sum(r[key][a][1] for r in results)) for a in "enu"]
        print(f"  RMS error / RMS sigma E / N / U, {label}: " + " / ".join(f"{x:.2f}" for x in pooled))
    print(f"  re-convergence median / worst: {percentile(reconv, 50):.1f} / {max(reconv):.1f} s")
    print(f"  solve p50 / p99, median over runs: {percentile([r['solve_p50'] for r in results], 50):.1f} / "
          f"{percentile([r['solve_p99'] for r in results], 50):.1f} ms")
    with_integrity = [r["integrity"] for r in results if r["integrity"]]
    if with_integrity:
        evaluated = sum(e for e, _, _, _ in with_integrity)
        avail = sum(a for _, a, _, _ in with_integrity)
        worst = max((w for _, a, _, w in with_integrity if a > 0), default=float("nan"))
        print(f"  outage integrity: {sum(m for _, _, m, _ in with_integrity)} misleading of {avail} available "
              f"(availability {avail / max(evaluated, 1):.3f} over {evaluated} evaluated outage epochs), "
              f"largest H error / HPEB {worst:.2f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0], epilog=__doc__.split("\n\n", 1)[1],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="run folders (imgiv run --out)")
    ap.add_argument("--outage", nargs=2, type=float, default=[100.0, 160.0], metavar=("START", "END"),
                    help="outage span, s from the first epoch (default 100 160)")
    ap.add_argument("--hold", type=float, default=10.0, help="re-convergence hold time, s (default 10)")
    ap.add_argument("--margin", type=float, default=0.5, help="re-convergence margin, m (default 0.5)")
    a = ap.parse_args()
    start, end = a.outage
    print_report([evaluate_run(d, start, end, a.hold, a.margin) for d in a.runs])
    return 0


if __name__ == "__main__":
    sys.exit(main())
