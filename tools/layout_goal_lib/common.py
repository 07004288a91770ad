"""The check's constants, OpenEXR files and luminance."""
import os

import numpy as np
import OpenEXR

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SIDE = 512
SS = 4
SS_HOT = 32  # subsamples per side where the map is hot (see supersample)
NORMALS = 4096
LAYOUTS = ["angular", "mirrorball", "equal-area", "hcross", "vcross", "cube", "faces"]
LIMIT = {"mirrorball": 1.0}
DEFAULT_LIMIT = 0.6


# ----------------------------------------------------------------------------- image I/O
def read_exr(path):
    f = OpenEXR.File(path)
    ch = f.parts[0].channels
    if "RGB" in ch:
        img = ch["RGB"].pixels
    else:
        img = np.stack([ch[c].pixels for c in ("R", "G", "B")], axis=-1)
    return np.ascontiguousarray(img, dtype=np.float32)


def write_exr(path, img, envmap_cube=False):
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    if envmap_cube:
        header["envmap"] = OpenEXR.ENVMAP_CUBE
    img = np.ascontiguousarray(img, dtype=np.float32)
    OpenEXR.File(header, {"RGB": img}).write(path)


def luminance(rgb):
    return 0.2126 * rgb[..., 0] + 0.7152 * rgb[..., 1] + 0.0722 * rgb[..., 2]
