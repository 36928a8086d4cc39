#!/usr/bin/python3
"""imgiv spp against RTKLIB's rnx2rtkp (tools/rtklib_spp.py, the same models, mask and systems)
on the first 10 min of the GEONET 0759 recording (21 epochs, GPS only, 15 deg): every common
epoch's 3-D difference within 1 cm (docs/gnss.md: 0.05 mm median, 0.07 mm 95th over the hour),
and at least 20 epochs common. Exit 77 (skipped) without rnx2rtkp or the data.

  test_rtklib_spp_slice.py IMGIV_BINARY SOURCE_DIR
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile


def main():
    imgiv, source = sys.argv[1], sys.argv[2]
    data = os.path.join(os.environ.get("IMGIV_DATA", os.path.join(source, "..", "shared", "data")), "gnss",
                        "geonet-static")
    obs, nav = os.path.join(data, "07590920.05o"), os.path.join(data, "07590920.05n")
    if not os.path.exists(obs):
        print(f"recording not found in {data} (set IMGIV_DATA): skipped")
        return 77
    if shutil.which("rnx2rtkp") is None:
        print("rnx2rtkp (Debian package rtklib) is not installed: skipped")
        return 77
    work = tempfile.mkdtemp(prefix="imgiv_rtklib_slice_")
    ours = os.path.join(work, "imgiv.pos")
    subprocess.run([imgiv, "spp", "--obs", obs, "--nav", nav, "--systems", "G", "--elevation-mask", "15",
                    "--out", ours], check=True, stdout=subprocess.DEVNULL)
    r = subprocess.run(["/usr/bin/python3", os.path.join(source, "tools", "rtklib_spp.py"), "--obs", obs, "--nav", nav,
                        "--truth-ecef=-3976219.5082,3382372.5671,3652512.9849", "--systems", "G",
                        "--elevation-mask", "15", "--start", "2005/04/02 00:00:00", "--end", "2005/04/02 00:10:00",
                        "--imgiv-pos", ours, "--check-tolerance", "0.01"], capture_output=True, text=True)
    print(r.stdout, r.stderr)
    shutil.rmtree(work)
    if r.returncode != 0:
        return r.returncode
    m = re.search(r"(\d+) common epochs", r.stdout)
    if not m or int(m.group(1)) < 20:
        print("FAIL: fewer than 20 common epochs")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
