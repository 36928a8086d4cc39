#!/usr/bin/python3
"""RTKLIB's single-point solution of a recording beside imgiv's (docs/gnss.md).

Writes rnx2rtkp's options (tools/rtklib_spp.conf: single mode, L1, broadcast ephemerides, Klobuchar, Saastamoinen,
no RAIM FDE: the models of `imgiv spp`), runs rnx2rtkp (Debian package rtklib) on OBS and its
navigation files, and prints the horizontal error's mean, RMS and 95th percentile against the
truth for RTKLIB, and for `imgiv spp`'s .pos and a fused run's epochs.csv when given (the fused
run over its epochs not failed, and over those of them that RTKLIB solves). With
--check-tolerance it compares imgiv's SPP with RTKLIB's epoch by epoch and exits 1 when a common
epoch's 3-D difference exceeds the tolerance (or none is common); exit 77 when rnx2rtkp is absent.

  tools/rtklib_spp.py --obs OBS --nav NAV [--nav NAV ...] --truth-ecef X,Y,Z | --truth-llh LAT,LON,H
                      [--systems GRECJ] [--elevation-mask 15] [--start 'Y/M/D h:m:s' --end ...]
                      [--imgiv-pos FILE.pos] [--fused-epochs epochs.csv] [--check-tolerance M]
                      [--work DIR]
"""
import argparse
import math
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

from epochs_csv import read_epochs_csv

WGS84_A = 6378137.0
WGS84_F = 1.0 / 298.257223563
RTKLIB_NAVSYS = {"G": 1, "R": 4, "E": 8, "J": 16, "C": 32}  # pos1-navsys bits


def geodetic_to_ecef(lat_deg, lon_deg, h):
    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    e2 = WGS84_F * (2.0 - WGS84_F)
    n = WGS84_A / math.sqrt(1.0 - e2 * math.sin(lat) ** 2)
    return np.array([(n + h) * math.cos(lat) * math.cos(lon), (n + h) * math.cos(lat) * math.sin(lon),
                     (n * (1.0 - e2) + h) * math.sin(lat)])


def ecef_to_enu_rotation(ecef):
    x, y, z = ecef
    lon = math.atan2(y, x)
    lat = math.atan2(z, math.hypot(x, y) * (1.0 - WGS84_F * (2.0 - WGS84_F)))  # geodetic at h = 0: 1e-7 rad off at 100 m
    sl, cl, sp, cp = math.sin(lon), math.cos(lon), math.sin(lat), math.cos(lat)
    return np.array([[-sl, cl, 0.0], [-sp * cl, -sp * sl, cp], [cp * cl, cp * sl, sp]])


def write_options(path, systems, elevation_mask_deg):
    """tools/rtklib_spp.conf (the one copy of the options) with the mask and the systems."""
    navsys = sum(RTKLIB_NAVSYS[c] for c in systems)
    with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "rtklib_spp.conf")) as f:
        common = f.read()
    with open(path, "w") as f:
        f.write(common + f"pos1-elmask        ={elevation_mask_deg}\npos1-navsys        ={navsys}\n")


def read_pos(path):
    """{round(week·604800 + tow, 1): ECEF} of an llh .pos (RTKLIB's, or imgiv spp's)."""
    out = {}
    with open(path) as f:
        for line in f:
            if line.startswith("%") or not line.strip():
                continue
            v = line.split()
            t = round(int(v[0]) * 604800 + float(v[1]), 1)
            out[t] = geodetic_to_ecef(float(v[2]), float(v[3]), float(v[4]))
    return out


def horizontal_stats(errors):
    h = np.sort(np.asarray(errors))
    if h.size == 0:
        return "no epoch"
    p95 = h[min(h.size - 1, int(math.ceil(0.95 * h.size)) - 1)]
    return f"{h.size} epochs, H mean {h.mean():.2f} m, RMS {math.sqrt((h ** 2).mean()):.2f} m, p95 {p95:.2f} m"


def fused_errors(path):
    """Horizontal errors of a run's epochs.csv (err_e, err_n) over the epochs not failed, by GPS
    time rounded to 0.1 s as read_pos keys RTKLIB's epochs."""
    rows = read_epochs_csv(path, required=("t_gps_s", "status", "err_e", "err_n")).rows
    return {round(float(r["t_gps_s"]), 1): math.hypot(float(r["err_e"]), float(r["err_n"])) for r in rows
            if r["status"] != "failed" and r["err_e"] not in ("", "nan")}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--obs", required=True)
    ap.add_argument("--nav", action="append", required=True)
    truth = ap.add_mutually_exclusive_group(required=True)
    truth.add_argument("--truth-ecef")
    truth.add_argument("--truth-llh")
    ap.add_argument("--systems", default="GRECJ")
    ap.add_argument("--elevation-mask", type=float, default=15.0)
    ap.add_argument("--start")
    ap.add_argument("--end")
    ap.add_argument("--imgiv-pos")
    ap.add_argument("--fused-epochs")
    ap.add_argument("--check-tolerance", type=float)
    ap.add_argument("--work")
    a = ap.parse_args()
    rnx2rtkp = shutil.which("rnx2rtkp")
    if rnx2rtkp is None:
        print("rnx2rtkp (Debian package rtklib) is not installed: skipped")
        return 77
    t = [float(x) for x in (a.truth_ecef or a.truth_llh).split(",")]
    truth_ecef = np.array(t) if a.truth_ecef else geodetic_to_ecef(*t)
    R = ecef_to_enu_rotation(truth_ecef)
    work = a.work or tempfile.mkdtemp(prefix="rtklib_spp_")
    os.makedirs(work, exist_ok=True)
    conf, pos = os.path.join(work, "spp.conf"), os.path.join(work, "rtklib.pos")
    write_options(conf, a.systems, a.elevation_mask)
    cmd = [rnx2rtkp, "-k", conf, "-o", pos]
    if a.start:
        cmd += ["-ts"] + a.start.split()
    if a.end:
        cmd += ["-te"] + a.end.split()
    subprocess.run(cmd + [a.obs] + a.nav, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    rtk = read_pos(pos)
    print(f"RTKLIB rnx2rtkp single: {horizontal_stats([np.linalg.norm((R @ (x - truth_ecef))[:2]) for x in rtk.values()])}")
    status = 0
    if a.imgiv_pos:
        ours = read_pos(a.imgiv_pos)
        common = sorted(set(ours) & set(rtk))
        print(f"imgiv spp (same epochs): "
              f"{horizontal_stats([np.linalg.norm((R @ (ours[k] - truth_ecef))[:2]) for k in common])}")
        diff = [np.linalg.norm(ours[k] - rtk[k]) for k in common]
        if diff:
            print(f"imgiv spp - RTKLIB, 3-D: {len(diff)} common epochs, largest {max(diff):.2e} m, "
                  f"median {float(np.median(diff)):.2e} m")
        if a.check_tolerance is not None and (not diff or max(diff) > a.check_tolerance):
            print(f"FAIL: {'no common epoch' if not diff else 'a difference above'} {a.check_tolerance} m")
            status = 1
    if a.fused_epochs:
        fused = fused_errors(a.fused_epochs)
        print(f"fused (epochs.csv): {horizontal_stats(list(fused.values()))}")
        print(f"fused (RTKLIB's epochs): {horizontal_stats([fused[k] for k in sorted(set(fused) & set(rtk))])}")
    if not a.work:
        shutil.rmtree(work)
    return status


if __name__ == "__main__":
    sys.exit(main())
