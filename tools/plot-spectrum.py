#!/usr/bin/python3
"""Draws the CSV of `relray spectrum SPEC [--doppler D] -o NAME.csv` (docs/spectrum.md).

Usage: /usr/bin/python3 tools/plot-spectrum.py NAME.csv OUT.png

Axes: wavelength in nm (300-900, as in the CSV) against the spectral radiance (or the
reflectance), each curve normalised to its own maximum there; legend: the world (rest)
spectrum and the one observed at D; title: the spectrum as relray describes it. A line
spectrum is drawn as stems at its lines. Needs matplotlib (drawn with the Agg backend, no
display needed).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        head = f.readline()
        if not head.startswith("# relray spectrum: "):
            raise SystemExit(f"{path}: not a relray spectrum CSV (expected '# relray spectrum: ...' first)")
        kind, quantity, doppler, describe = head[len("# relray spectrum: "):].rstrip("\n").split("; ", 3)
        rows = list(csv.DictReader(f))
    d = None if doppler == "D none" else float(doppler.split(" ", 1)[1])
    return kind, quantity, d, describe, rows


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    kind, quantity, d, describe, rows = read(argv[1])
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=100)
    series = [("world", "world (at rest)", "tab:blue")]
    if d is not None:
        series.append(("observed", f"observed at D = {d:.6g}", "tab:red"))
    for col, label, colour in series:
        pts = [(float(r["wavelength_nm"]), float(r[col])) for r in rows if r.get(col, "") != ""]
        pts = [p for p in pts if 300.0 <= p[0] <= 900.0]
        if not pts:
            continue
        x, y = zip(*pts)
        if kind == "lines":
            ax.vlines(x, 0.0, y, colors=colour, label=label, linewidth=2)
        else:
            ax.plot(x, y, color=colour, label=label, linewidth=1.5)
    ax.set_xlim(300, 900)
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("wavelength (nm)")
    what = "reflectance" if quantity == "reflectance" else "spectral radiance"
    ax.set_ylabel(f"{what} (normalised to its maximum)")
    ax.set_title(describe if d is None else f"{describe}, at rest and at D = {d:.6g}", fontsize=10)
    ax.grid(True, color="0.88")
    ax.legend(loc="best")
    fig.tight_layout()
    fig.savefig(argv[2])
    print(f"wrote {argv[2]}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
