#!/usr/bin/python3
"""Scores imgiv spp's CSV of a simulated dataset against its ground truth.

Reads DATASET/spp.csv (imgiv spp --csv), DATASET/groundtruth.csv and DATASET/config.yaml
(truth frame and ENU origin), prints horizontal/vertical error statistics and the count of
epochs whose HPL/VPL fails to bound the error, and writes DATASET/spp_summary.json.
"""
import bisect
import csv
import json
import math
import sys

import yaml

A, F = 6378137.0, 1.0 / 298.257223563
E2 = F * (2 - F)


def geodetic_to_ecef(lat, lon, h):
    n = A / math.sqrt(1 - E2 * math.sin(lat) ** 2)
    return ((n + h) * math.cos(lat) * math.cos(lon), (n + h) * math.cos(lat) * math.sin(lon),
            (n * (1 - E2) + h) * math.sin(lat))


def ecef_to_enu(d, lat, lon):
    sl, cl, sp, cp = math.sin(lon), math.cos(lon), math.sin(lat), math.cos(lat)
    return (-sl * d[0] + cl * d[1], -sp * cl * d[0] - sp * sl * d[1] + cp * d[2],
            cp * cl * d[0] + cp * sl * d[1] + sp * d[2])


def main(dataset):
    cfg = yaml.safe_load(open(f"{dataset}/config.yaml"))
    truth_cfg = cfg["truth"]
    lat0 = math.radians(truth_cfg["origin_latitude_deg"])
    lon0 = math.radians(truth_cfg["origin_longitude_deg"])
    h0 = truth_cfg["origin_height_m"]
    if abs(truth_cfg.get("yaw_w_to_enu_rad", 0.0)) > 0:
        sys.exit("score_spp.py: truth frame w is rotated from ENU; not supported")
    o = geodetic_to_ecef(lat0, lon0, h0)
    truth = {}
    with open(f"{dataset}/groundtruth.csv") as f:
        rows = csv.reader(f)
        for row in rows:
            if not row or not row[0].strip().lstrip("-").isdigit():
                continue
            truth[int(row[0])] = tuple(float(x) for x in row[1:4])
    times = sorted(truth)
    he, ve, bad_h, bad_v, n = [], [], 0, 0, 0
    with open(f"{dataset}/spp.csv") as f:
        for r in csv.DictReader(f):
            if r["valid"] != "1":
                continue
            t_ns = round((int(r["week"]) * 604800 + float(r["tow"])) * 1e9)
            # Nearest truth sample (the IMU rate is a multiple of the GNSS rate).
            i = bisect.bisect_left(times, t_ns)
            cand = [times[j] for j in (i - 1, i) if 0 <= j < len(times)]
            tt = min(cand, key=lambda c: abs(c - t_ns))
            if abs(tt - t_ns) > 5e6:
                continue
            p = truth[tt]
            enu = ecef_to_enu((float(r["x_m"]) - o[0], float(r["y_m"]) - o[1], float(r["z_m"]) - o[2]), lat0, lon0)
            e = (enu[0] - p[0], enu[1] - p[1], enu[2] - p[2])
            h, v = math.hypot(e[0], e[1]), abs(e[2])
            he.append(h)
            ve.append(v)
            n += 1
            bad_h += h > float(r["hpl_m"])
            bad_v += v > float(r["vpl_m"])
    if n == 0:
        sys.exit("no valid SPP epoch to score")
    he_s, ve_s = sorted(he), sorted(ve)
    summary = {
        "epochs": n,
        "horizontal_mean_m": sum(he) / n, "horizontal_rms_m": math.sqrt(sum(x * x for x in he) / n),
        "horizontal_p95_m": he_s[int(0.95 * (n - 1))],
        "vertical_mean_m": sum(ve) / n, "vertical_rms_m": math.sqrt(sum(x * x for x in ve) / n),
        "vertical_p95_m": ve_s[int(0.95 * (n - 1))],
        "epochs_hpl_below_error": bad_h, "epochs_vpl_below_error": bad_v,
    }
    json.dump(summary, open(f"{dataset}/spp_summary.json", "w"), indent=2)
    for k, v in summary.items():
        print(f"  {k:28s} {v:.3f}" if isinstance(v, float) else f"  {k:28s} {v}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out/sports-field")
