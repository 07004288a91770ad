"""The test pattern on the sphere, and the layouts' formulas of docs/formats.md (pixel position
-> direction) that the pictures are checked against."""

import math

from .drawing import glyph_on, srgb_to_linear, text_width


# Each axis: its colour (sRGB) and the label's frame on the sphere as seen from inside: right
# and up on the tangent plane at the axis (right = axis x up, so "+Z" reads left to right in
# the lat-long image, where the right of +Z is -X).
AXES = [
    ("+X", (1, 0, 0), (200, 60, 50), (0, 0, 1), (0, 1, 0)),
    ("-X", (-1, 0, 0), (115, 35, 30), (0, 0, -1), (0, 1, 0)),
    ("+Y", (0, 1, 0), (70, 160, 70), (-1, 0, 0), (0, 0, -1)),
    ("-Y", (0, -1, 0), (35, 90, 40), (-1, 0, 0), (0, 0, 1)),
    ("+Z", (0, 0, 1), (60, 105, 205), (-1, 0, 0), (0, 1, 0)),
    ("-Z", (0, 0, -1), (30, 50, 115), (1, 0, 0), (0, 1, 0)),
]
AXIS_LINEAR = [tuple(srgb_to_linear(c) for c in a[2]) for a in AXES]
LABEL_CELL = 0.06  # one font cell on the tangent plane (about 3.4 degrees)
GRID_HALF_WIDTH = math.radians(0.6)


def pattern(d):
    """The test pattern's linear RGB in direction d (unit)."""
    x, y, z = d
    ax, ay, az = abs(x), abs(y), abs(z)
    k = (0 if x > 0 else 1) if ax >= ay and ax >= az else (2 if y > 0 else 3) if ay >= az else (4 if z > 0 else 5)
    name, axis, _, right, up = AXES[k]
    cos_a = x * axis[0] + y * axis[1] + z * axis[2]
    s = (x * right[0] + y * right[1] + z * right[2]) / cos_a
    t = (x * up[0] + y * up[1] + z * up[2]) / cos_a
    half_w, half_h = (text_width(name, 1) + 3) / 2 * LABEL_CELL, 10 / 2 * LABEL_CELL
    base = AXIS_LINEAR[k]
    if abs(s) < half_w and abs(t) < half_h:  # the label's box: dark, the text white
        col = math.floor((s + half_w) / LABEL_CELL - 1.5)
        row = math.floor((half_h - t) / LABEL_CELL - 1.5)
        if glyph_on(name, col, row):
            return (0.9, 0.9, 0.9)
        return tuple(0.3 * c for c in base)
    lat = math.asin(max(-1.0, min(1.0, y)))
    if abs(lat) < GRID_HALF_WIDTH:  # the horizon
        return (0.75, 0.75, 0.75)
    near = abs(lat - round(lat / math.radians(30)) * math.radians(30))
    if near < GRID_HALF_WIDTH and abs(lat) < math.radians(80):
        return tuple(0.35 * c for c in base)
    if abs(lat) < math.radians(75):
        phi = math.atan2(x, -z)
        near = abs(phi - round(phi / math.radians(45)) * math.radians(45)) * math.cos(lat)
        if near < GRID_HALF_WIDTH:
            return tuple(0.35 * c for c in base)
    return base


# The layouts' formulas (docs/formats.md), pixel position (x, y) -> direction or None, for the
# check: each picture's pixels are compared with the pattern sampled here at these directions.
def latlong_dir(x, y, w, h):
    phi, theta = 2 * math.pi * x / w, math.pi * y / h
    return (math.sin(phi) * math.sin(theta), math.cos(theta), -math.cos(phi) * math.sin(theta))


def angular_dir(x, y, n):
    a, b = 2 * x / n - 1, 1 - 2 * y / n
    r = math.hypot(a, b)
    if r > 1:
        return None
    s = math.sin(math.pi * r) / r if r > 0 else math.pi
    return (-a * s, b * s, math.cos(math.pi * r))


def mirrorball_dir(x, y, n):
    a, b = 2 * x / n - 1, 1 - 2 * y / n
    r2 = a * a + b * b
    if r2 > 1:
        return None
    c = math.sqrt(1 - r2)
    return (-2 * a * c, 2 * b * c, 2 * r2 - 1)


