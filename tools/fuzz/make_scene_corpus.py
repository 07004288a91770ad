#!/usr/bin/env python3
"""Writes the seed corpus of tools/fuzz/fuzz_scene.cpp: small valid scenes of every kind it loads.

Each seed is: one byte for the format (0 OBJ, 1 glTF, 2 GLB), the scene file, and optionally
"\\n=SIDE=\\n" followed by the file the scene refers to (side.mtl or side.bin).
Run once; the seeds are committed:  python3 tools/fuzz/make_scene_corpus.py tools/fuzz/scene_corpus
"""
import base64, json, os, struct, sys

SIDE = b"\n=SIDE=\n"


def seed(kind, main, side=None):
    return bytes([kind]) + main + (SIDE + side if side is not None else b"")


def geometry():
    pos = struct.pack("<12f", 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 1)
    nrm = struct.pack("<12f", 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0.6, 0.8)
    idx = struct.pack("<6H", 0, 1, 2, 0, 2, 3) + b"\0\0\0\0"
    return pos + nrm + idx  # 48 + 48 + 16 bytes


def gltf(uri, strip=False, glb=False):
    buf = {"byteLength": 112}
    if uri is not None:
        buf["uri"] = uri
    doc = {
        "asset": {"version": "2.0"}, "scene": 0,
        "scenes": [{"nodes": [0, 3]}],
        "nodes": [{"children": [1, 2], "translation": [1, 2, 3]},
                  {"mesh": 0, "rotation": [0, 0.7071, 0, 0.7071], "scale": [2, 2, 2]},
                  {"mesh": 1, "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 0, 0, 1]},
                  {"mesh": 0, "extras": {"a": [1, [2, [3]]]}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "material": 0}]},
                   {"primitives": [{"attributes": {"POSITION": 0}, "mode": 5 if strip else 6}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.6, 1], "roughnessFactor": 0.3,
                                                "metallicFactor": 1},
                       "extensions": {"KHR_materials_specular": {"specularFactor": 0.5}}}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
                      {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3", "byteOffset": 0},
                      {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48, "byteStride": 12},
                        {"buffer": 0, "byteOffset": 48, "byteLength": 48},
                        {"buffer": 0, "byteOffset": 96, "byteLength": 12}],
        "buffers": [buf],
        "images": [{"uri": "side.mtl"}],
    }
    return json.dumps(doc).encode()


def glb(doc, bin_chunk):
    doc += b" " * (-len(doc) % 4)
    out = struct.pack("<II", len(doc), 0x4E4F534A) + doc
    if bin_chunk is not None:
        bin_chunk += b"\0" * (-len(bin_chunk) % 4)
        out += struct.pack("<II", len(bin_chunk), 0x004E4942) + bin_chunk
    return b"glTF" + struct.pack("<II", 2, 12 + len(out)) + out


def main(out):
    os.makedirs(out, exist_ok=True)
    mtl = b"newmtl red\nKd 1 0 0\nPr 0.25\nPm 0\nillum 2\nnewmtl flat\nKd 0.5 0.5 0.5\nKs 0 0 0\nillum 1\n"
    obj = (b"mtllib side.mtl\no thing\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 1.5 0\nvn 0 0 1\nvt 0 0\n"
           b"usemtl red\nf 1/1/1 2/1/1 3/1/1\nf 1//1 3//1 4//1\ng quad\nusemtl flat\nf 1 2 3 4\n"
           b"f 1 2 3 5 4\nf -5 -4 -3\nl 1 2\np 3\ns 1\n")
    data = geometry()
    seeds = {
        "obj_mtl": seed(0, obj, mtl),
        "obj_plain": seed(0, b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
        "obj_polygon": seed(0, b"v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 2 0\nv -1 1 0\nf 1 2 3 4 5 6\n"),
        # tinyobjloader's skin weights: a joint id past int's range was undefined behaviour in
        # the library (obj_io.cpp blanks vw lines); the fuzzer's find, kept as a seed.
        "obj_skin_weights": seed(0, b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvw 0 18446744073709551615 0.5 1e300 0.5\nf 1 2 3\n"),
        "gltf_external": seed(1, gltf("side.bin"), data),
        "gltf_strip": seed(1, gltf("side.bin", strip=True), data),
        "gltf_data_uri": seed(1, gltf("data:application/octet-stream;base64," + base64.b64encode(data).decode())),
        "glb_embedded": seed(2, glb(gltf(None, glb=True), data)),
        "glb_external": seed(2, glb(gltf("side.bin", glb=True), None), data),
    }
    for name, b in seeds.items():
        with open(os.path.join(out, name), "wb") as f:
            f.write(b)


if __name__ == "__main__":
    main(sys.argv[1])
