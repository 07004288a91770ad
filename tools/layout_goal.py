#!/usr/bin/env python3
"""Independent check of how well envlight reads light probes in non-lat-long layouts.

Setup (once):
    python3 -m venv .venv-goal && .venv-goal/bin/pip install numpy OpenEXR
Run (from the repository root):
    .venv-goal/bin/python tools/layout_goal.py [--maps city,forest,...] [--work DIR]
        [--envlight build/envlight] [--selfcheck] [--speed] [--speed-runs 3] [--reuse]
    (the full run: --selfcheck --speed, about 20 min on 2 cores; --reuse takes a map's rows
    saved in --work by an earlier run)

What it does, with its own numpy code only (none of envlight's resampler or metric code):
  1. For each lat-long test map (tests/data/*.exr, negatives clamped to 0) it supersamples
     (4x4 subsamples per target pixel, bilinear lookup in the lat-long, phi wrapping) the map
     into seven layouts at 512 px a side: angular, mirrorball, equal-area (512x512), hcross
     (2048x1536), vcross (1536x2048), OpenEXR cube (512x3072) and six face files (512x512 each),
     plus a 2x2 box-downsampled lat-long as a baseline.
  2. Runs `envlight --cpu lights FILE [--projection P] --count 64 -o OUT.json` on each file and
     on the original lat-long.
  3. Scores each light set against the ORIGINAL lat-long with envlight's definition of
     irradiance rel-RMS (src/core/lights/irradiance.h), reimplemented here: 4096 spherical
     Fibonacci normals about +Y; E_map(n) = sum_pixels rgb dOmega max(0, n.w) with exact pixel
     solid angles; E_l(n) = sum_lights rgb max(0, n.d); on luminance Y (Rec.709):
     relRMS = sqrt(mean (Y_l - Y_m)^2) / sqrt(mean Y_m^2).
     Energy = sum of the lights' luminance / integral of the map's luminance dOmega.
     Also the angle between the lights' luminance-weighted mean direction and the map's, and
     between the brightest light and the brightest light of the original's run (mirroring or
     90/180-degree rotations show up there; a large top-light angle with a small mean-dir angle
     means two lights of similar power swapped rank, not a wrong orientation).
  Supersampling is 4x4 per pixel, 32x32 where a subsample is hot (pixels near the few lat-long
  pixels holding half the energy), so the layout images themselves conserve energy (own %).
  Limits (from the issue): relRMS <= 0.6% (mirror ball <= 1.0%), energy within 2%.
  --selfcheck: checks the resampler first (known directions land where the formulas say,
     forward/inverse round trips, total solid angle 4 pi) and scores each layout image as this
     script itself reads it (column "own %": the resampling's own irradiance error).
  --speed: paired, alternating whole-process timings (A B A B ...) of envlight on a 2048x1536
     hcross vs a 2508x1254 lat-long and a 2048x2048 angular map vs a 2896x1448 lat-long (same
     pixel counts, all resampled from city.exr, all ZIP OpenEXR); prints median ratios A/B and
     the load average. Goal: ratio <= 1.5.
Output: a markdown table on stdout.
The parts are in tools/layout_goal_lib/: common (constants, OpenEXR files), layouts (the
formulas and the supersampling), metric (irradiance, the envlight runs), selfcheck, speed.
"""
import argparse
import json
import os
import sys

import numpy as np

