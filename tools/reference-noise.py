#!/usr/bin/env python3
"""Completes scenes/reference/manifest.json for renderers that test themselves against
relray (docs/reference-suite.md), after tools/reference-expectations.py has written the
analytic values and each check's model tolerance (the quadrature's and the CMFs' error):

1. Tolerances from the noise: every scene is rendered by relray at its own spp with seeds
   1..40; each check's quantity has sample standard deviation s over them. The tolerance
   is model + 5 s (relative checks: 5 s / |expected|). With 40 seeds the true deviation is
   below 1.48 s with probability 0.999 (chi-square, 39 degrees of freedom), and 5 s >=
   3.38 true deviations, whose two-sided normal tail is 7e-4: a false-failure rate below
   1e-3 per check for a renderer whose noise at that spp is relray's (and whose estimate
   is unbiased). Then 40 other seeds (41..80) are rendered and checked: the manifest
   records their failures (0 expected) and the largest error over tolerance.
2. Expected images: each scene at 64 x its spp with the stderr and sample_stderr AOVs,
   --reproducible, in scenes/reference/expected/, with their sha256 (compare with
   `relray diff expected.exr yours.exr`, docs/diff.md).
3. Every scene exported as glTF 2.0 (`relray export`, docs/export.md) to
   scenes/reference/gltf/, with its sha256.

Pixels are read with OpenImageIO's Python binding. Idempotent: a second run starts from
the model tolerances again.
usage: tools/reference-noise.py [--relray build/relray] [--seeds 40]   (from the repository root)"""
import argparse
import hashlib
import json
import math
import os
import subprocess
import sys
import tempfile

import OpenImageIO as oiio

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REF = os.path.join(ROOT, "scenes", "reference")
M = [[0.4124564, 0.3575761, 0.1804375], [0.2126729, 0.7151522, 0.0721750], [0.0193339, 0.1191920, 0.9503041]]
K_SIGMA = 5.0

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--relray", default=os.path.join(ROOT, "build", "relray"))
ap.add_argument("--seeds", type=int, default=40)
args = ap.parse_args()
manifest_path = os.path.join(REF, "manifest.json")
manifest = json.load(open(manifest_path))
tmp = tempfile.mkdtemp(prefix="relray-reference-")


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("reference-noise: %s failed:\n%s%s" % (" ".join(cmd), r.stdout, r.stderr))


def quantities(exr, pixels):
    buf = oiio.ImageBuf(exr)
    names = list(buf.spec().channelnames)
    out = {}
    for (i, j) in pixels:
        v = buf.getpixel(i, j)
        rgb = [v[names.index(c)] for c in "RGB"]
        xyz = [sum(M[r][c] * rgb[c] for c in range(3)) for r in range(3)]
        s = sum(xyz)
        out[(i, j)] = {"Y": xyz[1], "x": xyz[0] / s if s else 0.0, "y": xyz[1] / s if s else 0.0,
                       "D": v[names.index("doppler.D")]}
    return out


def error(c, got):
    if "model_rel_tol" in c:
        return abs(got - c["expected"]) / abs(c["expected"])
    return abs(got - c["expected"])


def sha256(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


os.makedirs(os.path.join(REF, "expected"), exist_ok=True)
os.makedirs(os.path.join(REF, "gltf"), exist_ok=True)
total_fail = 0
for e in manifest["entries"]:
    scene = os.path.join(REF, e["scene"])
    name = e["scene"][:-len(".json")]
    spp = json.load(open(scene))["render"]["spp"]
    for c in e["checks"]:  # back to the model tolerance (idempotent)
        for kind in ("rel_tol", "abs_tol"):
            if "model_" + kind in c:
                c[kind] = c["model_" + kind]
            if kind in c:
                c["model_" + kind] = c[kind]
    pixels = sorted({tuple(c["pixel"]) for c in e["checks"]})

    def render_seeds(first, count):
        values = []
        for seed in range(first, first + count):
            exr = os.path.join(tmp, "%s_%d.exr" % (name, seed))
            run([args.relray, "render", scene, "-q", "--reproducible", "--seed", str(seed), "-o", exr])
            values.append(quantities(exr, pixels))
            os.remove(exr)
        return values

    train = render_seeds(1, args.seeds)
    for c in e["checks"]:
        vals = [v[tuple(c["pixel"])][c["quantity"]] for v in train]
        mean = sum(vals) / len(vals)
        sd = math.sqrt(sum((x - mean) ** 2 for x in vals) / (len(vals) - 1))
        rel = "model_rel_tol" in c
        c["noise_sd"] = sd / abs(c["expected"]) if rel else sd
        c["noise_seeds"] = "1-%d at %d spp" % (args.seeds, spp)
        c["rel_tol" if rel else "abs_tol"] = c["model_rel_tol" if rel else "model_abs_tol"] + K_SIGMA * c["noise_sd"]
    check = render_seeds(args.seeds + 1, args.seeds)
    fails, worst = 0, 0.0
    for c in e["checks"]:
        tol = c["rel_tol"] if "rel_tol" in c else c["abs_tol"]
        for v in check:
            err = error(c, v[tuple(c["pixel"])][c["quantity"]])
            fails += err > tol
            worst = max(worst, err / tol)
    e["validation"] = {"seeds": "%d-%d" % (args.seeds + 1, 2 * args.seeds), "failures": fails,
                       "largest_error_over_tolerance": round(worst, 4)}
    total_fail += fails

    expected = os.path.join(REF, "expected", name + ".exr")
    aovs = json.load(open(scene)).get("output", {}).get("aovs", []) + ["stderr", "sample_stderr"]
    run([args.relray, "render", scene, "-q", "--reproducible", "--spp", str(64 * spp), "--seed", "1000",
         "--set", "output.aovs=" + json.dumps(aovs), "-o", expected])
    e["expected_image"] = {"file": "expected/" + name + ".exr", "spp": 64 * spp, "seed": 1000,
                           "sha256": sha256(expected)}
    glb = os.path.join(REF, "gltf", name + ".glb")
    run([args.relray, "export", scene, "-o", glb])
    e["gltf"] = {"file": "gltf/" + name + ".glb", "sha256": sha256(glb)}
    print("%s: %d checks, %d failures over seeds %s, largest error / tolerance %.3f" %
          (e["scene"], len(e["checks"]), fails, e["validation"]["seeds"], worst))

manifest["about"] = (
    "Analytic expectations for the scenes of scenes/reference (docs/reference-suite.md), written by "
    "tools/reference-expectations.py, with tolerances from relray's noise, expected images and glTF exports "
    "from tools/reference-noise.py. Render each with `relray render scenes/reference/<scene>`; pixel [i, j] "
    "counts from the top-left; Y in cd/m^2 and chromaticity x, y from the linear Rec.709 RGB (D65) of the EXR; "
    "D from its doppler.D channel. rel_tol / abs_tol = model tolerance + 5 x noise_sd (the spread over 40 seeds "
    "at the scene's spp): a false-failure rate below 1e-3 per check.")
with open(manifest_path, "w") as f:
    json.dump(manifest, f, indent=2)
    f.write("\n")
print("wrote %s; %d failures over the validation seeds" % (manifest_path, total_fail))
sys.exit(1 if total_fail else 0)
