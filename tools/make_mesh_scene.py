#!/usr/bin/env python3
"""Writes a relray scene with one inline triangle mesh of about N triangles, for load-time
and memory measurements of the "mesh" object (docs/scene-format.md, "mesh"; issue 10).

    python3 tools/make_mesh_scene.py OUT.json [--triangles 1000000] [--digits 7]

The scene is scenes/default.json plus a wavy sheet of nx x ny quads (nx = 2 ny, 2 nx ny
triangles: 1000 x 500 quads for the default 1,000,000) standing where the camera looks, the
same sheet as bench/speed_bench.cpp builds in C++. Vertices are written as decimal text with
--digits significant digits, one [x, y, z] per line, as a hand-written or exported file
would have them. Only the standard library is used."""
import argparse
import json
import math
import os
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out")
    ap.add_argument("--triangles", type=int, default=1000000)
    ap.add_argument("--digits", type=int, default=7)
    a = ap.parse_args()
    ny = max(1, round(math.sqrt(a.triangles / 4)))
    nx = 2 * ny
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "..", "scenes", "default.json")) as f:
        scene = json.load(f)
    scene["output"]["exr"] = "mesh_scene.exr"
    scene["objects"].append({"type": "mesh", "name": "sheet", "material": "white",
                             "vertices": "@V", "triangles": "@T"})
    head, tail = json.dumps(scene, indent=2).split('"@V"')
    mid, tail = tail.split('"@T"')
    fmt = "%%.%dg" % a.digits
    out = open(a.out, "w")
    out.write(head + "[\n")
    for j in range(ny + 1):
        y = 6.0 * j / ny
        line = []
        for i in range(nx + 1):
            x = -12.0 + 24.0 * i / nx
            z = 12.0 + 0.3 * math.sin(3.0 * x) * math.cos(2.0 * y)
            line.append("[%s, %s, %s]" % (fmt % x, fmt % y, fmt % z))
        out.write(",\n".join(line) + (",\n" if j < ny else "\n"))
    out.write("]" + mid + "[\n")
    for j in range(ny):
        line = []
        for i in range(nx):
            p = j * (nx + 1) + i
            q, r = p + nx + 1, p + 1
            line.append("[%d, %d, %d], [%d, %d, %d]" % (p, r, r + nx + 1, p, r + nx + 1, q))
        out.write(",\n".join(line) + (",\n" if j < ny - 1 else "\n"))
    out.write("]" + tail)
    out.close()
    print("%s: %d vertices, %d triangles" % (a.out, (nx + 1) * (ny + 1), 2 * nx * ny), file=sys.stderr)


if __name__ == "__main__":
    main()
