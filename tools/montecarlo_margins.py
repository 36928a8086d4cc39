#!/usr/bin/python3
"""How close the error came to its bound in `imgiv montecarlo` runs, recounted from epochs.csv.

    /usr/bin/python3 tools/montecarlo_margins.py OUT [OUT ...]

OUT: the --out folders of montecarlo runs (shards), each with runs/<mode>/seed-N/epochs.csv and
faults/<mode>.yaml. Per mode, over the epochs with an integrity evaluation and a truth: the
count of HPE > HPEB (what montecarlo.json counts, recounted independently), the largest
HPE / HPEB over the run and inside the fault windows (start to end + 5 s, seconds from the first
epoch of the run), and the same for the vertical (VPE > VPEB is not part of the pass criterion:
the allocated risk of the command is the horizontal one). Seeds found in two folders are an
error, as in `imgiv montecarlo --merge`.
"""
import glob
import math
import os
import re
import sys

from epochs_csv import read_epochs_csv

MODES = ['none', 'gnss', 'gnss+imu', 'vision', 'vision+imu', 'imu']
AFTER_FAULT_S = 5.0


def fault_windows(out_dir, mode):
    """(start, end) in seconds from the run's start, from the short schedule montecarlo wrote."""
    path = os.path.join(out_dir, 'faults', mode + '.yaml')
    if not os.path.exists(path):
        return []
    windows = []
    for line in open(path):
        s = re.search(r'start:\s*([0-9.eE+-]+)', line)
        e = re.search(r'end:\s*([0-9.eE+-]+)', line)
        if s and e:
            windows.append((float(s.group(1)), float(e.group(1))))
    return windows


def number(text):
    return float('inf') if text == 'inf' else float(text)


def main(out_dirs):
    stats = {}
    seen = set()
    for out_dir in out_dirs:
        for csv_path in sorted(glob.glob(os.path.join(out_dir, 'runs', '*', 'seed-*', 'epochs.csv'))):
            mode = os.path.basename(os.path.dirname(os.path.dirname(csv_path)))
            seed = os.path.basename(os.path.dirname(csv_path))
            if (mode, seed) in seen:
                sys.exit(f'{csv_path}: {mode} {seed} is in two folders')
            seen.add((mode, seed))
            windows = fault_windows(out_dir, mode)
            s = stats.setdefault(mode, dict(seeds=0, epochs=0, skipped=0, h_mis=0, v_mis=0, h_max=0.0,
                                            h_fault_max=0.0, v_max=0.0))
            s['seeds'] += 1
            t_first = None
            for row in read_epochs_csv(csv_path).rows:
                t = float(row['t_gps_s'])
                t_first = t if t_first is None else t_first
                if row['integrity_evaluated'] != '1':
                    continue
                if row['hpe'] in ('', 'nan'):
                    s['skipped'] += 1  # evaluated but no truth: not an epoch of the count
                    continue
                hpe, hpeb = number(row['hpe']), number(row['hpeb'])
                vpe, vpeb = number(row['vpe']), number(row['vpeb'])
                s['epochs'] += 1
                s['h_mis'] += hpe > hpeb
                s['v_mis'] += vpe > vpeb
                if math.isfinite(hpeb) and hpeb > 0:
                    s['h_max'] = max(s['h_max'], hpe / hpeb)
                    ts = t - t_first
                    if any(a <= ts <= b + AFTER_FAULT_S for a, b in windows):
                        s['h_fault_max'] = max(s['h_fault_max'], hpe / hpeb)
                if math.isfinite(vpeb) and vpeb > 0:
                    s['v_max'] = max(s['v_max'], vpe / vpeb)
    if not stats:
        sys.exit('no runs/<mode>/seed-N/epochs.csv under ' + ' '.join(out_dirs))
    print('| Mode | Seeds | Epochs | HPE > HPEB | max HPE / HPEB | in the fault windows + 5 s | VPE > VPEB | max VPE / VPEB |')
    print('|---|---|---|---|---|---|---|---|')
    for mode in MODES + sorted(set(stats) - set(MODES)):
        if mode not in stats:
            continue
        s = stats[mode]
        fault = f"{s['h_fault_max']:.3f}" if mode != 'none' else '–'
        print(f"| {mode} | {s['seeds']} | {s['epochs']} | {s['h_mis']} | {s['h_max']:.3f} | {fault} | "
              f"{s['v_mis']} | {s['v_max']:.3f} |")
    skipped = sum(s['skipped'] for s in stats.values())
    if skipped:
        print(f'\n{skipped} evaluated epochs without a truth were not counted')


if __name__ == '__main__':
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
