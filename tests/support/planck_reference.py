#!/usr/bin/python3
"""Independent oracle for Planck-lit grey surfaces (docs/physics.md sections 3, 4 and 6,
oracle 5), in mpmath at 30 significant digits: nothing here uses relray.

    planck_reference.py CIE_CSV T_K D RHO LUX

prints `X Y Z x y lnY`: the observed X Y Z (cd/m^2, 17 significant digits; they may lie
far beyond double's range, hence also the chromaticity x y and ln Y) of a grey Lambertian wall of
reflectance RHO facing a directional Planck light of temperature T_K normalised to LUX
lux, seen head-on by an observer whose Doppler factor is D (lambda_obs = D lambda_world),
with aberration, Doppler shift and searchlight all on:

    E(lambda)    = s B(lambda, T),  s = LUX / (K_m integral ybar(lambda) B(lambda, T) d lambda)
    L(lambda)    = RHO / pi E(lambda)                      (Lambert, the light normal to it)
    L'(lambda')  = D^-5 L(lambda' / D)                     (eq. 7, written out, not T/D)
    XYZ          = K_m integral cmf(lambda') L'(lambda') d lambda'

with the CIE table linear between its 1 nm rows and zero outside them. Each 1 nm interval
is integrated by mpmath's tanh-sinh quadrature (the cmf's line times the Planck factor), so
the result is the integral itself, not a node sum: its error is far below 1e-15. Planck's
law is written out from the CODATA constants; at 1 K the factor exp(-hc / (lambda k T))
is ~e^-17000, which mpmath's exponent range holds. K_m cancels between s and XYZ.

    planck_reference.py CIE_CSV T_K

prints ln X, ln Y, ln Z of the unit-scale blackbody itself, K_m integral cmf B d lambda with
K_m = 683 lm/W: the luminance a light's normalisation divides by.
"""
import sys

import mpmath as mp

mp.mp.dps = 30
H = mp.mpf("6.62607015e-34")
C = mp.mpf("299792458")
K = mp.mpf("1.380649e-23")


def planck(lam_m, t):
    return 2 * H * C**2 / lam_m**5 / mp.expm1(H * C / (lam_m * K * t))


def read_cie(path):
    rows = []
    with open(path) as f:
        next(f)
        for line in f:
            line = line.strip()
            if line:
                rows.append([mp.mpf(v) for v in line.split(",")])
    return rows


def integrate(rows, f):
    """integral over the table of (xbar, ybar, zbar)(lambda) f(lambda) d lambda, lambda in
    metres, each cmf linear between rows."""
    out = [mp.mpf(0)] * 3
    for a, b in zip(rows, rows[1:]):
        lo, hi = a[0] * mp.mpf("1e-9"), b[0] * mp.mpf("1e-9")
        width = hi - lo
        i0 = mp.quad(f, [lo, hi])
        i1 = mp.quad(lambda l: (l - lo) / width * f(l), [lo, hi])
        for c in range(3):
            out[c] += a[c + 1] * (i0 - i1) + b[c + 1] * i1
    return out


def main():
    if len(sys.argv) == 3:
        # planck_reference.py CIE_CSV T_K: ln X, ln Y, ln Z of K_m integral cmf B(lambda, T)
        # d lambda (cd/m^2 for a unit-scale blackbody; e^-17333 at 1 K).
        rows = read_cie(sys.argv[1])
        xyz = integrate(rows, lambda l: planck(l, mp.mpf(sys.argv[2])))
        print(" ".join(mp.nstr(mp.log(683 * v), 17, min_fixed=0, max_fixed=0) for v in xyz))
        return
    path, t, d, rho, lux = sys.argv[1], mp.mpf(sys.argv[2]), mp.mpf(sys.argv[3]), mp.mpf(sys.argv[4]), mp.mpf(
        sys.argv[5])
    rows = read_cie(path)
    # Only ybar matters for s; the observed spectrum needs all three.
    lum = integrate(rows, lambda l: planck(l, t))[1]
    seen = integrate(rows, lambda l: d**-5 * planck(l / d, t))
    xyz = [rho / mp.pi * lux * v / lum for v in seen]
    total = xyz[0] + xyz[1] + xyz[2]
    out = xyz + [xyz[0] / total, xyz[1] / total, mp.log(xyz[1])]
    print(" ".join(mp.nstr(v, 17, min_fixed=0, max_fixed=0) for v in out))


if __name__ == "__main__":
    main()
