#!/usr/bin/env python3
"""Writes docs/benchmarks.md from the benches' own output.

Runs each `envlight bench ...` command below (or reads their saved output with --reuse), and
writes one page with the current figures only: the machine, its load before and after each
bench, the date of the run, and the command that produced each table. Run it again whenever a
change moves the figures; the page is never edited by hand.

    python3 tools/make_benchmarks_page.py                      # all benches, build/envlight
    python3 tools/make_benchmarks_page.py --only sat,refit     # some; the others keep their saved output
    python3 tools/make_benchmarks_page.py --reuse              # re-render the page from the saved output

Saved output goes to --work (default build/benchmarks), one folder per bench. The README's
error-against-N table (between its `error-vs-N` markers) is rewritten from the refit bench too.
"""

import argparse
import csv
import datetime
import json
import os
import platform
import shlex
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
MAPS = ["tests/data/city.exr", "tests/data/forest.exr", "tests/data/interior.exr", "tests/data/studio.exr"]

# name -> (arguments after `envlight`, with {work} for the bench's folder)
BENCHES = {
    "sat": ["bench", "sat", "--repeat", "5", "--sizes", "1024x512,2048x1024,4096x2048", "--json", "{work}/sat.json"],
    "lights": ["--gpu", "bench", "lights", "--sizes", "1024x512,4096x2048", "--counts", "16,64,256,1024",
               "--json", "{work}/lights.json"],
    "irradiance": ["bench", "irradiance", "builtin:sky:1024x512"] + MAPS,
    "refit": ["--cpu", "bench", "refit"] + MAPS + ["builtin:sky", "--json", "{work}/refit.json"],
    "render": ["bench", "render", "--out-dir", "{work}/out"],
}


def machine():
    model = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = ""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal"):
                mem = f", {int(line.split()[1]) / 2**20:.0f} GiB"
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} cores{mem}, {platform.system()} {platform.release()}"


def run_bench(envlight, name, work):
    folder = work / name
    folder.mkdir(parents=True, exist_ok=True)
    args = [a.replace("{work}", str(folder)) for a in BENCHES[name]]
    load_before = os.getloadavg()
    t0 = time.monotonic()
    proc = subprocess.run([str(envlight)] + args, cwd=REPO, capture_output=True, text=True)
    wall = time.monotonic() - t0
    load_after = os.getloadavg()
    (folder / "stdout.txt").write_text(proc.stdout)
    (folder / "stderr.txt").write_text(proc.stderr)
    if proc.returncode != 0:
        sys.exit(f"envlight {' '.join(args)}: exit {proc.returncode}\n{proc.stderr[-2000:]}")
    meta = {"args": BENCHES[name], "load_before": load_before, "load_after": load_after, "wall_s": wall,
            "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d")}
    (folder / "meta.json").write_text(json.dumps(meta, indent=1) + "\n")


def load(work, name):
    folder = work / name
    meta = json.loads((folder / "meta.json").read_text())
    return folder, meta


def command(meta):
    args = [a.replace("{work}/", "").replace("{work}", ".") for a in meta["args"]]
    return "envlight " + " ".join(shlex.quote(a) for a in args)


def caption(meta):
    b, a = meta["load_before"], meta["load_after"]
    return (f"`{command(meta)}` ({meta['date']}; load average {b[0]:.2f} / {b[1]:.2f} / {b[2]:.2f} before, "
            f"{a[0]:.2f} / {a[1]:.2f} / {a[2]:.2f} after; {meta['wall_s']:.0f} s)")


def f(x, d=1):
    return f"{x:.{d}f}"


