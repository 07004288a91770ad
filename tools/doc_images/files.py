"""Reading and writing the image files the pictures go through (PNG, OpenEXR, PFM), and running
the built binary. Only the standard library."""

import struct
import subprocess
import zlib
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent.parent
OUT = REPO / "docs" / "images"


def read_png(path):
    data = Path(path).read_bytes()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG")
    pos, idat, hdr = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            hdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            break
    w, h, depth, ctype, _, _, interlace = hdr
    if depth != 8 or ctype not in (2, 6) or interlace:
        raise ValueError(f"{path}: only 8-bit RGB/RGBA non-interlaced PNGs")
    bpp = 3 if ctype == 2 else 4
    raw = zlib.decompress(idat)
    stride = w * bpp
    rows, prev = [], bytearray(stride)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if f == 1:
            for i in range(bpp, stride):
                line[i] = (line[i] + line[i - bpp]) & 255
        elif f == 2:
            for i in range(stride):
                line[i] = (line[i] + prev[i]) & 255
        elif f == 3:
            for i in range(stride):
                left = line[i - bpp] if i >= bpp else 0
                line[i] = (line[i] + ((left + prev[i]) >> 1)) & 255
        elif f == 4:
            for i in range(stride):
                a = line[i - bpp] if i >= bpp else 0
                b = prev[i]
                c = prev[i - bpp] if i >= bpp else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        if bpp == 4:
            rgb = bytearray(w * 3)
            rgb[0::3], rgb[1::3], rgb[2::3] = line[0::4], line[1::4], line[2::4]
            rows.append(rgb)
        else:
            rows.append(line)
        prev = line
    return w, h, rows


def write_png(path, w, h, rows):
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)

    raw = b"".join(b"\x00" + bytes(r) for r in rows)
    png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
           + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))
    Path(path).write_bytes(png)


def side_by_side(left, right, gap=8, colour=(255, 255, 255)):
    (lw, lh, lrows), (rw, rh, rrows) = left, right
    if lh != rh:
        raise ValueError("side_by_side: the pictures must have the same height")
    fill = bytes(colour) * gap
    return lw + gap + rw, lh, [lrows[y] + fill + rrows[y] for y in range(lh)]


def run(cmd, cwd):
    print("+ " + " ".join(cmd), flush=True)
    subprocess.run(cmd, cwd=cwd, check=True, stdout=subprocess.DEVNULL)


def read_exr(path):
    """(width, height, rows of [r, g, b, r, g, b, ...] floats) of a scanline OpenEXR file with
    uncompressed, ZIPS or ZIP chunks and HALF or FLOAT channels: what `convert` writes."""
    data = Path(path).read_bytes()
    if data[:4] != b"\x76\x2f\x31\x01":
        raise ValueError(f"{path}: not an OpenEXR file")
    pos, attrs = 8, {}
    while data[pos] != 0:
        end = data.index(b"\0", pos)
        name = data[pos:end].decode()
        end2 = data.index(b"\0", end + 1)
        (n,) = struct.unpack_from("<i", data, end2 + 1)
        attrs[name] = data[end2 + 5:end2 + 5 + n]
        pos = end2 + 5 + n
    pos += 1
    chlist, channels, p = attrs["channels"], [], 0
    while chlist[p] != 0:
        end = chlist.index(b"\0", p)
        (ptype,) = struct.unpack_from("<i", chlist, end + 1)
        channels.append((chlist[p:end].decode(), ptype))
        p = end + 17
    compression = attrs["compression"][0]
    if compression not in (0, 2, 3) or any(t not in (1, 2) for _, t in channels):
        raise ValueError(f"{path}: only uncompressed, ZIPS or ZIP OpenEXR files of HALF or FLOAT channels")
    x0, y0, x1, y1 = struct.unpack("<iiii", attrs["dataWindow"])
    w, h = x1 - x0 + 1, y1 - y0 + 1
    per_chunk = 16 if compression == 3 else 1
    offsets = struct.unpack_from(f"<{(h + per_chunk - 1) // per_chunk}Q", data, pos)
    size = {1: 2, 2: 4}
    rows = [None] * h
    for off in offsets:
        y, n = struct.unpack_from("<ii", data, off)
        body = data[off + 8:off + 8 + n]
        lines = min(per_chunk, y1 + 1 - y)
        if compression and n < lines * w * sum(size[t] for _, t in channels):
            t = bytearray(zlib.decompress(body))
            for i in range(1, len(t)):  # undo the predictor, then the byte interleaving
                t[i] = (t[i - 1] + t[i] - 128) & 255
            u = bytearray(len(t))
            half = (len(t) + 1) // 2
            u[0::2], u[1::2] = t[:half], t[half:]
            body = bytes(u)
        q = 0
        for line in range(lines):
            ch = {}
            for name, t in channels:
                ch[name] = struct.unpack_from(f"<{w}{'e' if t == 1 else 'f'}", body, q)
                q += w * size[t]
            r, g, b = (ch["R"], ch["G"], ch["B"]) if "R" in ch else (ch["Y"],) * 3
            row = [0.0] * (3 * w)
            row[0::3], row[1::3], row[2::3] = r, g, b
            rows[y - y0 + line] = row
    return w, h, rows


def write_pfm(path, w, h, rows):
    """Little-endian RGB PFM; rows given top first, stored bottom first."""
    body = b"".join(struct.pack(f"<{3 * w}f", *rows[y]) for y in reversed(range(h)))
    Path(path).write_bytes(f"PF\n{w} {h}\n-1.0\n".encode() + body)
