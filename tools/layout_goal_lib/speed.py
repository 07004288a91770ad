"""--speed: paired, alternating whole-process timings of envlight."""
import os
import subprocess
import time

import numpy as np

from .common import REPO, read_exr, write_exr
from .layouts import HCROSS_POS, TILES, angular_dir, face_dir_fn, latlong_dirs, latlong_lookup, supersample


def speed(envlight, work, runs):
    img = read_exr(os.path.join(REPO, "tests/data/city.exr"))
    np.maximum(img, 0, out=img)
    os.makedirs(work, exist_ok=True)
    files = {}
    p = os.path.join(work, "speed_hcross.exr")
    if not os.path.exists(p):
        tiles = {k: supersample(img, face_dir_fn(*v), 512, ss=2)[0] for k, v in TILES.items()}
        im = np.zeros((1536, 2048, 3), np.float32)
        for k, (cx, cy) in HCROSS_POS.items():
            im[cy * 512:(cy + 1) * 512, cx * 512:(cx + 1) * 512] = tiles[k]
        write_exr(p, im)
    files["hcross"] = p
    p = os.path.join(work, "speed_angular.exr")
    if not os.path.exists(p):
        write_exr(p, supersample(img, angular_dir, 2048, ss=2)[0])
    files["angular"] = p
    for W, H in ((2508, 1254), (2896, 1448)):
        p = os.path.join(work, f"speed_latlong_{W}x{H}.exr")
        if not os.path.exists(p):
            d, _ = latlong_dirs(W, H)
            write_exr(p, latlong_lookup(img, d))
        files[(W, H)] = p
    pairs = [("hcross 2048x1536", [files["hcross"]], "lat-long 2508x1254", [files[(2508, 1254)]]),
             ("angular 2048x2048", [files["angular"], "--projection", "angular"], "lat-long 2896x1448",
              [files[(2896, 1448)]])]
    rows = []
    for an, aargs, bn, bargs in pairs:
        def cmd(args):
            return [envlight, "--cpu", "lights"] + args + ["--count", "64", "-o", os.path.join(work, "speed.json")]
        ta, tb, ratios = [], [], []
        load0 = os.getloadavg()[0]
        for i in range(runs + 1):
            a = timed(cmd(aargs))
            b = timed(cmd(bargs))
            if i == 0:
                continue  # warm-up
            ta.append(a)
            tb.append(b)
            ratios.append(a / b)
        load1 = os.getloadavg()[0]
        rows.append((an, bn, float(np.median(ta)), float(np.median(tb)), float(np.median(ratios)),
                     min(ratios), max(ratios), (load0 + load1) / 2, " ".join(cmd(aargs)), " ".join(cmd(bargs))))
    return rows


def timed(cmd):
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, _ = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode != 0:
        raise RuntimeError(f"failed ({p.returncode}): {' '.join(cmd)}")
    return time.perf_counter() - t0
