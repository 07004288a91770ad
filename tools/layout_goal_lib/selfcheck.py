"""--selfcheck: the formulas of layouts.py against known directions, round trips and OpenEXR."""
import numpy as np

from .common import SIDE, luminance
from .layouts import (CUBE_FACES, HCROSS_POS, TILES, X, Y, Z, angular_dir, ea_inverse, equal_area_dir,
                      face_dir_fn, latlong_dirs, mirrorball_dir, norm, supersample)
from .metric import angle_deg


# ----------------------------------------------------------------------------- self-check
def self_check():
    """Known directions land where the formulas say; forward/inverse round trips; 4 pi."""
    ok = True
    n = SIDE
    msgs = []
    # 1. analytic points
    checks = [
        ("angular centre = +Z", angular_dir(np.array(n / 2.), np.array(n / 2.), n)[0], Z),
        ("angular right-mid = -X (pi/2 at r=1/2)", angular_dir(np.array(0.75 * n), np.array(n / 2.), n)[0], -X),
        ("angular top-mid = +Y", angular_dir(np.array(n / 2.), np.array(0.25 * n), n)[0], Y),
        ("mirrorball centre = -Z", mirrorball_dir(np.array(n / 2.), np.array(n / 2.), n)[0], -Z),
        ("mirrorball r=1/sqrt2 right = -X", mirrorball_dir(np.array(n / 2. * (1 + 2 ** -.5)), np.array(n / 2.), n)[0], -X),
        ("equal-area centre = pbrt +z = envlight +Y", equal_area_dir(np.array(n / 2.), np.array(n / 2.), n)[0], Y),
        ("equal-area corner = pbrt -z = envlight -Y", equal_area_dir(np.array(0.), np.array(0.), n)[0], -Y),
        ("equal-area right-mid edge centre(u=1,v=0 r=1) = pbrt +x = envlight -Z",
         equal_area_dir(np.array(float(n)), np.array(n / 2.), n)[0], -Z),
    ]
    for k, (c, r, dn) in TILES.items():
        checks.append((f"tile {k} centre", face_dir_fn(c, r, dn)(np.array(n / 2.), np.array(n / 2.), n)[0], c))
    for name, d, want in checks:
        err = angle_deg(d, want)
        good = err < 1e-6
        ok &= good
        if not good:
            msgs.append(f"FAIL {name}: got {np.round(d, 4)}")
    # 2. continuity of the hcross: shared edges of neighbouring tiles give the same direction
    f = n
    full = {}
    for k, (cx, cy) in HCROSS_POS.items():
        full[(cx, cy)] = face_dir_fn(*TILES[k])
    for (cx, cy), fn in full.items():
        for dx, dy in ((1, 0), (0, 1)):
            nb = full.get(((cx + dx) % 4, cy + dy) if dy == 0 else (cx, cy + dy))
            if nb is None:
                continue
            t = np.linspace(0.1, f - 0.1, 7)
            if dx:
                a = fn(np.full_like(t, f), t, f)[0]
                b = nb(np.zeros_like(t), t, f)[0]
            else:
                a = fn(t, np.full_like(t, f), f)[0]
                b = nb(t, np.zeros_like(t), f)[0]
            if np.max(np.abs(a - b)) > 1e-9:
                ok = False
                msgs.append(f"FAIL hcross edge at tile {(cx, cy)} -> {(cx + dx, cy + dy)}")
    # vcross: -Y bottom edge continues into the rotated -Z tile's top edge
    zr = face_dir_fn(-Z, -X, Y)  # -Z as rotated in the vcross
    t = np.linspace(0.1, f - 0.1, 7)
    a = face_dir_fn(*TILES["-Y"])(t, np.full_like(t, f), f)[0]
    b = zr(t, np.zeros_like(t), f)[0]
    if np.max(np.abs(a - b)) > 1e-9:
        ok = False
        msgs.append("FAIL vcross -Y/-Z edge")
    # the rotated tile is the hcross -Z tile turned 180 degrees
    a = zr(t, t[::-1] * 0 + 10.5, f)[0]
    b = face_dir_fn(*TILES["-Z"])(f - t, np.full_like(t, f - 10.5), f)[0]
    if np.max(np.abs(a - b)) > 1e-9:
        ok = False
        msgs.append("FAIL vcross -Z is not hcross -Z rotated 180")
    # OpenEXR cube against ImfEnvmap.cpp's direction(), evaluated literally at integer pixels
    for fi, (k, (c, r, dn)) in enumerate(CUBE_FACES):
        px_, py_ = 3.0, 100.0  # pixel within the face region (x, y'), integer = pixel centre
        sof = n
        # pixelPosition inverse per face (ImfEnvmap.cpp)
        inv = {"+X": (sof - 1 - py_, px_), "-X": (sof - 1 - py_, sof - 1 - px_), "+Y": (px_, sof - 1 - py_),
               "-Y": (px_, py_), "+Z": (sof - 1 - px_, sof - 1 - py_), "-Z": (px_, sof - 1 - py_)}[k]
        s = [q / (sof - 1) * 2 - 1 for q in inv]
        ex = {"+X": (1, s[0], s[1]), "-X": (-1, s[0], s[1]), "+Y": (s[0], 1, s[1]), "-Y": (s[0], -1, s[1]),
              "+Z": (s[0], s[1], 1), "-Z": (s[0], s[1], -1)}[k]
        mine = face_dir_fn(c, r, dn, centre_to_centre=True)(np.array(px_ + 0.5), np.array(py_ + 0.5), n)[0]
        if angle_deg(mine, ex) > 1e-6:
            ok = False
            msgs.append(f"FAIL cube face {k}: {mine} vs OpenEXR {ex}")
    # 3. round trips direction -> position -> direction
    rng = np.random.default_rng(1)
    d = norm(rng.normal(size=(20000, 3)))
    px, py = ea_inverse(d, n)
    e = np.max(np.linalg.norm(equal_area_dir(px, py, n)[0] - d, axis=1))
    if e > 1e-9:
        ok = False
        msgs.append(f"FAIL equal-area round trip {e}")
    # angular inverse: angle from +Z = pi r, azimuth from (-x, y)
    th = np.arccos(np.clip(d[:, 2], -1, 1))
    rr = th / np.pi
    ps = np.arctan2(d[:, 1], -d[:, 0])
    e = np.max(np.linalg.norm(angular_dir((rr * np.cos(ps) + 1) * n / 2, (1 - rr * np.sin(ps)) * n / 2, n)[0] - d, axis=1))
    if e > 1e-6:
        ok = False
        msgs.append(f"FAIL angular round trip {e}")
    # mirror ball inverse: r^2 = (1 + z)/2
    rr = np.sqrt((1 + d[:, 2]) / 2)
    e = np.max(np.linalg.norm(mirrorball_dir((rr * np.cos(ps) + 1) * n / 2, (1 - rr * np.sin(ps)) * n / 2, n)[0] - d, axis=1)[rr < 0.999])
    if e > 1e-6:
        ok = False
        msgs.append(f"FAIL mirrorball round trip {e}")
    # 4. a bright spot in the lat-long lands at the predicted pixel of each layout
    W, H = 256, 128
    dd, _ = latlong_dirs(W, H)
    spot_dir = norm(np.array([0.5, 0.3, 0.8]))
    spot = np.zeros((H, W, 3), np.float32)
    spot[np.arccos(np.clip(dd @ spot_dir, -1, 1)) < 0.06] = 1
    m = 128
    for name, fn in (("angular", angular_dir), ("mirrorball", mirrorball_dir), ("equal-area", equal_area_dir)):
        im, _ = supersample(spot, fn, m, ss=2)
        Lm = luminance(im)
        # centroid of the lit pixels
        ys, xs = np.nonzero(Lm > 0.5)
        got = fn(np.array(xs.mean() + 0.5), np.array(ys.mean() + 0.5), m)[0]
        err = angle_deg(got, spot_dir)
        if err > 3:
            ok = False
            msgs.append(f"FAIL spot {name}: {err:.2f} deg")
    return ok, msgs
