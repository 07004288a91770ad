#!/usr/bin/env python3
"""envlight's Python call against its CLI (overhead) and against colour-hdri (time, quality).

One run, same maps, same N, one machine: ratios are what to read (absolute times on a shared
machine are noise; the load average is printed with them).

  python python/bench/bench_vs_colour_hdri.py [--maps tests/data/city.exr ...] [--counts 16 64]

Needs `pip install colour-hdri` beside envlight and the CLI built (build/envlight).

What is timed:
  python   envlight.lights(image, ...) on an array already in memory (SAT + cuts + lights);
           best of --repeat runs.
  cli      build/envlight --cpu lights MAP -o FILE, the whole process (start, EXR load, work,
           JSON); and its own report of SAT + cuts + lights time, which the Python call's time
           is compared with (overhead = python - cli work).
  colour   colour_hdri.light_probe_sampling_variance_minimization_Viriyothai2009 (colour-hdri's
           light-probe sampler; it has no median cut), one run. Its lights_count k gives
           2^floor(sqrt(k)) regions, so N = 16 is k = 16 and N = 64 is k = 36 (checked).

envlight's sets are the papers' lights (refit="none", --refit none: the same algorithm as
colour-hdri's, without envlight's intensity refit, which lowers its error further).

Quality: envlight's irradiance metric (the CLI's --report: 4096 normals, luminance rel-RMS) on
every set, one IrradianceReference per map. colour-hdri's light colour is the plain sum of its
region's pixels (no solid angles); two readings of it are scored:
  colour (as-is)  colour x 4 pi / (W H), i.e. every pixel taken as an equal share of the sphere
                  (what summing pixels implies);
  colour (scaled) its lights rescaled so that their total luminance equals the map's: the most
                  favourable reading (its total energy right by construction).
Directions of colour-hdri lights: its integer pixel centroid (index) + 1/2, in envlight's frame.
"""

import argparse
import math
import os
import pathlib
import re
import subprocess
import sys
import tempfile
import time
import warnings

import numpy as np

import envlight

REPO = pathlib.Path(__file__).resolve().parents[2]


def direction_of_pixel(x, y, w, h):
    phi = 2 * math.pi * x / w
    theta = math.pi * y / h
    return (math.sin(phi) * math.sin(theta), math.cos(theta), -math.cos(phi) * math.sin(theta))


def best_of(repeat, fn):
    best, out = float("inf"), None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def cli_run(cli, path, count, method, split, out):
    t = time.perf_counter()
    r = subprocess.run([str(cli), "--cpu", "lights", str(path), "--count", str(count), "--method", method,
                        "--split", split, "--refit", "none", "-o", str(out)], capture_output=True, text=True, check=True)
    wall = time.perf_counter() - t
    # "...SAT CPU threaded double 12.3 ms (--cpu); cuts CPU 4.5 ms (...); lights 0.12 ms"
    sat = float(re.search(r"SAT CPU threaded double ([0-9.]+) ms", r.stdout).group(1))
    cuts = float(re.search(r"cuts CPU ([0-9.]+) ms", r.stdout).group(1))
    lights = float(re.search(r"lights ([0-9.]+) ms", r.stdout).group(1))
    return wall, (sat + cuts + lights) / 1000.0


def colour_lights(image, n):
    import colour_hdri

    k = {4: 4, 16: 16, 64: 36, 256: 64}[n]  # 2^floor(sqrt(k)) == n
    h, w = image.shape[:2]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t = time.perf_counter()
        specs = colour_hdri.light_probe_sampling_variance_minimization_Viriyothai2009(image, k)
        elapsed = time.perf_counter() - t
    assert len(specs) == n, (len(specs), n)
    dirs = np.array([direction_of_pixel(s.index[1] + 0.5, s.index[0] + 0.5, w, h) for s in specs])
    rgb = np.array([s.colour for s in specs], dtype=np.float64)
    return elapsed, dirs, rgb


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", nargs="+", default=[str(REPO / "tests/data/city.exr"), str(REPO / "tests/data/studio.exr")])
    ap.add_argument("--counts", nargs="+", type=int, default=[16, 64])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--cli", default=str(REPO / "build/envlight"))
    ap.add_argument("--no-colour", action="store_true", help="skip colour-hdri (the slow part)")
    args = ap.parse_args()

    print(f"# load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())} ({os.cpu_count()} CPUs)")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for path in args.maps:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", envlight.EnvlightWarning)
                image = envlight.load_map(path)
            h, w = image.shape[:2]
            ref = envlight.IrradianceReference(image)
            luminance_total = float(np.dot(envlight.lights(image, count=1).rgb[0], [0.2126, 0.7152, 0.0722]))
            for n in args.counts:
                for method, split in (("variance", "dfs"), ("variance", "greedy"), ("median", "dfs")):
                    t_py, ls = best_of(args.repeat, lambda: envlight.lights(image, method, n, split, refit="none"))
                    walls, works = zip(*(cli_run(args.cli, path, n, method, split, pathlib.Path(tmp) / "o.json")
                                         for _ in range(args.repeat)))
                    rows.append(dict(map=pathlib.Path(path).name, size=f"{w}x{h}", n=n, who=f"envlight {method} {split}",
                                     python=t_py, cli_wall=min(walls), cli_work=min(works),
                                     rel_rms=ref.error(ls).rel_rms))
                if not args.no_colour:
                    t_c, dirs, rgb = colour_lights(image, n)
                    as_is = rgb * (4 * math.pi / (w * h))
                    scaled = rgb * (luminance_total / float(np.dot(rgb.sum(0), [0.2126, 0.7152, 0.0722])))
                    rows.append(dict(map=pathlib.Path(path).name, size=f"{w}x{h}", n=n, who="colour-hdri (as-is)",
                                     python=t_c, rel_rms=ref.error(dirs, as_is).rel_rms))
                    rows.append(dict(map=pathlib.Path(path).name, size=f"{w}x{h}", n=n, who="colour-hdri (scaled)",
                                     python=t_c, rel_rms=ref.error(dirs, scaled).rel_rms))
                print(f"# {path} N={n} done", file=sys.stderr)

    print("| map | N | method | Python call s | CLI work s | Python - CLI work ms | CLI process s | irradiance rel-RMS |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        if "cli_work" in r:
            print(f"| {r['map']} {r['size']} | {r['n']} | {r['who']} | {r['python']:.4f} | {r['cli_work']:.4f} | "
                  f"{1000 * (r['python'] - r['cli_work']):+.1f} | {r['cli_wall']:.3f} | {r['rel_rms']:.4f} |")
        else:
            print(f"| {r['map']} {r['size']} | {r['n']} | {r['who']} | {r['python']:.2f} | | | | {r['rel_rms']:.4f} |")
    print()
    print("| map | N | colour-hdri s / envlight variance dfs s | colour-hdri rel-RMS (scaled) / envlight variance dfs |")
    print("|---|---|---|---|")
    for r in rows:
        if r["who"] == "colour-hdri (scaled)":
            mine = next(x for x in rows if x["map"] == r["map"] and x["n"] == r["n"] and x["who"] == "envlight variance dfs")
            print(f"| {r['map']} | {r['n']} | {r['python'] / mine['python']:.0f}x | {r['rel_rms'] / mine['rel_rms']:.1f}x |")
    print(f"\n# load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
