#!/usr/bin/env python3
"""Writes scenes/reference/manifest.json: the analytic expectations of the reference
suite (docs/reference-suite.md), computed here in Python, independently of relray's C++
code, from the CIE 1931 table in data/ and the formulas of docs/physics.md:

- a Planck emitter seen with Doppler factor D has the spectrum D^-5 B(lambda/D, T) =
  B(lambda, T/D): the blackbody at T/D;
- a Rayleigh-Jeans spectrum becomes L(lambda)/D: its rest colour, 1/D as bright;
- lines at lambda_i with weights w_i become lines at D lambda_i with weights D^-4 w_i;
- a grey Lambert surface under a Planck light normalised to E lux, cos(theta) = 1, has
  Y = rho E / pi at rest and rho E / pi * I(T/D) / I(T) seen at D, I(T) = int ybar B(T);
- D = gamma (1 - beta d'.n) (physics.md section 2).

Integrals: composite Simpson with 8 pieces per nanometre over 360-830 nm, the CMFs
linearly interpolated between the 1 nm rows (what relray's quadrature converges to).
Usage: tools/reference-expectations.py  (from the repository root)."""
import json
import math
import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
H, C, K, KM = 6.62607015e-34, 299792458.0, 1.380649e-23, 683.0

rows = []
with open(os.path.join(ROOT, "data", "cie1931_2deg_xyz_1nm.csv")) as f:
    next(f)
    for line in f:
        if line.strip():
            rows.append([float(v) for v in line.split(",")])


def cmf(nm):
    u = nm - rows[0][0]
    if u < 0 or u > len(rows) - 1:
        return (0.0, 0.0, 0.0)
    i = min(int(u), len(rows) - 2)
    t = u - i
    a, b = rows[i], rows[i + 1]
    return tuple(a[k] + t * (b[k] - a[k]) for k in (1, 2, 3))


def xyz_of(L, sub=8):
    s = [0.0, 0.0, 0.0]
    for i in range(len(rows) - 1):
        for k in range(sub + 1):
            nm = rows[i][0] + k / sub
            w = 1 if k in (0, sub) else (4 if k % 2 else 2)
            c = cmf(nm)
            v = w * L(nm * 1e-9)
            for j in range(3):
                s[j] += v * c[j]
    return [KM * v * 1e-9 / (3 * sub) for v in s]


def planck(lam, T):
    return 2 * H * C * C / lam**5 / math.expm1(H * C / (lam * K * T))


def rj(lam, T):
    return 2 * C * K * T / lam**4


def chroma(xyz):
    s = sum(xyz)
    return xyz[0] / s, xyz[1] / s


def doppler(beta, mu):
    return (1 - beta * mu) / math.sqrt((1 - beta) * (1 + beta))


def checks(pixel, xyz, D, rel=2e-3, note=""):
    x, y = chroma(xyz)
    return [
        {"pixel": pixel, "quantity": "Y", "expected": xyz[1], "rel_tol": rel, "why": note},
        {"pixel": pixel, "quantity": "x", "expected": x, "abs_tol": 5e-4, "why": "chromaticity x of the same"},
        {"pixel": pixel, "quantity": "y", "expected": y, "abs_tol": 5e-4, "why": "chromaticity y of the same"},
        {"pixel": pixel, "quantity": "D", "expected": D, "rel_tol": 1e-6, "why": "D = gamma (1 - beta d'.n)"},
    ]


suite = []
centre = [16, 16]
for name, beta, mu in [("planck_sphere_rest", 0.0, 1.0), ("planck_sphere_beta0.9", 0.9, 1.0),
                       ("planck_sphere_behind_beta0.9", 0.9, -1.0)]:
    D = doppler(beta, mu)
    suite.append({"scene": name + ".json", "checks": checks(centre, xyz_of(lambda l: planck(l, 6000.0 / D)), D,
                                                           note="blackbody at T/D = 6000 K / %.9g" % D)})
D = doppler(0.99, 1.0)
suite.append({"scene": "rayleigh_jeans_sky_beta0.99.json",
              "checks": checks(centre, [v / D for v in xyz_of(lambda l: 1e-9 * rj(l, 1e4))], D,
                               note="Rayleigh-Jeans 10000 K x 1e-9 at rest, times 1/D")})
D = doppler(0.25, 1.0)
lines = [(435.0, 1.0), (545.0, 1.0), (700.0, 1.0)]
xyz = [KM * sum(w * D**-4 * cmf(D * nm)[j] for nm, w in lines) for j in range(3)]
suite.append({"scene": "line_emitter_beta0.25.json",
              "checks": checks(centre, xyz, D, rel=1e-4, note="lines at D x (435, 545, 700) nm, weights D^-4")})
D = doppler(0.6, 0.0)
ratio = xyz_of(lambda l: planck(l, 2800.0 / D))[1] / xyz_of(lambda l: planck(l, 2800.0))[1]
xyz = [v * 0.8 * 1000.0 / math.pi / xyz_of(lambda l: planck(l, 2800.0))[1] for v in xyz_of(lambda l: planck(l, 2800.0 / D))]
suite.append({"scene": "lambert_floor_planck_light_beta0.6.json",
              "checks": checks(centre, xyz, D, note="0.8 x 1000 lux / pi x I(2800 K / D) / I(2800 K) = %.9g" %
                               (0.8 * 1000 / math.pi * ratio))})
eq = []
for pixel in ([180, 90], [0, 90]):  # ahead and (half a pixel from) behind: D is stationary there
    lat = math.pi * (0.5 - (pixel[1] + 0.5) / 181)
    mu = math.cos(lat) * math.cos(2 * math.pi * ((pixel[0] + 0.5) / 361 - 0.5))
    D = doppler(0.9, mu)
    eq += checks(pixel, xyz_of(lambda l: planck(l, 6000.0 / D)), D, note="blackbody at T/D in direction d'.n = %.6g" % mu)
suite.append({"scene": "equirect_inside_planck_beta0.9.json", "checks": eq})

doc = {
    "format": "relray-reference-suite/1",
    "about": "Analytic expectations for the scenes of scenes/reference (docs/reference-suite.md), written by "
             "tools/reference-expectations.py. Render each with `relray render scenes/reference/<scene>`; "
             "pixel [i, j] counts from the top-left; Y in cd/m^2 and chromaticity x, y from the linear "
             "Rec.709 RGB (D65) of the EXR; D from its D channel.",
    "entries": suite,
}
with open(os.path.join(ROOT, "scenes", "reference", "manifest.json"), "w") as f:
    json.dump(doc, f, indent=2)
    f.write("\n")
print("wrote scenes/reference/manifest.json: %d scenes, %d checks" % (len(suite), sum(len(e["checks"]) for e in suite)))
