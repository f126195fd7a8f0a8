#!/usr/bin/env python3
"""Convergence report (docs/convergence.md): error against run time for a relray scene.

Renders SCENE at a ladder of spp (and spectral node counts) with the real CLI, measures the
wall time each render reports, and the actual error of each image against a reference:
a high-spp render with another seed, method `exact` and 1024 wavelength nodes. The error
is the one relray estimates (docs/outputs.md, "Error estimate"): the rms over pixels of the
luminance difference, over the reference's mean luminance. Beside it the CSV has relray's
own figures from the metadata: relray:relative_noise (Monte Carlo) and
relray:spectral_error_max (the largest per-term quadrature bound), and their combination
sqrt(noise^2 + spectral^2). It writes NAME.csv and NAME.png (matplotlib): log-log plots of
the relative RMS error against samples per pixel and against render time, actual and
estimated error per spectral node count, with a legend and the scene in the title.

Usage: tools/converge.py SCENE OUTDIR [--relray build/relray] [--resolution 160x90]
         [--spp 1,2,4,...] [--samples 16,128] [--ref-spp 1024] [--plot-only]
--plot-only redraws NAME.png from an existing OUTDIR/NAME.csv without rendering.
Needs oiiotool (OpenImageIO) for the image arithmetic and matplotlib for the plot (run it
with /usr/bin/python3, which has both).
"""
import argparse
import csv
import math
import os
import re
import subprocess
import sys

Y_WEIGHTS = "0.2126,0.7152,0.0722"


def run(cmd):
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def render(relray, scene, out, res, spp, seed, samples, method):
    w, h = res
    text = run([relray, "render", scene, "-o", out, "--reproducible", "--spp", str(spp), "--seed", str(seed),
                "--set", f"camera.resolution=[{w},{h}]", "--set", f"render.spectral.samples={samples}",
                "--set", f"render.spectral.method={method}"])
    return seconds_of(re.search(r"spp, ([^,]+),", text).group(1))


def seconds_of(text):
    """The render time of relray's summary line ("0.41 ms", "1.25 s", "2 min 3 s", "3 h 25 min")."""
    units = {"ms": 1e-3, "s": 1.0, "min": 60.0, "h": 3600.0}
    parts = text.split()
    return sum(float(v) * units[u] for v, u in zip(parts[::2], parts[1::2]))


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


def write_png(path, rows, title):
    """Log-log plots of the error: against samples per pixel and against render time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), dpi=100, sharey=True)
    styles = {}  # per node count: (actual colour, estimated colour)
    palette = [("black", "tab:red"), ("tab:blue", "tab:orange"), ("tab:green", "tab:purple")]
    dashes = ["-", "--", ":"]  # the node counts often coincide: a dashed line over a solid one
    for k, samples in enumerate(sorted({int(r[1]) for r in rows}, reverse=True)):
        styles[samples] = palette[k % len(palette)] + (dashes[k % len(dashes)], "full" if k == 0 else "none")
    for ax, col, xlabel in ((axes[0], 2, "samples per pixel"), (axes[1], 3, "render time (s)")):
        for samples, (c_act, c_est, dash, fill) in styles.items():
            rs = sorted((r for r in rows if int(r[1]) == samples), key=lambda r: float(r[col]))
            for idx, label, colour, marker in ((4, "actual", c_act, "o"), (7, "estimated", c_est, "s")):
                pts = [(float(r[col]), float(r[idx])) for r in rs]
                pts = [p for p in pts if p[0] > 0 and p[1] > 0 and math.isfinite(p[1])]  # drops NaN
                if pts:
                    x, y = zip(*pts)
                    ax.plot(x, y, marker=marker, color=colour, linewidth=1.2, markersize=5, linestyle=dash,
                            fillstyle=fill, label=f"{label}, render.spectral.samples {samples}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        if col == 2:  # the spp ladder itself as ticks
            spps = sorted({int(r[2]) for r in rows})
            ax.set_xticks(spps)
            ax.set_xticklabels([str(v) for v in spps])
            ax.minorticks_off()
        ax.set_xlabel(xlabel)
        ax.grid(True, which="major", color="0.8")
        ax.grid(True, which="minor", color="0.93")
    # 1-2-5 ticks: the errors span about one decade, which a log axis would label once.
    ys = [float(r[i]) for r in rows for i in (4, 7) if float(r[i]) > 0 and math.isfinite(float(r[i]))]
    ticks = [m * 10.0 ** e for e in range(math.floor(math.log10(min(ys))), math.ceil(math.log10(max(ys))) + 1)
             for m in (1, 2, 5) if min(ys) / 1.5 <= m * 10.0 ** e <= max(ys) * 1.5]
    axes[0].set_yticks(ticks)
    axes[0].set_yticklabels([f"{t:g}" for t in ticks])
    axes[0].set_ylabel("RMS error (relative to the mean luminance)")
    axes[0].legend(fontsize=8, loc="lower left")
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def title_of(name, scene, ref_spp):
    return (f"Convergence of {scene}\nactual error against a {ref_spp}-spp reference (exact, 1024 nodes); "
            f"estimated: relray's sqrt(noise² + spectral bound²)")


def read_csv(path):
    with open(path, newline="") as f:
        r = csv.reader(f)
        next(r)
        return [row for row in r]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scene")
    ap.add_argument("outdir")
    ap.add_argument("--relray", default="build/relray")
    ap.add_argument("--resolution", default="160x90")
    ap.add_argument("--spp", default="1,2,4,8,16,32,64")
    ap.add_argument("--samples", default="16,128")
    ap.add_argument("--ref-spp", type=int, default=1024)
    ap.add_argument("--plot-only", action="store_true",
                    help="only redraw OUTDIR/NAME.png from an existing OUTDIR/NAME.csv (no renders)")
    a = ap.parse_args()
    name = os.path.splitext(os.path.basename(a.scene))[0]
    if a.plot_only:
        csv_path = os.path.join(a.outdir, name + ".csv")
        write_png(os.path.join(a.outdir, name + ".png"), read_csv(csv_path), title_of(name, a.scene, a.ref_spp))
        print(f"redrew {os.path.join(a.outdir, name + '.png')} from {csv_path}")
        return 0
    res = tuple(int(v) for v in a.resolution.split("x"))
    os.makedirs(a.outdir, exist_ok=True)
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
    write_png(os.path.join(a.outdir, name + ".png"), rows, title_of(name, a.scene, a.ref_spp))
    print(f"reference: {a.ref_spp} spp, exact, 1024 nodes, {ref_s:.2f} s; wrote {csv_path} and the plot")


if __name__ == "__main__":
    sys.exit(main())
