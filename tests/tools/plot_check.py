"""The plot scripts end to end (ctest PlotScripts.*): `relray spectrum -o NAME.csv` drawn by
tools/plot-spectrum.py, and tools/converge.py --plot-only on a small CSV; each PNG must be
written, read back as an image of the figure's size and hold more than the background.

Usage: /usr/bin/python3 plot_check.py RELRAY SOURCE_DIR WORK_DIR (exit 77: no matplotlib)
"""
import os
import shutil
import subprocess
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.image
except ImportError:
    print("no matplotlib for", sys.executable)
    sys.exit(77)


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"{cmd} failed ({r.returncode}): {r.stdout}{r.stderr}")
    return r.stdout


def check_png(path, width, height):
    with open(path, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    img = matplotlib.image.imread(path)
    # matplotlib rounds the figure size in inches times dpi down at times (4.6 x 100 = 459).
    assert abs(img.shape[1] - width) <= 1 and abs(img.shape[0] - height) <= 1, f"{path}: {img.shape}, expected {width}x{height}"
    colours = {tuple(round(float(v), 2) for v in px[:3]) for px in img.reshape(-1, img.shape[2])[::37]}
    assert len(colours) > 20, f"{path}: {len(colours)} colours: nothing drawn"


def main(relray, source, work):
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    plot = os.path.join(source, "tools", "plot-spectrum.py")
    for name, spec in (("planck", '{"planck": {"temperature_K": 5800}}'),
                       ("lines", '{"lines_nm": [[450, 1], [600, 0.5]]}')):
        csv_path = os.path.join(work, name + ".csv")
        out = run([relray, "spectrum", spec, "--doppler", "1.2", "-o", csv_path])
        assert f"plot data: {csv_path}" in out, out
        with open(csv_path) as f:
            head, columns = f.readline(), f.readline()
        assert head.startswith("# relray spectrum: "), head
        assert columns == "wavelength_nm,world,observed\n", columns
        png = os.path.join(work, name + ".png")
        out = run([sys.executable, plot, csv_path, png])
        assert f"wrote {png}" in out, out
        check_png(png, 800, 450)
    conv = os.path.join(work, "conv")
    os.makedirs(conv)
    with open(os.path.join(conv, "tiny.csv"), "w") as f:
        f.write("scene,spectral_samples,spp,seconds,actual_error,relative_noise,spectral_error_max,estimated_error\n")
        for samples in (16, 128):
            for spp, err in ((1, 0.4), (2, 0.25), (4, 0.17)):
                est = "nan" if spp == 1 else str(1.5 * err)
                f.write(f"tiny,{samples},{spp},{0.01 * spp},{err},{1.5 * err},0.0006,{est}\n")
    run([sys.executable, os.path.join(source, "tools", "converge.py"), "tiny.json", conv, "--plot-only"])
    check_png(os.path.join(conv, "tiny.png"), 1100, 460)
    print("plot scripts: 3 PNGs written and read back")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