def section_sat(work):
    folder, meta = load(work, "sat")
    data = json.loads((folder / "sat.json").read_text())
    out = ["## Summed-area tables", "", caption(meta), "",
           f"Device: {data['device']} ({data['device_type']}); {data['channels']} double channels; "
           f"milliseconds, minimum of {data['repeat']} runs. *GPU kernels* and the *copy shader* (a kernel that "
           "reads the map and writes the same bytes, the floor any SAT kernel pays) alternate on the same "
           "buffers; *GPU build* is a whole build (upload, fresh buffers, read-back); *CPU threaded* is the "
           "CPU path `--cpu` uses, *CPU reference* the single-threaded build the tests compare with.", "",
           "| size | GPU kernels | copy shader | SAT / copy | GPU build | CPU threaded | CPU reference | memcpy |",
           "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for r in data["results"]:
        out.append(f"| {r['size']} | {f(r['gpu_kernel_ms'])} | {f(r['copy_shader_ms'])} | "
                   f"{f(r['ratio_sat_over_copy_shader'], 2)} | {f(r['gpu_wall_ms'])} | {f(r['cpu_fast_ms'])} | "
                   f"{f(r['cpu_reference_ms'])} | {f(r['memcpy_ms'])} |")
    return out


def section_lights(work):
    folder, meta = load(work, "lights")
    rows = json.loads((folder / "lights.json").read_text())["results"]
    counts = sorted({r["count"] for r in rows})
    out = ["## Light generation", "", caption(meta), "",
           "Cuts and lights after the SAT (greedy split), milliseconds, minimum of 3 runs; the last column is "
           "the SAT the cuts read (a whole build). *gpu*: the SAT built on the device (`--gpu` makes the "
           "bench use it even on a CPU device such as lavapipe), cuts where the column *cuts on* says; "
           "*cpu*: the threaded CPU build and CPU cuts, as `--cpu`.", "",
           "| size | path | cuts on | method | " + " | ".join(f"N={n}" for n in counts) + " | SAT |",
           "|---|---|---|---|" + "---:|" * (len(counts) + 1)]
    keys = []
    for r in rows:
        k = (r["size"], r["path"], r["method"])
        if k not in keys:
            keys.append(k)
    for k in keys:
        sel = {r["count"]: r for r in rows if (r["size"], r["path"], r["method"]) == k}
        cells = [f(sel[n]["cuts_ms"] + sel[n]["lights_ms"]) if n in sel else "" for n in counts]
        first = next(iter(sel.values()))
        out.append(f"| {k[0]} | {k[1]} | {first['cuts_on'].split(' (')[0]} | {k[2]} | " + " | ".join(cells)
                   + f" | {f(first['sat_ms'])} |")
    return out


def section_irradiance(work):
    folder, meta = load(work, "irradiance")
    text = (folder / "stdout.txt").read_text().rstrip("\n")
    return ["## Light-set quality, the papers' intensities", "", caption(meta), "",
            "Diffuse irradiance error of N lights against the full map: relative RMS, and the largest relative "
            "error in brackets, over 4096 spherical Fibonacci normals (`src/core/lights/irradiance.h`), with "
            "the papers' intensities (no refit). It runs on the CPU in double precision, so these figures are "
            "the same on every machine; only the SAT time in each heading is a measurement. A dfs row may give "
            "fewer than 2^k lights (median cut cannot split a 1x1 region): the count follows the figures.", "",
            "```", text, "```"]


def section_refit(work):
    folder, meta = load(work, "refit")
    rows = json.loads((folder / "refit.json").read_text())
    worst = {}
    for r in rows:
        key = (r["method"], r["lights"])
        w = worst.setdefault(key, [0.0, 0.0, ""])
        if r["relrms_refit"] >= w[1]:
            w[2] = Path(r["map"]).name
        w[0] = max(w[0], r["relrms_none"])
        w[1] = max(w[1], r["relrms_refit"])
    # The lights actually produced can differ per map; key on the method and produced count.
    maps = sorted({Path(r["map"]).name for r in rows})
    out = ["## Irradiance error against N, and the refit", "", caption(meta), "",
           "Relative RMS of the diffuse irradiance over 4096 normals (the `--report` metric), worst over the "
           f"{len(maps)} maps ({', '.join(maps)}), with the papers' intensities (`--refit none`) and with the "
           "default refit (`--refit irradiance`). This is the table the README's *Choosing the method and N* "
           "quotes.", "",
           "| method | N | `--refit none` | `--refit irradiance` | worst map |", "|---|---:|---:|---:|---|"]
    for (m, n), (a, b, name) in sorted(worst.items()):
        out.append(f"| {m} | {n} | {100 * a:.3f} % | {100 * b:.3f} % | {name} |")
    out += ["", "Per map: energy change of the refit and its time (the first row of each map pays the map's "
            "setup, the others only their solve), beside the map's SAT.", "",
            "| map | method | N | none | refit | energy | scales | refit ms (setup + solve) | SAT ms |",
            "|---|---|---:|---:|---:|---:|---|---:|---:|"]
    for r in rows:
        out.append(f"| {Path(r['map']).name} | {r['method']} | {r['lights']} | {100 * r['relrms_none']:.3f} % | "
                   f"{100 * r['relrms_refit']:.3f} % | {100 * r['energy_change']:+.3f} % | "
                   f"{r['min_scale']:.2f}..{r['max_scale']:.2f} | {r['setup_ms']:.0f} + {r['solve_ms']:.1f} | "
                   f"{r['sat_ms']:.0f} |")
    return out


def readme_table(work):
    """The README's error-against-N table, from the same refit run (worst map, default refit)."""
    folder, meta = load(work, "refit")
    rows = json.loads((folder / "refit.json").read_text())
    worst = {}
    for r in rows:
        key = (r["method"], r["lights"])
        worst[key] = max(worst.get(key, 0.0), r["relrms_refit"])
    counts = sorted({n for _, n in worst})
    out = ["| N | " + " | ".join(str(n) for n in counts) + " |", "|---|" + "---:|" * len(counts)]
    for method, label in (("variance", "variance"), ("median", "median cut")):
        out.append(f"| {label} | " + " | ".join(f"{100 * worst[(method, n)]:.3f} %" if (method, n) in worst else ""
                                            for n in counts) + " |")
    return out


def update_readme(work, readme):
    begin, end = "<!-- error-vs-N:", "<!-- /error-vs-N -->"
    text = readme.read_text()
    i = text.index(begin)
    i = text.index("\n", i) + 1
    j = text.index(end)
    readme.write_text(text[:i] + "\n".join(readme_table(work)) + "\n" + text[j:])


def section_render(work):
    folder, meta = load(work, "render")
    with open(folder / "out" / "bench_render.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    out = ["## Raster against Monte Carlo", "", caption(meta), "",
           "Per scene, the raster renderer under N lights (median cut and variance, with the default "
           "split-sum specular and with every light's own lobe, the report's method) against a 1024-spp "
           "Monte Carlo reference, 480x270, `builtin:sky`. *relRMSE* over the geometry pixels; *trimmed*: "
           "without the reference's brightest 0.1 % of them. *Speedup*: Monte Carlo's time to reach the "
           "row's error over the raster's time (both on the same cores), by each metric. *Light set / shadow "
           "maps*: the row's error split in two, the light set ray-traced with exact shadows against the reference, "
           "and the raster against that ray-traced image (on split-sum rows it also holds the two specular models' "
           "difference). Raster times are "
           "the minimum of 3 renders; shadow and shading passes from GPU timestamps. What the columns mean "
           "in full: [reference-and-compare.md](reference-and-compare.md).", ""]
    scenes = []
    for r in rows:
        if r["scene"] not in scenes:
            scenes.append(r["scene"])

    def g(r, k, d):
        v = r.get(k, "")
        try:
            return f"{float(v):.{d}f}"
        except ValueError:
            return ""

    for s in scenes:
        out += [f"### Scene `{s}`", "",
                "| method | specular | N | raster ms (shadow + shading) | relRMSE | light set / shadow maps | speedup "
                "| trimmed relRMSE | speedup trimmed |", "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
        mc, traced = [], []
        for r in rows:
            if r["scene"] != s:
                continue
            if r["method"] == "Monte Carlo":
                mc.append(r)
                continue
            if r.get("renderer") == "ray-traced":
                traced.append(r)
                continue
            split = (f"{g(r, 'lightset_relrmse', 4)} / {g(r, 'shadow_relrmse', 4)}"
                     if r.get("lightset_relrmse") else "")
            out.append(f"| {r['method']} | {r['specular']} | {r['n']} | {g(r, 'render_ms', 1)} "
                       f"({g(r, 'shadow_pass_ms', 1)} + {g(r, 'shading_pass_ms', 1)}) | {g(r, 'relrmse', 4)} | {split} | "
                       f"{g(r, 'speedup', 2)}x | {g(r, 'relrmse_trimmed', 4)} | {g(r, 'speedup_trimmed', 2)}x |")
        if traced:
            out += ["", "The report's rows: the same light sets ray-traced with exact shadows (point lights under "
                    "hard raster shadows, each light's map region under soft ones), against the same reference.", "",
                    "| method | N | ray-traced ms | relRMSE | speedup | trimmed relRMSE | speedup trimmed |",
                    "|---|---:|---:|---:|---:|---:|---:|"]
            for r in traced:
                out.append(f"| {r['method']} | {r['n']} | {g(r, 'render_ms', 1)} | {g(r, 'relrmse', 4)} | "
                           f"{g(r, 'speedup', 2)}x | {g(r, 'relrmse_trimmed', 4)} | {g(r, 'speedup_trimmed', 2)}x |")
        if mc:
            out += ["", "| Monte Carlo spp | ms | relRMSE | trimmed relRMSE |", "|---:|---:|---:|---:|"]
            for r in mc:
                out.append(f"| {r['n']} | {g(r, 'render_ms', 0)} | {g(r, 'relrmse', 4)} | {g(r, 'relrmse_trimmed', 4)} |")
        out.append("")
    return out[:-1]


SECTIONS = {"refit": section_refit, "irradiance": section_irradiance, "sat": section_sat,
            "lights": section_lights, "render": section_render}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--envlight", default=str(REPO / "build" / "envlight"), help="the binary (default build/envlight)")
    ap.add_argument("--out", default=str(REPO / "docs" / "benchmarks.md"))
    ap.add_argument("--work", default=str(REPO / "build" / "benchmarks"), help="saved bench output")
    ap.add_argument("--only", default="", help="comma-separated benches to run: " + ",".join(BENCHES))
    ap.add_argument("--reuse", action="store_true", help="run nothing: write the page from the saved output")
    a = ap.parse_args()
    work = Path(a.work).resolve()
    names = [n for n in a.only.split(",") if n] or list(BENCHES)
    for n in names:
        if n not in BENCHES:
            sys.exit(f"--only: unknown bench '{n}'")
    if not a.reuse:
        for n in names:
            print(f"running {command({'args': BENCHES[n]})}", flush=True)
            run_bench(Path(a.envlight), n, work)
    version = subprocess.run([a.envlight, "--version"], capture_output=True, text=True).stdout.strip()
    devices = subprocess.run([a.envlight, "devices"], capture_output=True, text=True).stdout.strip()
    page = ["# Benchmarks", "",
            "Written by `tools/make_benchmarks_page.py` from the benches' own output; do not edit by hand. "
            "Each table names the command that produced it, the date of the run and the machine's load "
            "average (1, 5 and 15 minutes) before and after it. Absolute times on a shared machine move with "
            "its load; ratios taken within one run are the figures to compare. Error figures do not depend "
            "on the machine.", "",
            f"- Machine: {machine()}",
            f"- Vulkan device: {devices or 'none'}",
            f"- Build: {version}", ""]
    for n in ["refit", "irradiance", "render", "sat", "lights"]:
        if (work / n / "meta.json").exists():
            page += SECTIONS[n](work) + [""]
    # Measured by hand with whole-process timings (docs/renderer.md#pixel-filter), kept as written.
    page += ['## Pixel filter',
            '', "Measured by hand (not by this page's script). Cost: whole-process timings (`farm-bench -n 5 --vs B -- A`, A and B in turn, median of the paired ratios A/B, min-max in brackets); 2026-12-25, 2 cores shared with other work, load average 3.4 before and after. B: `envlight render builtin:sky --count 64 --size 960x540 --pixel-filter centre [--scene builtin:bench] -o b.exr`; A: the same with `--pixel-filter box`.", '',
            '| scene | wall A/B | cpu A/B | wall B (s) |',
            '|---|---:|---:|---:|',
            '| builtin:default | 1.33 (1.20-1.51) | 1.32 | 3.72 |',
            '| builtin:bench | 1.17 (1.02-1.26) | 1.09 | |',
            '', "Error against a box-filtered Monte Carlo reference (`envlight reference MAP --scene lambert.obj --size 480x270 --spp 1024 --pixel-filter box`; lambert.obj: `assets/bench_scene.obj` with every material's `Ks 0 0 0` and `Pm 0`, a pure Lambert scene), `envlight render MAP --scene lambert.obj --size 480x270 --count 64 --hard` with the pixel filter below, relRMSE over the geometry (`compare --mask geometry`):", '',
            '| map | centre | centre, `--msaa 4` | box |',
            '|---|---:|---:|---:|',
            '| city.exr | 5.38 % | 2.68 % | 2.26 % |',
            '| interior.exr | 4.91 % | 2.76 % | 2.24 % |',
            '| studio.exr | 8.04 % | 4.02 % | 3.46 % |',
            '', "Box renders 2x2 pixel centres per pixel (the image at twice the size, averaged), so it halves the error of pixel centres against a ground truth that averages each pixel, for 1.2-1.35x the whole render: under the 1.5x that makes it `render`'s and `reference`'s default. Per-sample shading of 4x MSAA (2.1x) was tried first and dropped: its PCSS shadows came out several per cent too dark on lavapipe."]
    page += [""]
    page += ["## Not on this page", "",
             "The Python package against colour-hdri (`python/bench/bench_vs_colour_hdri.py`, about 20 "
             "minutes, needs `pip install colour-hdri`) is run by hand; see [python.md](python.md#benchmark).", ""]
    Path(a.out).write_text("\n".join(page))
    print(f"wrote {a.out}")
    if (work / "refit" / "meta.json").exists():
        update_readme(work, REPO / "README.md")
        print(f"updated the error-against-N table of {REPO / 'README.md'}")


if __name__ == "__main__":
    main()
