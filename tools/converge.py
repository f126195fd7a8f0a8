#!/usr/bin/env python3
"""Convergence report (docs/convergence.md): error against run time for a relray scene.

Renders SCENE at a ladder of spp (and spectral node counts) with the real CLI, measures the
wall time each render reports, and the actual error of each image against a reference:
a high-spp render with another seed, method `exact` and 1024 wavelength nodes. The error
is the one relray estimates (docs/outputs.md, "Error estimate"): the rms over pixels of the
luminance difference, over the reference's mean luminance. Beside it the CSV has relray's
own figures from the metadata: relray:relative_noise (Monte Carlo) and
relray:spectral_error_max (the largest per-term quadrature bound), and their combination
sqrt(noise^2 + spectral^2). It writes NAME.csv and a log-log plot NAME.png (x: seconds,
y: relative error; black dots and line: actual error, red: estimated; grey lines at every
decade).

Usage: tools/converge.py SCENE OUTDIR [--relray build/relray] [--resolution 160x90]
         [--spp 1,2,4,...] [--samples 16,128] [--ref-spp 1024]
Needs oiiotool (OpenImageIO) for the image arithmetic; the PNG is written by this script.
"""
import argparse
import csv
import math
import os
import re
import struct
import subprocess
import sys
import zlib

Y_WEIGHTS = "0.2126,0.7152,0.0722"


def run(cmd):
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def render(relray, scene, out, res, spp, seed, samples, method):
    w, h = res
    text = run([relray, "render", scene, "-o", out, "--reproducible", "--spp", str(spp), "--seed", str(seed),
                "--set", f"camera.resolution=[{w},{h}]", "--set", f"render.spectral.samples={samples}",
                "--set", f"render.spectral.method={method}"])
    m = re.search(r"spp, ([0-9.]+) s,", text)
    return float(m.group(1))


def attribute(path, name):
    text = run(["oiiotool", "--info", "-v", path])
    m = re.search(re.escape(name) + r": (-?[0-9.eE+-]+)", text)
    return float(m.group(1)) if m else float("nan")


def luminance(path, out):
    run(["oiiotool", path, "--ch", "R,G,B", "--chsum:weight=" + Y_WEIGHTS, "-o", out])


def relative_error(y_path, ref_y_path):
    diff = subprocess.run(["oiiotool", y_path, ref_y_path, "--diff"], capture_output=True, text=True).stdout
    rms = float(re.search(r"RMS error = ([0-9.eE+-]+)", diff).group(1))
    stats = run(["oiiotool", ref_y_path, "--printstats"])
    mean = float(re.search(r"Stats Avg: ([0-9.eE+-]+)", stats).group(1))
    return rms / mean


