#!/usr/bin/env python3
"""Makes the pictures in docs/images/ with the built binary, so that they show what it does now.

    python3 tools/make_doc_images.py [--envlight build/envlight]

  hero.png            tests/data/city.exr's 64 variance regions and lights (`lights --preview`)
                      beside the built-in scene lit by those lights (`render`)
  render_default.png  `render builtin:sky --count 64 --msaa 4`
  viewer.png          `view --frames 1 --count 64 --screenshot` under xvfb-run (skipped, with a
                      note, where xvfb-run is missing)
  layout_NAME.png     one per input layout (latlong, angular, mirrorball, equal-area, hcross,
                      vcross, cube, faces): a synthetic lat-long pattern, written here as PFM,
                      turned into the layout by `convert --to NAME`, read back and tone-mapped.
                      The pattern colours each direction by its cube face (X red, Y green, Z
                      blue; dark for the negative axis), draws the horizon light, parallels
                      every 30 degrees and meridians every 45 dark, and writes "+X", "-Z", ...
                      on the sphere itself around each axis, as seen from inside, so the labels
                      land wherever envlight puts those directions. First, a smooth ramp is
                      taken through every layout both ways (envlight writing the layout, and
                      envlight reading the layout as written here from the formulas of
                      docs/formats.md) and compared with those formulas; then each picture is
                      compared with the pattern sampled at the formulas' directions. Either
                      off: exit 1, naming the layout.

    python3 tools/make_doc_images.py --only layouts    # just the layout pictures (about 20 s)

Only the standard library: PNGs are read and written here (8-bit RGB/RGBA, no interlace), and
the OpenEXR files convert writes (scanline, uncompressed, ZIP or ZIPS, half or float). The parts
are in tools/doc_images/: files (PNG, OpenEXR, PFM), drawing (text, tone mapping), pattern (the
test pattern and the layouts' formulas), layouts and renders (the two kinds of picture).
"""

import argparse
import tempfile
from pathlib import Path

from doc_images.files import OUT, REPO
from doc_images.layouts import make_layout_pictures
from doc_images.renders import make_renders


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--envlight", default=str(REPO / "build" / "envlight"))
    ap.add_argument("--only", choices=["renders", "layouts"],
                    help="make only the renders (hero, render_default, viewer) or only the layout pictures")
    a = ap.parse_args()
    envlight = str(Path(a.envlight).resolve())
    OUT.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="envlight-doc-images-") as tmp:
        if a.only != "layouts":
            make_renders(envlight, tmp)
        if a.only != "renders":
            make_layout_pictures(envlight, tmp)


if __name__ == "__main__":
    main()
