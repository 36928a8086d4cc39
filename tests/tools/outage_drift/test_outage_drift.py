#!/usr/bin/python3
"""tools/outage_drift.py on a hand-made epochs.csv whose figures are worked out by hand.

1 Hz epochs over 0..40 s, outage [10, 20). The truth walks east at 1 m/s, so 9 m from the first
outage epoch (10 s) to the last (19 s). The east error is 0.3 (t - 10) m in the outage (2.7 m at
19 s: drift 30 %), 2, 1, 0.5 m at 20, 21, 22 s and 0 later; the north error is 0.2 m at 5 s and 0
elsewhere (pre-outage level 0.2 + 0.5 m margin: back within it at 22 s, re-convergence 2 s).
E and N sigmas are 1 m. The up error is 1 m against a sigma of 2 m before the outage (ratio
0.5); in it, 1 + 2 sqrt(t - 10) m against sqrt(4 + (t - 10)) m: the growth is 2 sqrt(k) against a
variance grown by k (ratio 2), the outage ratio is summed in the test. HPEB 2 m in
the outage, integrity evaluated except at 11 s, available except at 10 and 11 s: misleading at
17, 18, 19 s (2.1, 2.4, 2.7 m), 3 of 8 available of 9 evaluated, the largest H error / HPEB 1.35.
"""
import math
import os
import subprocess
import sys
import tempfile

TOOL = os.path.join(os.path.dirname(__file__), "..", "..", "..", "tools", "outage_drift.py")
COLUMNS = "t_gps_s,keyframe,e,n,u,sigma_e,sigma_n,sigma_u,solve_ms,integrity_evaluated,hpeb,vpeb,available," \
          "truth_e,truth_n,truth_u,err_e,err_n,err_u"


def east_error(t):
    if 10 <= t < 20:
        return 0.3 * (t - 10)
    return {20: 2.0, 21: 1.0, 22: 0.5}.get(t, 0.0)


def up_error(t):
    return 1.0 + 2.0 * math.sqrt(t - 10) if 10 <= t < 20 else 1.0


def up_sigma(t):
    return math.sqrt(4.0 + (t - 10)) if 10 <= t < 20 else 2.0


def write_run(folder):
    with open(os.path.join(folder, "epochs.csv"), "w") as f:
        f.write("# ENU origin: hand-made\n" + COLUMNS + "\n")
        for t in range(41):
            err_n = 0.2 if t == 5 else 0.0
            available = 0 if t in (10, 11) else 1
            evaluated = 0 if t == 11 else 1
            solve = 10.0 * (t % 4 + 1)  # 10, 20, 30, 40 ms on the keyframes
            f.write(f"{1000 + t},1,0,0,0,1,1,{up_sigma(t)},{solve},{evaluated},2,3,{available},{t},0,0,{east_error(t)},{err_n},"
                    f"{up_error(t)}\n")


def check(condition, what):
    if not condition:
        print("FAILED:", what)
        sys.exit(1)


def main():
    with tempfile.TemporaryDirectory() as d:
        write_run(d)
        out = subprocess.run([sys.executable, TOOL, d, "--outage", "10", "20"], capture_output=True, text=True,
                             check=True).stdout
    print(out)
    header, values = (line.split(",") for line in out.splitlines()[:2])
    row = {name: float(x) for name, x in zip(header[1:], values[1:])}
    check(abs(row["drift_pct"] - 30.0) < 1e-9 and abs(row["walked_m"] - 9.0) < 1e-9, "drift 2.7 m over 9 m")
    # E: sqrt(sum (0.3 k)^2, k = 0..9 / 10) against sigma 1
    expected_e = math.sqrt(sum((0.3 * k) ** 2 for k in range(10)) / 10)
    expected_u = math.sqrt(sum(up_error(t) ** 2 for t in range(10, 20)) / sum(up_sigma(t) ** 2 for t in range(10, 20)))
    check(abs(row["ratio_e"] - round(expected_e, 3)) < 1e-9 and row["ratio_n"] == 0.0, "E/N ratios")
    check(abs(row["ratio_u"] - round(expected_u, 3)) < 1e-9, "U ratio over the outage")
    check(row["before_u"] == 0.5 and abs(row["growth_u"] - 2.0) < 1e-9, "U ratio before, and of the growth")
    reconv, p50, p99 = row["reconv_s"], row["solve_p50_ms"], row["solve_p99_ms"]
    epochs, evaluated, avail, mis = row["outage_epochs"], row["evaluated"], row["available"], row["misleading"]
    check(reconv == 2.0, "re-convergence 2 s")
    check(abs(p50 - 20.0) < 1e-9 and p99 > 39.0, "solve percentiles")
    check(epochs == 10 and evaluated == 9 and avail == 8 and mis == 3, "integrity counts")
    check(row["max_hpe_over_hpeb"] == 1.35, "largest H error / HPEB")
    print("ok")


if __name__ == "__main__":
    main()
