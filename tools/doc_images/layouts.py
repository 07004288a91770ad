"""The layout pictures (docs/formats.md, "Inputs"): the formulas checked both ways, then one
picture per layout, each checked against the pattern."""

import sys
from pathlib import Path

from .drawing import draw_text_centred, framed, to_picture
from .files import OUT, read_exr, run, write_pfm, write_png
from .pattern import FACE_FILES, latlong_dir, layout_dir, pattern, unit


def picture_check(name, w, h, rows):
    """The share of a picture's pixels whose colour is off the pattern sampled at the documented
    formula's direction: about 0.1 (the edges that the resampling softens) when envlight and
    the formula agree on which face and grid line goes where."""
    off = total = 0
    for y in range(h):
        row = rows[y]
        for x in range(w):
            d = layout_dir(name, x + 0.5, y + 0.5, w, h)
            if d is None:
                continue
            want = pattern(unit(d))
            total += 1
            off += max(abs(row[3 * x + k] - want[k]) for k in range(3)) > 0.05
    return off / max(total, 1)


def ramp(d):
    """A smooth pattern with no symmetry at all, for the formula checks: 1.5 + d."""
    return (1.5 + d[0], 1.5 + d[1], 1.5 + d[2])


def ramp_error(name, w, h, rows):
    """The 90th percentile, over the pixels that show a direction, of the largest channel error
    against ramp() at the formula's direction: 0.1 or less where envlight follows the formulas
    (the resampling's blur), 0.8 or more where one face or the whole layout is mirrored or turned."""
    errs = []
    for y in range(h):
        for x in range(w):
            d = layout_dir(name, x + 0.5, y + 0.5, w, h)
            if d is not None:
                want = ramp(unit(d))
                errs.append(max(abs(rows[y][3 * x + k] - want[k]) for k in range(3)))
    errs.sort()
    return errs[int(len(errs) * 0.9)]


# name: (side of a face or square, image width and height in faces or squares). Faces large
# enough that the pixels along their edges, where the resampling is least exact, are less than a
# tenth of the image.
CHECK_SIZES = {"angular": (64, 1, 1), "mirrorball": (64, 1, 1), "equal-area": (64, 1, 1),
               "hcross": (48, 4, 3), "vcross": (48, 3, 4), "cube": (96, 1, 6), "faces": (48, 1, 1)}
CHECK_ERROR_LIMIT = 0.25


def check_formulas(envlight, tmp):
    """Both ways, for every layout: envlight's `convert --to NAME` of a lat-long ramp against the
    formulas, and envlight's reading of a ramp laid out here by the formulas (its `convert` to
    lat-long) against the lat-long formula. Returns the layouts that fail."""
    t = Path(tmp)
    W, H = 256, 128
    write_pfm(t / "ramp.pfm", W, H, [[c for x in range(W) for c in ramp(latlong_dir(x + 0.5, y + 0.5, W, H))]
                                       for y in range(H)])
    failed = []
    for name, (side, fw, fh) in CHECK_SIZES.items():
        run([envlight, "convert", str(t / "ramp.pfm"), "-o", str(t / f"ramp_{name}.exr"), "--to", name,
             "--size", str(side)], tmp)
        parts = [(axis, t / f"ramp_{name}_{suffix}.exr") for suffix, axis in FACE_FILES] if name == "faces" \
            else [(name, t / f"ramp_{name}.exr")]
        written = max(ramp_error(n, *read_exr(f)) for n, f in parts)
        # The other way: the ramp laid out by the formulas, read by envlight.
        if name == "faces":
            for suffix, axis in FACE_FILES:
                write_pfm(t / f"in_{suffix}.pfm", side, side,
                          [[c for x in range(side) for c in ramp(unit(layout_dir(axis, x + 0.5, y + 0.5, side, side)))]
                           for y in range(side)])
            source, extra = t / "in_px.pfm", []
        else:
            w, h = side * fw, side * fh
            rows = []
            for y in range(h):
                row = []
                for x in range(w):
                    d = layout_dir(name, x + 0.5, y + 0.5, w, h)
                    row.extend((0.0, 0.0, 0.0) if d is None else ramp(unit(d)))
                rows.append(row)
            source = t / f"in_{name}.pfm"
            write_pfm(source, w, h, rows)
            extra = ["--projection", name] if fw == fh else []  # squares are not told by their size
        run([envlight, "convert", str(source), "-o", str(t / f"back_{name}.exr"), "--size", "128"] + extra, tmp)
        read = ramp_error("latlong", *read_exr(t / f"back_{name}.exr"))
        ok = written < CHECK_ERROR_LIMIT and read < CHECK_ERROR_LIMIT
        print(f"  {name}: error {written:.3f} written, {read:.3f} read (90th percentile): "
              f"{'the formulas hold' if ok else 'NOT THE FORMULAS OF docs/formats.md'}", flush=True)
        if not ok:
            failed.append(name)
    return failed


