"""The layouts' formulas in numpy (none of envlight's code) and the supersampling of a lat-long
into each layout."""
import numpy as np

from .common import SIDE, SS, SS_HOT, luminance


# ----------------------------------------------------------------------------- lat-long
def latlong_dirs(W, H):
    """Pixel-centre directions (H, W, 3) and per-row solid angles (H,) in envlight's frame."""
    phi = 2 * np.pi * (np.arange(W) + 0.5) / W
    th = np.pi * (np.arange(H) + 0.5) / H
    st, ct = np.sin(th)[:, None], np.cos(th)[:, None]
    d = np.stack(np.broadcast_arrays(np.sin(phi)[None, :] * st, ct, -np.cos(phi)[None, :] * st), axis=-1)
    edges = np.pi * np.arange(H + 1) / H
    dw = (2 * np.pi / W) * (np.cos(edges[:-1]) - np.cos(edges[1:]))
    return d, dw


def latlong_lookup(img, d):
    """Bilinear lookup of lat-long img at unit directions d (..., 3); phi wraps, theta clamps."""
    H, W, _ = img.shape
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    th = np.arccos(np.clip(y, -1.0, 1.0))
    ph = np.mod(np.arctan2(x, -z), 2 * np.pi)
    u = ph / (2 * np.pi) * W - 0.5
    v = np.clip(th / np.pi * H - 0.5, 0, H - 1)
    u0 = np.floor(u)
    fu = (u - u0)[..., None].astype(np.float32)
    u0 = u0.astype(np.int64) % W
    u1 = (u0 + 1) % W
    v0 = np.floor(v).astype(np.int64)
    fv = (v - v0)[..., None].astype(np.float32)
    v0 = np.minimum(v0, H - 1)
    v1 = np.minimum(v0 + 1, H - 1)
    return ((1 - fv) * ((1 - fu) * img[v0, u0] + fu * img[v0, u1]) + fv * ((1 - fu) * img[v1, u0] + fu * img[v1, u1]))


