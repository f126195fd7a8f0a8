#!/usr/bin/python3
"""An independent reference for relray's Cryptomatte AOVs (docs/outputs.md, "Cryptomatte").

MurmurHash3_x86_32 written here from Austin Appleby's algorithm description (not the C
library relray links), the specification's uint32_to_float32 conversion, and a checker
that reads a relray EXR with OpenImageIO's Python binding.

  cryptomatte_reference.py hash NAME...      one line per name: hash, float id bits (hex)
  cryptomatte_reference.py check EXR SPP     checks the file; prints "ok" or the failures
"""
import json
import struct
import sys

M32 = 0xFFFFFFFF


def rotl(x, r):
    return ((x << r) | (x >> (32 - r))) & M32


def murmur3_32(data, seed=0):
    c1, c2 = 0xCC9E2D51, 0x1B873593
    h = seed & M32
    nblocks = len(data) // 4
    for i in range(nblocks):
        k = struct.unpack_from("<I", data, 4 * i)[0]
        k = rotl((k * c1) & M32, 15) * c2 & M32
        h = (rotl(h ^ k, 13) * 5 + 0xE6546B64) & M32
    tail = data[4 * nblocks:]
    k = 0
    for i, b in enumerate(tail):
        k |= b << (8 * i)
    if tail:
        h ^= rotl((k * c1) & M32, 15) * c2 & M32
    h ^= len(data)
    h ^= h >> 16
    h = h * 0x85EBCA6B & M32
    h ^= h >> 13
    h = h * 0xC2B2AE35 & M32
    return h ^ (h >> 16)


def id_bits(name):
    """The float id's bits: the hash, exponent 0 or 255 moved off by flipping bit 23."""
    h = murmur3_32(name.encode("utf-8"))
    if ((h >> 23) & 0xFF) in (0, 0xFF):
        h ^= 1 << 23
    return h


def bits_of(f):
    return struct.unpack("<I", struct.pack("<f", f))[0]


def check(path, spp):
    import OpenImageIO as oiio

    fails = []
    inp = oiio.ImageInput.open(path)
    if not inp:
        return ["cannot open " + path]
    spec = inp.spec()
    names = list(spec.channelnames)
    pixels = inp.read_image("float")
    w, h = spec.width, spec.height
    layers = {"CryptoObject": "object_id", "CryptoMaterial": "material_id"}
    per_pixel_sum = {}
    # relray:material_ids names each material_id value: "0: no hit; 1: a; 2: b".
    materials = [e.split(": ", 1)[1] for e in spec.getattribute("relray:material_ids").split("; ")[1:]]
    for layer, id_aov in layers.items():
        key = "%08x" % id_bits(layer)
        prefix = "cryptomatte/" + key[:7] + "/"
        if spec.getattribute(prefix + "name") != layer:
            fails.append(prefix + "name is %r" % spec.getattribute(prefix + "name"))
        if spec.getattribute(prefix + "hash") != "MurmurHash3_32":
            fails.append(prefix + "hash")
        if spec.getattribute(prefix + "conversion") != "uint32_to_float32":
            fails.append(prefix + "conversion")
        manifest = json.loads(spec.getattribute(prefix + "manifest"))
        for n, hx in manifest.items():
            if hx != "%08x" % id_bits(n):
                fails.append("%s manifest: %s -> %s, expected %08x" % (layer, n, hx, id_bits(n)))
        by_id = {int(hx, 16): n for n, hx in manifest.items()}
        ranks = []
        r = 0
        while "%s%02d.R" % (layer, r // 2) in names:
            ch = "%s%02d.%s" % (layer, r // 2, "RGBA"[2 * (r % 2)])
            ranks.append((names.index(ch), names.index(ch) + 1))
            r += 1
        if len(ranks) != 6:
            fails.append("%s: %d ranks, expected 6" % (layer, len(ranks)))
        for ch in range(len(names)):
            if names[ch].startswith(layer) and spec.channelformat(ch) != oiio.FLOAT:
                fails.append("%s is %s, not float" % (names[ch], spec.channelformat(ch)))
        idc = names.index(id_aov)
        for y in range(h):
            for x in range(w):
                px = pixels[y, x]
                cov = [float(px[c]) for _, c in ranks]
                ids = [bits_of(float(px[i])) for i, _ in ranks]
                total = sum(cov)
                per_pixel_sum.setdefault((x, y), []).append(total)
                if total > 1 + 1e-6:
                    fails.append("%s (%d, %d): coverage sums to %g" % (layer, x, y, total))
                if any(cov[i] < cov[i + 1] for i in range(len(cov) - 1)):
                    fails.append("%s (%d, %d): coverage not descending %s" % (layer, x, y, cov))
                for i, c in zip(ids, cov):
                    if c > 0 and i not in by_id:
                        fails.append("%s (%d, %d): id %08x not in the manifest" % (layer, x, y, i))
                    if c == 0 and i != 0:
                        fails.append("%s (%d, %d): id %08x with coverage 0" % (layer, x, y, i))
                    if abs(c * spp - round(c * spp)) > 1e-4:
                        fails.append("%s (%d, %d): coverage %g not a multiple of 1/spp" % (layer, x, y, c))
                # Interior pixels (the centre id AOV the same on the 3x3 neighbourhood): rank 0
                # is that object or material with coverage 1; all sky: no coverage.
                if 0 < x < w - 1 and 0 < y < h - 1:
                    around = {float(pixels[y + dy, x + dx][idc]) for dy in (-1, 0, 1) for dx in (-1, 0, 1)}
                    if around == {0.0} and total != 0.0:
                        fails.append("%s (%d, %d): sky with coverage %g" % (layer, x, y, total))
                    if len(around) == 1 and 0.0 not in around:
                        index = int(around.pop()) - 1
                        want = id_bits(OBJECT_NAMES[index] if layer == "CryptoObject" else materials[index])
                        if ids[0] != want or cov[0] != 1.0:
                            fails.append("(%d, %d): rank 0 %08x/%g, expected %08x/1" % (x, y, ids[0], cov[0], want))
    # Both layers rank the same samples: their coverages sum to the same hit fraction.
    for (x, y), s in per_pixel_sum.items():
        if abs(s[0] - s[1]) > 1e-6:
            fails.append("(%d, %d): object coverage %g, material %g" % (x, y, s[0], s[1]))
    return fails


# The object names of the e2e test's scene (tests/e2e/cryptomatte_test.cpp), in order.
OBJECT_NAMES = ["floor", "ball", "crate", "objects[3]", "m\u00e4dchen"]

if __name__ == "__main__":
    if sys.argv[1] == "hash":
        for n in sys.argv[2:]:
            print("%08x %08x" % (murmur3_32(n.encode("utf-8")), id_bits(n)))
    elif sys.argv[1] == "check":
        f = check(sys.argv[2], int(sys.argv[3]))
        print("ok" if not f else "\n".join(f[:20] + ["(%d failures)" % len(f)]))
