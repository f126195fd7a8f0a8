#!/usr/bin/env python3
"""Writes data/filmic_curve.spi1d, the S-curve of the "filmic" view in data/config.ocio.

The view first applies a log2 shaper to scene-linear x (per channel):
    s = (log2(x / 0.18) + 10) / 16.5,   clamped to [0, 1],
so s spans 10 stops below to 6.5 stops above mid grey 0.18. This LUT maps s to
display-linear y with the curve
    y(x) = A x^n / (x^n + k),   n = 1.2,
with A and k chosen so that y(0.18) = 0.18 (mid grey as in the standard view) and
y(0.18 * 2^6.5) = 1 (display white 6.5 stops above grey). In log x it is a logistic
function: a toe below grey, slope ~1 at grey, a shoulder above. The config then applies
the sRGB encoding. Run from the repository root: python3 tools/make_filmic_lut.py
"""
import math

N_EXP = 1.2
GREY = 0.18
STOPS_BELOW, STOPS_ABOVE = 10.0, 6.5
LENGTH = 4096


def params():
    w = GREY * 2.0 ** STOPS_ABOVE
    k = (1.0 - GREY) / (GREY ** (1.0 - N_EXP) - w ** (-N_EXP))
    a = (w ** N_EXP + k) / w ** N_EXP
    return a, k


def curve(x):
    a, k = params()
    xn = x ** N_EXP
    return a * xn / (xn + k)


def main():
    span = STOPS_BELOW + STOPS_ABOVE
    lines = ["Version 1", "From 0.0 1.0", "Length %d" % LENGTH, "Components 1", "{"]
    for i in range(LENGTH):
        s = i / (LENGTH - 1)
        x = GREY * 2.0 ** (s * span - STOPS_BELOW)
        y = 1.0 if i == LENGTH - 1 else curve(x)
        lines.append("    %.9f" % y)
    lines.append("}")
    with open("data/filmic_curve.spi1d", "w") as f:
        f.write("\n".join(lines) + "\n")
    a, k = params()
    print("A = %.9f, k = %.9f, y(0.18) = %.9f" % (a, k, curve(GREY)))


if __name__ == "__main__":
    main()
