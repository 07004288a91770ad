#!/usr/bin/env python3
"""envlight.dataset's throughput against the number of workers, and one worker's peak memory.

  python python/bench/bench_dataset.py [--maps 100] [--width 512] [--workers 1 2] [--counts 16 64]
  python python/bench/bench_dataset.py --memory 4096     # peak RSS of one task on a 4096x2048 map

Generates --maps synthetic lat-long maps (log-normal radiance with hot spots, .pfm) in a
temporary folder, then for each worker count runs envlight.dataset.run over them into a fresh
table on a LocalCluster of that many processes (1 thread each) and prints maps per second
(the run's own timer: first task submitted to last partition written; cluster start-up apart).
The sweep is --methods x --counts x refit irradiance, one task per map.

--memory W runs one task (every parameter of the sweep) in a fresh process on a W x W/2 map and
prints its peak resident memory against the map's float RGB size.

The machine's load average is printed before and after each run: on a shared machine the
scaling is only as good as the cores that are free.
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np


def write_pfm(path, image):
    h, w, _ = image.shape
    with open(path, "wb") as f:
        f.write(b"PF\n%d %d\n-1.0\n" % (w, h))
        f.write(np.ascontiguousarray(image[::-1], "<f4").tobytes())


def synthetic(h, w, seed):
    rng = np.random.default_rng(seed)
    im = np.exp(rng.normal(0.0, 1.0, (h, w, 3))).astype(np.float32)
    for _ in range(4):  # a few suns
        y, x = rng.integers(0, h // 2), rng.integers(0, w)
        im[max(0, y - 2):y + 2, max(0, x - 2):x + 2] *= 500.0
    return im


def load():
    return "load average %.2f %.2f %.2f" % os.getloadavg()


def memory(width, methods, counts):
    """One task in a fresh process (the map written beforehand, here): its peak RSS."""
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "m.pfm")
        write_pfm(path, synthetic(width // 2, width, 1))
        code = f"""
from envlight.dataset._task import peak_rss, process_map
base = peak_rss()
r = process_map({path!r}, {methods!r}, {counts!r}, ["irradiance"])
assert r["status"] == "done", r["rows"][0]["error"]
peak = peak_rss()
mapb = {width} * {width // 2} * 12
row = r["rows"][0]
print(f"{width}x{width // 2}: map {{mapb / 2**20:.0f}} MiB, peak RSS {{peak / 2**20:.0f}} MiB "
      f"({{peak / mapb:.1f}}x the map; {{base / 2**20:.0f}} MiB after the imports, "
      f"{{(peak - base) / mapb:.1f}}x the map above it); load {{row['load_seconds']:.2f}} s, "
      f"reference {{row['reference_seconds']:.2f}} s, "
      f"lights {{sum(x['lights_seconds'] for x in r['rows']):.2f}} s for {{len(r['rows'])}} sets")
"""
        subprocess.run([sys.executable, "-c", code], check=True)


def _timings(table):
    """Median per-map seconds of each step, from the table's timing columns."""
    import pyarrow.parquet as pq

    rows = pq.read_table(table).to_pylist()
    per_map = {}
    for r in rows:
        m = per_map.setdefault(r["map_path"], {"read": r["read_seconds"], "load": r["load_seconds"],
                                               "reference": r["reference_seconds"], "lights": 0.0, "error": 0.0})
        m["lights"] += r["lights_seconds"]
        m["error"] += r["error_seconds"]
    return {k: float(np.median([m[k] for m in per_map.values()])) for k in ("read", "load", "reference", "lights",
                                                                            "error")}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--maps", type=int, default=100)
    ap.add_argument("--width", type=int, default=512, help="map width (height = width / 2)")
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--methods", nargs="+", default=["variance", "median"])
    ap.add_argument("--counts", type=int, nargs="+", default=[16, 64])
    ap.add_argument("--memory", type=int, metavar="W", help="only measure one task's peak memory on a W x W/2 map")
    a = ap.parse_args()
    if a.memory:
        memory(a.memory, a.methods, a.counts)
        return
    from envlight import dataset

    with tempfile.TemporaryDirectory() as d:
        maps = os.path.join(d, "maps")
        os.mkdir(maps)
        for i in range(a.maps):
            write_pfm(os.path.join(maps, f"map_{i:03d}.pfm"), synthetic(a.width // 2, a.width, i))
        print(f"{a.maps} maps {a.width}x{a.width // 2}, {len(a.methods) * len(a.counts)} sets each "
              f"({'/'.join(a.methods)} x N = {'/'.join(map(str, a.counts))}, refit irradiance), "
              f"{os.cpu_count()} cores")
        print("| workers | maps/s | seconds | speed-up | load average before → after |")
        print("|---:|---:|---:|---:|---|")
        first, timings = None, []
        for n in a.workers:
            before = os.getloadavg()[0]
            s = dataset.run([maps], os.path.join(d, f"table-{n}"), methods=a.methods, counts=a.counts,
                            workers=n, progress=False)
            assert s.done == a.maps, s
            first = first or s.maps_per_second
            timings.append((n, _timings(os.path.join(d, f"table-{n}"))))
            print(f"| {n} | {s.maps_per_second:.2f} | {s.seconds:.1f} | {s.maps_per_second / first:.2f}x | "
                  f"{before:.2f} → {os.getloadavg()[0]:.2f} |", flush=True)
        for n, t in timings:
            print(f"{n} worker(s), median seconds per map: " + ", ".join(f"{k} {v:.3f}" for k, v in t.items()))


if __name__ == "__main__":
    main()