def equal_area_dir(x, y, n):
    """pbrt-v4's EqualAreaSquareToSphere at ((x, y) / n), turned into envlight's frame."""
    u, v = 2 * x / n - 1, 2 * y / n - 1
    up, vp = abs(u), abs(v)
    signed = 1 - (up + vp)
    r = 1 - abs(signed)
    phi = (1 if r == 0 else (vp - up) / r + 1) * math.pi / 4
    zp = math.copysign(1 - r * r, signed)
    q = r * math.sqrt(max(0.0, 2 - r * r))
    xp, yp = math.copysign(math.cos(phi), u) * q, math.copysign(math.sin(phi), v) * q
    return (yp, zp, -xp)


def _tile(centre, right, down):
    return (centre, right, down)


# Cube faces as tiles of the image: centre, image right, image down (faces as seen from inside).
FACE_TILES = {
    "+X": _tile((1, 0, 0), (0, 0, 1), (0, -1, 0)), "-X": _tile((-1, 0, 0), (0, 0, -1), (0, -1, 0)),
    "+Y": _tile((0, 1, 0), (-1, 0, 0), (0, 0, 1)), "-Y": _tile((0, -1, 0), (-1, 0, 0), (0, 0, -1)),
    "+Z": _tile((0, 0, 1), (-1, 0, 0), (0, -1, 0)), "-Z": _tile((0, 0, -1), (1, 0, 0), (0, -1, 0)),
}


def _turned(name):  # the same face upside down
    c, r, d = FACE_TILES[name]
    return (c, tuple(-v for v in r), tuple(-v for v in d))


HCROSS_TILES = {(0, 1): FACE_TILES["+X"], (1, 1): FACE_TILES["+Z"], (2, 1): FACE_TILES["-X"],
                (3, 1): FACE_TILES["-Z"], (1, 0): FACE_TILES["+Y"], (1, 2): FACE_TILES["-Y"]}
VCROSS_TILES = {(1, 0): FACE_TILES["+Y"], (0, 1): FACE_TILES["+X"], (1, 1): FACE_TILES["+Z"],
                (2, 1): FACE_TILES["-X"], (1, 2): FACE_TILES["-Y"], (1, 3): _turned("-Z")}
# OpenEXR's cube (ImfEnvmap.cpp's CubeMap::direction): +X -X +Y -Y +Z -Z top to bottom, the
# sides as in the crosses, +Y and -Y upside down relative to them; pixel centres on the edges.
CUBE_TILES = {(0, 0): FACE_TILES["+X"], (0, 1): FACE_TILES["-X"], (0, 2): _turned("+Y"),
              (0, 3): _turned("-Y"), (0, 4): FACE_TILES["+Z"], (0, 5): FACE_TILES["-Z"]}
# glTF / KTX faces: left-handed, so _px shows envlight's -X; each tiles as in the cross.
FACE_FILES = [("px", "-X"), ("nx", "+X"), ("py", "+Y"), ("ny", "-Y"), ("pz", "+Z"), ("nz", "-Z")]


def tiled_dir(x, y, f, tiles, centre_to_centre=False):
    tile = tiles.get((int(x // f), int(y // f)))
    if tile is None:
        return None
    lx, ly = x - (x // f) * f, y - (y // f) * f
    if centre_to_centre:
        s, t = (lx - 0.5) / (f - 1) * 2 - 1, (ly - 0.5) / (f - 1) * 2 - 1
    else:
        s, t = 2 * lx / f - 1, 2 * ly / f - 1
    c, r, d = tile
    return tuple(c[k] + s * r[k] + t * d[k] for k in range(3))


def layout_dir(name, x, y, w, h):
    if name == "latlong":
        return latlong_dir(x, y, w, h)
    if name == "angular":
        return angular_dir(x, y, w)
    if name == "mirrorball":
        return mirrorball_dir(x, y, w)
    if name == "equal-area":
        return equal_area_dir(x, y, w)
    if name == "hcross":
        return tiled_dir(x, y, w // 4, HCROSS_TILES)
    if name == "vcross":
        return tiled_dir(x, y, w // 3, VCROSS_TILES)
    if name == "cube":
        return tiled_dir(x, y, w, CUBE_TILES, centre_to_centre=True)
    return tiled_dir(x, y, w, {(0, 0): FACE_TILES[name]})  # one face file: its axis


def unit(d):
    n = math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
    return (d[0] / n, d[1] / n, d[2] / n)
