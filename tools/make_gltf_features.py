#!/usr/bin/env python3
"""Writes scenes/assets/features/features.gltf: one glTF 2.0 file that uses each feature
relray reads beyond plain meshes (docs/scene-format.md, "gltf"), for scenes/gltf_features.json:

- a 5 x 5 grid of cubes placed by one node's EXT_mesh_gpu_instancing rows (translation,
  rotation about y, scale), their base colour from COLOR_0 (normalised unsigned bytes);
- an emissive sign: a base colour texture (checks) with an emissive texture (a glowing ring)
  on top, the emission added to the reflection;
- a floor tile texture repeated and rotated by KHR_texture_transform, on TEXCOORD_1;
- a KHR_lights_punctual directional light and a perspective camera named "view".

Everything is generated here (no input files); the textures are PNGs encoded with zlib.
Usage: tools/make_gltf_features.py [out.gltf]
"""
import base64
import json
import math
import struct
import sys
import zlib


def png(width, height, pixel):
    """An 8-bit RGB PNG; pixel(x, y) -> (r, g, b) in 0..255, row 0 at the top."""
    raw = b"".join(b"\0" + bytes(c for x in range(width) for c in pixel(x, y)) for y in range(height))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")


class Gltf:
    def __init__(self):
        self.bin = bytearray()
        self.j = {"asset": {"version": "2.0", "generator": "relray tools/make_gltf_features.py"},
                  "scene": 0, "scenes": [{"nodes": []}], "nodes": [], "meshes": [], "materials": [],
                  "accessors": [], "bufferViews": [], "images": [], "textures": [], "samplers": []}

    def accessor(self, fmt, values, kind, component, normalized=False):
        while len(self.bin) % 4:
            self.bin += b"\0"
        offset = len(self.bin)
        self.bin += struct.pack("<%d%s" % (len(values), fmt), *values)
        comps = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[kind]
        self.j["bufferViews"].append({"buffer": 0, "byteOffset": offset, "byteLength": len(self.bin) - offset})
        a = {"bufferView": len(self.j["bufferViews"]) - 1, "componentType": component,
             "count": len(values) // comps, "type": kind}
        if normalized:
            a["normalized"] = True
        if kind == "VEC3" and component == 5126:
            a["min"] = [min(values[k::3]) for k in range(3)]
            a["max"] = [max(values[k::3]) for k in range(3)]
        self.j["accessors"].append(a)
        return len(self.j["accessors"]) - 1

    def floats(self, values, kind):
        return self.accessor("f", values, kind, 5126)

    def image(self, data):
        self.j["images"].append({"uri": "data:image/png;base64," + base64.b64encode(data).decode(),
                                 "mimeType": "image/png"})
        self.j["textures"].append({"source": len(self.j["images"]) - 1, "sampler": 0})
        return len(self.j["textures"]) - 1

    def node(self, node, top=True):
        self.j["nodes"].append(node)
        if top:
            self.j["scenes"][0]["nodes"].append(len(self.j["nodes"]) - 1)
        return len(self.j["nodes"]) - 1

    def mesh(self, primitives):
        self.j["meshes"].append({"primitives": primitives})
        return len(self.j["meshes"]) - 1

    def write(self, path):
        self.j["buffers"] = [{"byteLength": len(self.bin),
                              "uri": "data:application/octet-stream;base64," + base64.b64encode(self.bin).decode()}]
        with open(path, "w") as f:
            json.dump(self.j, f, indent=1)
            f.write("\n")


def cube(g, colour):
    """A unit cube (24 vertices, flat normals) with one COLOR_0 per vertex."""
    pos, nrm, col, idx = [], [], [], []
    for axis in range(3):
        for sign in (-1, 1):
            n = [0, 0, 0]
            n[axis] = sign
            u, v = [(axis + 1) % 3, (axis + 2) % 3]
            base = len(pos) // 3
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = [0, 0, 0]
                p[axis], p[u], p[v] = 0.5 * sign, 0.5 * a, 0.5 * b
                pos += p
                nrm += n
                col += colour(p) + [255]
            idx += [base, base + 1, base + 2, base, base + 2, base + 3] if sign > 0 else \
                [base, base + 2, base + 1, base, base + 3, base + 2]
    return {"attributes": {"POSITION": g.floats(pos, "VEC3"), "NORMAL": g.floats(nrm, "VEC3"),
                           "COLOR_0": g.accessor("B", col, "VEC4", 5121, normalized=True)},
            "indices": g.accessor("H", idx, "SCALAR", 5123)}


def quad(g, w, h, uv1_scale=None):
    """A quad in the xy plane facing +z, w x h, centred; UV 0 over [0, 1], UV 1 scaled."""
    pos = [-w / 2, -h / 2, 0, w / 2, -h / 2, 0, w / 2, h / 2, 0, -w / 2, h / 2, 0]
    uv0 = [0, 1, 1, 1, 1, 0, 0, 0]
    attrs = {"POSITION": g.floats(pos, "VEC3"), "NORMAL": g.floats([0, 0, 1] * 4, "VEC3"),
             "TEXCOORD_0": g.floats(uv0, "VEC2")}
    if uv1_scale:
        attrs["TEXCOORD_1"] = g.floats([c * uv1_scale for c in uv0], "VEC2")
    return {"attributes": attrs, "indices": g.accessor("H", [0, 1, 2, 0, 2, 3], "SCALAR", 5123)}


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "scenes/assets/features/features.gltf"
    g = Gltf()
    g.j["samplers"].append({"wrapS": 10497, "wrapT": 10497})
    g.j["extensionsUsed"] = ["EXT_mesh_gpu_instancing", "KHR_texture_transform", "KHR_lights_punctual",
                             "KHR_materials_emissive_strength"]

    # Instanced cubes, coloured by COLOR_0 (their corners' positions as colours).
    g.j["materials"].append({"name": "cubes", "pbrMetallicRoughness": {"metallicFactor": 0}})
    cubes = g.mesh([dict(cube(g, lambda p: [int(255 * (0.35 + 0.65 * (c + 0.5))) for c in p]), material=0)])
    t, r, s = [], [], []
    for i in range(25):
        x, z = i % 5, i // 5
        t += [1.6 * (x - 2), 0.4 + 0.1 * x, 1.6 * (z - 2)]
        a = 0.25 * i
        r += [0, math.sin(a / 2), 0, math.cos(a / 2)]
        k = 0.55 + 0.04 * z
        s += [k, 0.6 + 0.05 * x, k]
    g.node({"name": "cubes", "mesh": cubes, "translation": [0, 0, 0], "extensions": {"EXT_mesh_gpu_instancing": {
        "attributes": {"TRANSLATION": g.floats(t, "VEC3"), "ROTATION": g.floats(r, "VEC4"),
                       "SCALE": g.floats(s, "VEC3")}}}})

    # The sign: checks reflected, a ring emitted on top.
    checks = g.image(png(64, 64, lambda x, y: (220, 200, 60) if (x // 8 + y // 8) % 2 else (40, 60, 160)))
    ring = g.image(png(64, 64, lambda x, y: (255, 90, 30) if 18 < math.hypot(x - 31.5, y - 31.5) < 26 else (0, 0, 0)))
    g.j["materials"].append({"name": "sign", "pbrMetallicRoughness": {"baseColorTexture": {"index": checks},
                                                                    "metallicFactor": 0},
                             "emissiveTexture": {"index": ring}, "emissiveFactor": [1, 1, 1],
                             "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 2}}})
    sign = g.mesh([dict(quad(g, 3, 3), material=1)])
    g.node({"name": "sign", "mesh": sign, "translation": [0, 2.2, -5]})

    # The floor: a tile texture on TEXCOORD_1, repeated 6 times and turned 30 degrees.
    tile = g.image(png(32, 32, lambda x, y: (200, 200, 200) if x < 29 and y < 29 else (90, 70, 60)))
    g.j["materials"].append({"name": "floor", "pbrMetallicRoughness": {"metallicFactor": 0, "baseColorTexture": {
        "index": tile, "texCoord": 1,
        "extensions": {"KHR_texture_transform": {"rotation": math.radians(30), "scale": [1, 1]}}}}})
    floor = g.mesh([dict(quad(g, 12, 12, uv1_scale=6), material=2)])
    g.node({"name": "floor", "mesh": floor, "rotation": [-math.sin(math.pi / 4), 0, 0, math.cos(math.pi / 4)]})

    # The light (from the upper left, behind the camera) and the camera.
    g.j["extensions"] = {"KHR_lights_punctual": {"lights": [
        {"name": "sun", "type": "directional", "color": [1.0, 0.95, 0.85], "intensity": 20000}]}}
    def look(pitch, yaw):  # a node rotation: yaw about y, then pitch about x
        cy, sy, cp, sp = math.cos(yaw / 2), math.sin(yaw / 2), math.cos(pitch / 2), math.sin(pitch / 2)
        return [cy * sp, sy * cp, -sy * sp, cy * cp]
    g.node({"name": "sun", "rotation": look(math.radians(-50), math.radians(-35)),
            "extensions": {"KHR_lights_punctual": {"light": 0}}})
    g.j["cameras"] = [{"type": "perspective", "perspective": {"yfov": math.radians(50), "znear": 0.05,
                                                              "aspectRatio": 16 / 9}}]
    g.node({"name": "view", "camera": 0, "translation": [0, 3.2, 8.5], "rotation": look(math.radians(-16), 0)})
    g.write(out)


if __name__ == "__main__":
    main()