# ----------------------------------------------------------------------------- layouts
# Each direction function takes continuous image positions x (right), y (down) in pixels of an
# n x n square (or an f x f face) and returns (d (...,3) unit, valid mask, jacobian dOmega/dpx^2).
def norm(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def angular_dir(x, y, n):
    a, b = 2 * x / n - 1, 1 - 2 * y / n
    r = np.sqrt(a * a + b * b)
    valid = r <= 1
    rs = np.where(r > 1e-12, r, 1e-12)
    s = np.where(r > 1e-12, np.sin(np.pi * rs) / rs, np.pi)
    d = np.stack([-a * s, b * s, np.cos(np.pi * r)], axis=-1)
    jac = np.pi * s * (2.0 / n) ** 2  # dOmega/dA = pi sin(pi r)/r, dA = (2/n)^2 per px^2
    return norm(d), valid, jac


def mirrorball_dir(x, y, n):
    a, b = 2 * x / n - 1, 1 - 2 * y / n
    r2 = a * a + b * b
    valid = r2 <= 1
    c = np.sqrt(np.clip(1 - r2, 0, None))
    d = np.stack([-2 * a * c, 2 * b * c, 2 * r2 - 1], axis=-1)
    jac = np.full_like(a, 4.0 * (2.0 / n) ** 2)  # dOmega = 4 da db
    return norm(np.where(valid[..., None], d, [0.0, 0.0, 1.0])), valid, jac


def equal_area_square_to_sphere(px, py):
    """pbrt-v4's EqualAreaSquareToSphere (Clarberg), vectorised; returns pbrt-frame xyz."""
    u, v = 2 * px - 1, 2 * py - 1
    up, vp = np.abs(u), np.abs(v)
    sd = 1 - (up + vp)
    r = 1 - np.abs(sd)
    phi = np.where(r == 0, 1.0, (vp - up) / np.where(r == 0, 1, r) + 1) * np.pi / 4
    z = np.copysign(1 - r * r, sd)
    cphi = np.copysign(np.cos(phi), u)
    sphi = np.copysign(np.sin(phi), v)
    k = r * np.sqrt(np.clip(2 - r * r, 0, None))
    return np.stack([cphi * k, sphi * k, z], axis=-1)


def equal_area_sphere_to_square(d):
    """Exact inverse (pbrt's uses a polynomial atan); d in pbrt's frame."""
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    ax, ay, az = np.abs(x), np.abs(y), np.abs(z)
    r = np.sqrt(np.clip(1 - az, 0, None))
    mx, mn = np.maximum(ax, ay), np.minimum(ax, ay)
    phi = np.arctan2(mn, np.where(mx == 0, 1, mx)) * 2 / np.pi
    phi = np.where(ax < ay, 1 - phi, phi)
    v = phi * r
    u = r - v
    neg = z < 0
    u, v = np.where(neg, 1 - v, u), np.where(neg, 1 - u, v)
    u, v = np.copysign(u, x), np.copysign(v, y)
    return 0.5 * (u + 1), 0.5 * (v + 1)


def equal_area_dir(x, y, n):
    dp = equal_area_square_to_sphere(np.clip(x / n, 0, 1), np.clip(y / n, 0, 1))
    d = np.stack([dp[..., 1], dp[..., 2], -dp[..., 0]], axis=-1)
    return norm(d), np.ones(x.shape, bool), np.full(x.shape, 4 * np.pi / n ** 2)


def ea_inverse(d, n):
    px, py = equal_area_sphere_to_square(np.stack([-d[..., 2], d[..., 0], d[..., 1]], axis=-1))
    return px * n, py * n


X, Y, Z = np.eye(3)
# The hcross's six tiles, (centre, image-right, image-down), derived from continuity: middle row
# +X +Z -X -Z turning to the right as seen from inside, +Y above and -Y below +Z.
TILES = {
    "+X": (X, Z, -Y), "+Z": (Z, -X, -Y), "-X": (-X, -Z, -Y), "-Z": (-Z, X, -Y),
    "+Y": (Y, -X, Z), "-Y": (-Y, -X, -Z),
}
HCROSS_POS = {"+X": (0, 1), "+Z": (1, 1), "-X": (2, 1), "-Z": (3, 1), "+Y": (1, 0), "-Y": (1, 2)}
VCROSS_POS = {"+Y": (1, 0), "+X": (0, 1), "+Z": (1, 1), "-X": (2, 1), "-Y": (1, 2), "-Z": (1, 3)}  # -Z rot 180
# three.js / glTF face files: the hcross tiles as they are (px = envlight -X, ...).
FACE_FILES = {"px": "-X", "nx": "+X", "py": "+Y", "ny": "-Y", "pz": "+Z", "nz": "-Z"}
# OpenEXR cube (ImfEnvmap.cpp, inverted): per face (centre, right, down) in s-coordinates that map
# pixel CENTRES 0..f-1 onto -1..1.
CUBE_FACES = [("+X", (X, Z, -Y)), ("-X", (-X, -Z, -Y)), ("+Y", (Y, X, -Z)),
              ("-Y", (-Y, X, Z)), ("+Z", (Z, -X, -Y)), ("-Z", (-Z, X, -Y))]


def face_dir_fn(c, r, dn, centre_to_centre=False):
    c, r, dn = (np.asarray(v, float) for v in (c, r, dn))

    def fn(x, y, f):
        if centre_to_centre:
            a, b = (x - 0.5) / (f - 1) * 2 - 1, (y - 0.5) / (f - 1) * 2 - 1
            scale = 2.0 / (f - 1)
        else:
            a, b = 2 * x / f - 1, 2 * y / f - 1
            scale = 2.0 / f
        v = c + a[..., None] * r + b[..., None] * dn
        jac = scale ** 2 / (1 + a * a + b * b) ** 1.5
        if centre_to_centre:  # the outer half-pixels overlap the next face: count them once
            jac = jac * ((np.abs(a) <= 1) & (np.abs(b) <= 1))
        return norm(v), np.ones(x.shape, bool), jac
    return fn


def hot_threshold(img):
    """A quarter of the luminance above which the lat-long's pixels hold half its energy."""
    H, W, _ = img.shape
    _, dw = latlong_dirs(W, H)
    Lum = luminance(img)
    e = (Lum * dw[:, None]).ravel()
    order = np.argsort(e)[::-1]
    k = np.searchsorted(np.cumsum(e[order]) / e.sum(), 0.5)
    return float(Lum.ravel()[order[k]]) / 4


def supersample(img, dir_fn, n, ss=SS, want_omega=False, rows_per_chunk=None, hot=None, ss_hot=SS_HOT):
    """n x n target from lat-long img, ss x ss subsamples per pixel, mean over valid subsamples.
    Pixels where a subsample's luminance exceeds `hot` (near the few hot pixels that hold most
    of the energy of maps with small bright lamps) are redone with ss_hot x ss_hot subsamples."""
    out = np.zeros((n, n, 3), np.float32)
    peak = np.zeros((n, n), np.float32)
    omega = np.zeros((n, n, 4)) if want_omega else None  # solid angle, then sum dOmega*d
    offs = (np.arange(ss) + 0.5) / ss
    rows_per_chunk = rows_per_chunk or max(1, 2 ** 20 // (n * ss * ss))
    xs = (np.arange(n)[:, None] + offs[None, :]).reshape(-1)  # n*ss
    for r0 in range(0, n, rows_per_chunk):
        r1 = min(n, r0 + rows_per_chunk)
        ys = (np.arange(r0, r1)[:, None] + offs[None, :]).reshape(-1)
        yy, xx = np.meshgrid(ys, xs, indexing="ij")
        d, valid, jac = dir_fn(xx, yy, n)
        col = latlong_lookup(img, d) * valid[..., None]
        shp = (r1 - r0, ss, n, ss)
        s = col.reshape(shp + (3,)).sum(axis=(1, 3))
        cnt = valid.reshape(shp).sum(axis=(1, 3))
        out[r0:r1] = s / np.maximum(cnt, 1)[..., None]
        peak[r0:r1] = luminance(col).reshape(shp).max(axis=(1, 3))
        if want_omega:
            w = (jac * valid) / (ss * ss)
            omega[r0:r1, :, 0] = w.reshape(shp).sum(axis=(1, 3))
            omega[r0:r1, :, 1:] = (w[..., None] * d).reshape(shp + (3,)).sum(axis=(1, 3))
    if hot is not None:
        jy, ix = np.nonzero(peak > hot)
        offs = (np.arange(ss_hot) + 0.5) / ss_hot
        oy, ox = np.meshgrid(offs, offs, indexing="ij")
        per = max(1, 2 ** 20 // (ss_hot * ss_hot))
        for k0 in range(0, len(jy), per):
            yy = jy[k0:k0 + per, None, None] + oy[None]
            xx = ix[k0:k0 + per, None, None] + ox[None]
            d, valid, _ = dir_fn(xx, yy, n)
            col = latlong_lookup(img, d) * valid[..., None]
            cnt = valid.sum(axis=(1, 2))
            out[jy[k0:k0 + per], ix[k0:k0 + per]] = col.sum(axis=(1, 2)) / np.maximum(cnt, 1)[:, None]
    return out, omega


def make_layouts(img, side=SIDE, want_omega=False):
    """Returns {layout: (image, omega or None)}, faces as a dict of six images."""
    res = {}
    hot = hot_threshold(img)
    for name, fn in (("angular", angular_dir), ("mirrorball", mirrorball_dir), ("equal-area", equal_area_dir)):
        res[name] = supersample(img, fn, side, want_omega=want_omega, hot=hot)
    tiles = {k: supersample(img, face_dir_fn(*v), side, want_omega=want_omega, hot=hot) for k, v in TILES.items()}
    f = side

    def assemble(w, h, pos, rot=None):
        im = np.zeros((h * f, w * f, 3), np.float32)
        om = np.zeros((h * f, w * f, 4)) if want_omega else None
        for k, (cx, cy) in pos.items():
            t, o = tiles[k]
            if rot == k:
                t = t[::-1, ::-1]
                o = o[::-1, ::-1] if o is not None else None
            im[cy * f:(cy + 1) * f, cx * f:(cx + 1) * f] = t
            if want_omega:
                om[cy * f:(cy + 1) * f, cx * f:(cx + 1) * f] = o
        return im, om
    res["hcross"] = assemble(4, 3, HCROSS_POS)
    res["vcross"] = assemble(3, 4, VCROSS_POS, rot="-Z")
    res["faces"] = {fk: tiles[tk] for fk, tk in FACE_FILES.items()}
    cube = [supersample(img, face_dir_fn(*v, centre_to_centre=True), side, want_omega=want_omega, hot=hot)
            for _, v in CUBE_FACES]
    res["cube"] = (np.concatenate([c[0] for c in cube], axis=0),
                   np.concatenate([c[1] for c in cube], axis=0) if want_omega else None)
    return res