# name, --size, margins (left, top, right, bottom)
LAYOUTS = [("latlong", 512, (30, 8, 8, 24)), ("angular", 256, (8, 8, 8, 26)),
           ("mirrorball", 256, (8, 8, 8, 26)), ("equal-area", 256, (28, 24, 28, 24)),
           ("hcross", 96, (0, 0, 0, 0)), ("vcross", 96, (0, 0, 0, 0)), ("cube", 80, (0, 0, 0, 0)),
           ("faces", 72, (0, 22, 0, 0))]
PATTERN_SIZE = (1024, 512)
PICTURE_OFF_LIMIT = 0.2  # share of a picture's pixels off the pattern: 0.15 at most when all is well


def annotate(name, img, x0, y0, w, h):
    """The axes that the picture cannot show by itself (singular ones, edges), in its margins."""
    if name == "latlong":
        for i, axis in enumerate(["-Z", "+X", "+Z", "-X", "-Z"]):
            draw_text_centred(img, x0 + min(max(i * w // 4, 10), w - 10), y0 + h + 12, axis)
        draw_text_centred(img, x0 // 2, y0 + 7, "+Y")
        draw_text_centred(img, x0 // 2, y0 + h - 7, "-Y")
    elif name == "angular":
        draw_text_centred(img, x0 + w // 2, y0 + h + 13, "RIM = -Z")
    elif name == "mirrorball":
        draw_text_centred(img, x0 + w // 2, y0 + h + 13, "RIM = +Z")
    elif name == "equal-area":
        # The horizon is the diamond through the edges' midpoints; the corners are -Y.
        draw_text_centred(img, x0 + w // 2, y0 // 2, "-X")
        draw_text_centred(img, x0 + w // 2, y0 + h + y0 // 2, "+X")
        draw_text_centred(img, x0 // 2, y0 + h // 2, "+Z")
        draw_text_centred(img, x0 + w + x0 // 2, y0 + h // 2, "-Z")
        for cx in (x0 // 2, x0 + w + x0 // 2):
            for cy in (y0 // 2, y0 + h + y0 // 2):
                draw_text_centred(img, cx, cy, "-Y")


def make_layout_pictures(envlight, tmp):
    t = Path(tmp)
    failed = check_formulas(envlight, tmp)
    W, H = PATTERN_SIZE
    rows = []
    for y in range(H):
        row = []
        for x in range(W):
            row.extend(pattern(latlong_dir(x + 0.5, y + 0.5, W, H)))
        rows.append(row)
    write_pfm(t / "pattern.pfm", W, H, rows)
    for name, size, (left, top, right, bottom) in LAYOUTS:
        out = t / f"{name}.exr"
        run([envlight, "convert", str(t / "pattern.pfm"), "-o", str(out), "--to", name, "--size", str(size)], tmp)
        if name == "faces":
            tiles = []
            for suffix, axis in FACE_FILES:
                fw, fh, frows = read_exr(t / f"faces_{suffix}.exr")
                off = picture_check(axis, fw, fh, frows)
                print(f"  faces _{suffix}: {off:.1%} of the pixels off the pattern", flush=True)
                if off > PICTURE_OFF_LIMIT:
                    failed.append(f"faces _{suffix}")
                tiles.append((suffix, to_picture(fw, fh, frows)))
            gap = 8
            w = len(tiles) * size + (len(tiles) - 1) * gap
            img = [bytearray(b"\xff" * 3 * w) for _ in range(size)]
            for k, (_, pic) in enumerate(tiles):
                for y in range(size):
                    img[y][3 * k * (size + gap):3 * (k * (size + gap) + size)] = pic[y]
            W2, H2, pic, x0, y0 = framed(w, size, img, left, top, right, bottom)
            for k, (suffix, _) in enumerate(tiles):
                draw_text_centred(pic, x0 + k * (size + gap) + size // 2, top // 2, "_" + suffix)
        else:
            w, h, frows = read_exr(out)
            off = picture_check(name, w, h, frows)
            print(f"  {name}: {off:.1%} of the pixels off the pattern", flush=True)
            if off > PICTURE_OFF_LIMIT:
                failed.append(name)
            W2, H2, pic, x0, y0 = framed(w, h, to_picture(w, h, frows), left, top, right, bottom)
            annotate(name, pic, x0, y0, w, h)
        path = OUT / f"layout_{name}.png"
        write_png(path, W2, H2, pic)
        print(f"wrote {path} ({W2}x{H2}, {path.stat().st_size // 1024} KB)")
    if failed:
        sys.exit(f"make_doc_images: {', '.join(failed)}: envlight does not follow the formulas of "
                 "docs/formats.md (see above)")
