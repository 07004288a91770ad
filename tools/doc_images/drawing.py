"""Text in the pictures (a 5 x 7 bitmap font), sRGB, and the tone-mapped, framed picture of a
map read back."""


# A 5 x 7 bitmap font: just the characters the pictures use.
FONT = {
    " ": "..... ..... ..... ..... ..... ..... .....",
    "+": "..... ..#.. ..#.. ##### ..#.. ..#.. .....",
    "-": "..... ..... ..... ##### ..... ..... .....",
    "=": "..... ..... ##### ..... ##### ..... .....",
    "_": "..... ..... ..... ..... ..... ..... #####",
    "X": "#...# #...# .#.#. ..#.. .#.#. #...# #...#",
    "Y": "#...# #...# .#.#. ..#.. ..#.. ..#.. ..#..",
    "Z": "##### ....# ...#. ..#.. .#... #.... #####",
    "R": "####. #...# #...# ####. #.#.. #..#. #...#",
    "I": ".###. ..#.. ..#.. ..#.. ..#.. ..#.. .###.",
    "M": "#...# ##.## #.#.# #.#.# #...# #...# #...#",
    "p": "..... ..... ####. #...# ####. #.... #....",
    "n": "..... ..... #.##. ##..# #...# #...# #...#",
    "x": "..... ..... #...# .#.#. ..#.. .#.#. #...#",
    "y": "..... ..... #...# #...# .#### ....# .###.",
    "z": "..... ..... ##### ...#. ..#.. .#... #####",
}


def glyph_on(text, col, row):
    """Whether cell (col, row) of `text` (glyphs 5 wide, 1 apart, 7 high) is inked."""
    if row < 0 or row >= 7 or col < 0:
        return False
    k, c = divmod(col, 6)
    if k >= len(text) or c == 5:
        return False
    return FONT[text[k]].split()[row][c] == "#"


def text_width(text, scale):
    return (6 * len(text) - 1) * scale


def draw_text(img, x, y, text, scale=2, colour=(40, 40, 40)):
    """Writes `text` into img (rows of bytearray RGB) with its top-left at (x, y)."""
    h, w = len(img), len(img[0]) // 3
    for row in range(7 * scale):
        for col in range(text_width(text, scale)):
            if glyph_on(text, col // scale, row // scale) and 0 <= x + col < w and 0 <= y + row < h:
                img[y + row][3 * (x + col):3 * (x + col) + 3] = bytes(colour)


def draw_text_centred(img, cx, cy, text, scale=2, colour=(40, 40, 40)):
    draw_text(img, cx - text_width(text, scale) // 2, cy - 7 * scale // 2, text, scale, colour)


def srgb_to_linear(c):
    c /= 255
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


def linear_to_srgb8(v):
    v = min(max(v, 0.0), 1.0)
    v = 12.92 * v if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055
    return int(v * 255 + 0.5)


def to_picture(w, h, rows, background=(236, 236, 236)):
    """Tone-mapped RGB rows; pixels that show no direction (exactly 0) in the background grey."""
    out = []
    for y in range(h):
        r = rows[y]
        line = bytearray(3 * w)
        for x in range(w):
            v = r[3 * x:3 * x + 3]
            line[3 * x:3 * x + 3] = bytes(background) if v[0] == v[1] == v[2] == 0 else \
                bytes(linear_to_srgb8(c) for c in v)
        out.append(line)
    return out


def framed(w, h, img, left, top, right, bottom, colour=(255, 255, 255)):
    """img inside margins; returns (width, height, rows, x0, y0)."""
    W = w + left + right
    rows = [bytearray(bytes(colour) * W) for _ in range(top)]
    rows += [bytearray(bytes(colour) * left) + img[y] + bytearray(bytes(colour) * right) for y in range(h)]
    rows += [bytearray(bytes(colour) * W) for _ in range(bottom)]
    return W, len(rows), rows, left, top