from layout_goal_lib.common import DEFAULT_LIMIT, LAYOUTS, LIMIT, NORMALS, REPO, luminance, read_exr, write_exr
from layout_goal_lib.layouts import FACE_FILES, latlong_dirs, make_layouts
from layout_goal_lib.metric import angle_deg, fibonacci, irradiance, map_sources, rel_rms, run_lights
from layout_goal_lib.selfcheck import self_check
from layout_goal_lib.speed import speed


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--maps", default="city,forest,interior,studio")
    ap.add_argument("--work", default="/tmp/layout_goal")
    ap.add_argument("--envlight", default=os.path.join(REPO, "build/envlight"))
    ap.add_argument("--selfcheck", action="store_true")
    ap.add_argument("--speed", action="store_true")
    ap.add_argument("--speed-runs", type=int, default=3)
    ap.add_argument("--no-accuracy", action="store_true")
    ap.add_argument("--reuse", action="store_true", help="reuse a map's rows saved by an earlier run in --work")
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)
    normals = fibonacci(NORMALS)
    lines = []
    if args.selfcheck:
        ok, msgs = self_check()
        print(f"resampler self-check: {'ok' if ok else 'FAILED'}", file=sys.stderr)
        for m in msgs:
            print("  " + m, file=sys.stderr)
        if not ok:
            sys.exit(1)
    if not args.no_accuracy:
        lines.append("| map | layout | irr relRMS % | limit % | energy % | mean-dir Δ° | top-light Δ° | own % | result |")
        lines.append("|---|---|---|---|---|---|---|---|---|")
        for m in args.maps.split(","):
            rows_path = os.path.join(args.work, m, "rows.json")
            if args.reuse and os.path.exists(rows_path):
                with open(rows_path) as fh:
                    lines.extend(json.load(fh))
                continue
            first_row = len(lines)
            src = os.path.join(REPO, "tests/data", m + ".exr")
            img = read_exr(src)
            np.maximum(img, 0, out=img)  # envlight repairs negatives the same way
            H, W, _ = img.shape
            md, mw = map_sources(img)
            ref_path = os.path.join(args.work, f"ref_{m}_{W}x{H}_{NORMALS}.npy")
            if os.path.exists(ref_path):
                Em = np.load(ref_path)
            else:
                Em = irradiance(normals, md, mw)
                np.save(ref_path, Em)
            energy = float(luminance(mw).sum())
            mean_dir = (luminance(mw)[:, None] * md).sum(axis=0)
            wd = os.path.join(args.work, m)
            os.makedirs(wd, exist_ok=True)
            cases = [("latlong (original)", src, None, None)]
            half = img.reshape(H // 2, 2, W // 2, 2, 3).mean(axis=(1, 3))
            hp = os.path.join(wd, "latlong_half.exr")
            write_exr(hp, half)
            cases.append(("latlong half (box 2x2)", hp, None, (half, None)))
            lay = make_layouts(img, want_omega=args.selfcheck)
            for L in LAYOUTS:
                if L == "faces":
                    for fk, (im, _) in lay["faces"].items():
                        write_exr(os.path.join(wd, f"{m}_{fk}.exr"), im)
                    omg = None
                    if args.selfcheck:
                        omg = (np.concatenate([lay["faces"][k][0] for k in FACE_FILES]),
                               np.concatenate([lay["faces"][k][1] for k in FACE_FILES]))
                    cases.append((L, os.path.join(wd, f"{m}_px.exr"), None, omg))
                else:
                    p = os.path.join(wd, f"{m}_{L}.exr")
                    write_exr(p, lay[L][0], envmap_cube=(L == "cube"))
                    proj = L if L in ("angular", "mirrorball", "equal-area") else None
                    cases.append((L, p, proj, lay[L] if args.selfcheck else None))
            top_ref = None
            for name, path, proj, own_img in cases:
                dirs, rgb, js, cmd = run_lights(args.envlight, path, os.path.join(wd, name.split()[0] + ".json"
                                                if name != "latlong half (box 2x2)" else os.path.join(wd, "half.json")),
                                                projection=proj)
                El = irradiance(normals, dirs, rgb)
                rr = rel_rms(El, Em) * 100
                Y = luminance(rgb)
                en = Y.sum() / energy * 100
                md_ang = angle_deg((Y[:, None] * dirs).sum(axis=0), mean_dir)
                top = dirs[np.argmax(Y)]
                if top_ref is None:
                    top_ref = top
                top_ang = angle_deg(top, top_ref)
                own = ""
                if own_img is not None and args.selfcheck:
                    oi, om = own_img
                    if om is None:  # lat-long half
                        dd, dw = latlong_dirs(oi.shape[1], oi.shape[0])
                        om = np.broadcast_to(dw[:, None], oi.shape[:2])
                    else:  # solid-angle-weighted mean direction of each pixel's subsamples
                        dd = om[..., 1:] / np.maximum(om[..., :1], 1e-300)
                        om = om[..., 0]
                        own_sa = om.sum() / (4 * np.pi)
                    Eo = irradiance(normals, dd.reshape(-1, 3), (oi * om[..., None]).reshape(-1, 3))
                    own = f"{rel_rms(Eo, Em) * 100:.3f}"
                    if name in LAYOUTS:
                        own += f" (Ω {own_sa:.4f}·4π)"
                lim = LIMIT.get(name, DEFAULT_LIMIT) if name in LAYOUTS else None
                res = ""
                if lim is not None:
                    res = "PASS" if (rr <= lim and abs(en - 100) <= 2) else "MISS"
                lines.append(f"| {m} | {name} | {rr:.3f} | {lim if lim else '-'} | {en:.2f} | {md_ang:.2f} | "
                             f"{top_ang:.1f} | {own} | {res} |")
                print(lines[-1], file=sys.stderr, flush=True)
            with open(rows_path, "w") as fh:
                json.dump(lines[first_row:], fh)
    if args.speed:
        rows = speed(args.envlight, os.path.join(args.work, "speed"), args.speed_runs)
        lines.append("")
        lines.append("| speed: A vs B (same pixel count) | median A s | median B s | ratio A/B median (min-max) | load avg | result |")
        lines.append("|---|---|---|---|---|---|")
        for an, bn, ta, tb, r, rmin, rmax, load, ca, cb in rows:
            lines.append(f"| {an} vs {bn} | {ta:.2f} | {tb:.2f} | {r:.2f} ({rmin:.2f}-{rmax:.2f}) | {load:.2f} | "
                         f"{'PASS' if r <= 1.5 else 'MISS'} |")
        for an, bn, ta, tb, r, rmin, rmax, load, ca, cb in rows:
            lines.append(f"\n`{ca}`  vs  `{cb}`")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
