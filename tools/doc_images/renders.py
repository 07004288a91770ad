"""The renders: hero.png, render_default.png and viewer.png."""

import shutil
import sys
from pathlib import Path

from .files import OUT, REPO, read_png, run, side_by_side, write_png

HERO_MAP = "tests/data/city.exr"
HERO_COUNT = "64"


def make_renders(envlight, tmp):
    t = Path(tmp)
    hero_map = str(REPO / HERO_MAP)
    run([envlight, "lights", hero_map, "--count", HERO_COUNT, "-o", str(t / "lights.json"),
         "--preview", str(t / "preview.png")], tmp)
    preview = read_png(t / "preview.png")
    run([envlight, "render", hero_map, "--count", HERO_COUNT, "--size", f"{preview[0]}x{preview[1]}",
         "--soft", "--msaa", "4", "-o", str(t / "render.png")], tmp)
    write_png(OUT / "hero.png", *side_by_side(preview, read_png(t / "render.png")))
    print(f"wrote {OUT / 'hero.png'}")

    run([envlight, "render", "builtin:sky", "--count", "64", "--msaa", "4", "-o", str(OUT / "render_default.png")], tmp)
    print(f"wrote {OUT / 'render_default.png'}")

    if shutil.which("xvfb-run"):
        run(["xvfb-run", "-a", "-s", "-noreset -screen 0 1280x800x24", envlight, "view", "--frames", "1",
             "--count", "64", "--screenshot", str(OUT / "viewer.png")], tmp)
        print(f"wrote {OUT / 'viewer.png'}")
    else:
        print("xvfb-run not found: docs/images/viewer.png left as it is", file=sys.stderr)
