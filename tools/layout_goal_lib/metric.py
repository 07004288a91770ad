"""envlight's irradiance rel-RMS, reimplemented, and the runs of `envlight lights`."""
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

from .common import luminance
from .layouts import latlong_dirs


# ----------------------------------------------------------------------------- metric
def fibonacci(K):
    golden = np.pi * (3 - np.sqrt(5))
    k = np.arange(K)
    y = 1 - (2 * k + 1) / K
    r = np.sqrt(np.clip(1 - y * y, 0, None))
    a = golden * k
    return np.stack([r * np.cos(a), y, r * np.sin(a)], axis=-1)


def irradiance(normals, dirs, rgbw, chunk=8192):
    """E(n) rgb for sources dirs (N,3) with rgb*dOmega rgbw (N,3)."""
    keep = np.any(rgbw != 0, axis=1)
    dirs, rgbw = dirs[keep], rgbw[keep]
    E = np.zeros((len(normals), 3))
    for i in range(0, len(dirs), chunk):
        c = normals @ dirs[i:i + chunk].T
        np.maximum(c, 0, out=c)
        E += c @ rgbw[i:i + chunk]
    return E


def rel_rms(El, Em):
    yl, ym = luminance(El), luminance(Em)
    return math.sqrt(np.mean((yl - ym) ** 2)) / math.sqrt(np.mean(ym ** 2))


def map_sources(img):
    H, W, _ = img.shape
    d, dw = latlong_dirs(W, H)
    return d.reshape(-1, 3), (img.astype(np.float64) * dw[:, None, None]).reshape(-1, 3)


def angle_deg(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    c = np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b))
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


# ----------------------------------------------------------------------------- envlight
def run_lights(envlight, path, out_json, projection=None, count=64, retries=3):
    cmd = [envlight, "--cpu", "lights", path] + (["--projection", projection] if projection else []) + \
          ["--count", str(count), "-o", out_json]
    for attempt in range(retries):
        try:
            p = subprocess.run(cmd, capture_output=True, text=True)
        except OSError as e:  # the binary is being rebuilt
            p = subprocess.CompletedProcess(cmd, -1, "", str(e))
        if p.returncode == 0 and os.path.exists(out_json):
            with open(out_json) as fh:
                js = json.load(fh)
            dirs = np.array([l["direction"] for l in js["lights"]], float)
            rgb = np.array([l["rgb"] for l in js["lights"]], float)
            return dirs, rgb, js, " ".join(cmd)
        sys.stderr.write(f"envlight failed (rc {p.returncode}) on {path}: {p.stderr.strip()[-400:]}\n")
        if attempt + 1 < retries:
            time.sleep(60)  # the binary may be being rebuilt
    raise RuntimeError("envlight failed: " + " ".join(cmd))