def write_png(path, series, width=640, height=420):
    """A log-log plot without text: each series is (points [(x, y)], (r, g, b))."""
    series = [([p for p in s if p[0] > 0 and p[1] > 0], c) for s, c in series]  # drops NaN too
    pts = [p for s, _ in series for p in s]
    lx = [math.log10(p[0]) for p in pts]
    ly = [math.log10(p[1]) for p in pts]
    x0, x1 = math.floor(min(lx)), math.ceil(max(lx))
    y0, y1 = math.floor(min(ly)), math.ceil(max(ly))
    if x1 == x0:
        x1 += 1
    if y1 == y0:
        y1 += 1
    m = 30
    img = [[(255, 255, 255)] * width for _ in range(height)]

    def to_px(x, y):
        px = m + (math.log10(x) - x0) / (x1 - x0) * (width - 2 * m)
        py = height - m - (math.log10(y) - y0) / (y1 - y0) * (height - 2 * m)
        return int(round(px)), int(round(py))

    def put(x, y, c):
        if 0 <= x < width and 0 <= y < height:
            img[y][x] = c

    for d in range(x0, x1 + 1):  # decade grid lines
        px, _ = to_px(10.0 ** d, 10.0 ** y0)
        for y in range(m, height - m + 1):
            put(px, y, (200, 200, 200))
    for d in range(y0, y1 + 1):
        _, py = to_px(10.0 ** x0, 10.0 ** d)
        for x in range(m, width - m + 1):
            put(x, py, (200, 200, 200))
    for pts_, c in series:
        pp = [to_px(x, y) for x, y in sorted(pts_) if x > 0 and y > 0]
        for (ax, ay), (bx, by) in zip(pp, pp[1:]):
            n = max(abs(bx - ax), abs(by - ay), 1)
            for i in range(n + 1):
                put(ax + (bx - ax) * i // n, ay + (by - ay) * i // n, c)
        for px, py in pp:
            for dx in range(-3, 4):
                for dy in range(-3, 4):
                    put(px + dx, py + dy, c)
    raw = b"".join(b"\x00" + bytes(v for p in row for v in p) for row in img)

    def chunk(t, data):
        return struct.pack(">I", len(data)) + t + data + struct.pack(">I", zlib.crc32(t + data) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)))
        f.write(chunk(b"IDAT", zlib.compress(raw, 9)))
        f.write(chunk(b"IEND", b""))
    return (x0, x1, y0, y1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scene")
    ap.add_argument("outdir")
    ap.add_argument("--relray", default="build/relray")
    ap.add_argument("--resolution", default="160x90")
    ap.add_argument("--spp", default="1,2,4,8,16,32,64")
    ap.add_argument("--samples", default="16,128")
    ap.add_argument("--ref-spp", type=int, default=1024)
    a = ap.parse_args()
    res = tuple(int(v) for v in a.resolution.split("x"))
    os.makedirs(a.outdir, exist_ok=True)
    name = os.path.splitext(os.path.basename(a.scene))[0]
    ref = os.path.join(a.outdir, name + "_ref.exr")
    ref_y = os.path.join(a.outdir, name + "_ref_y.exr")
    ref_s = render(a.relray, a.scene, ref, res, a.ref_spp, 9999, 1024, "exact")
    luminance(ref, ref_y)
    rows = []
    for samples in [int(v) for v in a.samples.split(",")]:
        for spp in [int(v) for v in a.spp.split(",")]:
            out = os.path.join(a.outdir, f"{name}_{samples}_{spp}.exr")
            y = os.path.join(a.outdir, f"{name}_{samples}_{spp}_y.exr")
            secs = render(a.relray, a.scene, out, res, spp, 1, samples, "auto")
            luminance(out, y)
            noise = attribute(out, "relray:relative_noise")
            spectral = attribute(out, "relray:spectral_error_max")
            # No Monte Carlo estimate at 1 spp (relray:relative_noise = -1): none combined.
            est = math.hypot(noise, spectral) if noise >= 0.0 else float("nan")
            err = relative_error(y, ref_y)
            rows.append([name, samples, spp, secs, err, noise, spectral, est])
            print(f"{name}: {samples} nodes, {spp} spp, {secs:.3f} s, actual {err:.4g}, estimated {est:.4g} "
                  f"(noise {noise:.4g}, spectral {spectral:.3g})", flush=True)
            os.remove(out)
            os.remove(y)
    csv_path = os.path.join(a.outdir, name + ".csv")
    with open(csv_path, "w", newline="") as f:
        wr = csv.writer(f)
        wr.writerow(["scene", "spectral_samples", "spp", "seconds", "actual_error", "relative_noise",
                     "spectral_error_max", "estimated_error"])
        wr.writerows(rows)
    series = []
    for samples in sorted({r[1] for r in rows}):
        rs = [r for r in rows if r[1] == samples]
        series.append(([(r[3], r[4]) for r in rs], (0, 0, 0) if samples == max(r[1] for r in rows) else (0, 0, 160)))
        series.append(([(r[3], r[7]) for r in rs], (200, 0, 0) if samples == max(r[1] for r in rows) else (230, 130, 0)))
    box = write_png(os.path.join(a.outdir, name + ".png"), series)
    print(f"reference: {a.ref_spp} spp, exact, 1024 nodes, {ref_s:.2f} s; plot decades x 1e{box[0]}..1e{box[1]} s, "
          f"y 1e{box[2]}..1e{box[3]}; wrote {csv_path}")


if __name__ == "__main__":
    sys.exit(main())
