// Issue 25, item 3: the quadrature error bound of spectra that are not smooth (tables with
// jumps at their ends under zero extrapolation, piecewise data with kinks) must hold. The
// actual error is measured against a brute-force integral of our own (midpoint rule in
// 1e-4 nm steps over 360-830 nm, the CMF table linearly interpolated, the table linearly
// interpolated by our own code) over a sweep of D, at 128, 1024 and 4096 nodes.
#include "relray/spectral/observed.h"
#include "relray/spectral/quadrature_error.h"
#include "relray/spectral/tabulated.h"
#include "support/spectral_fixtures.h"
#include "support/spectral_oracle.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <gtest/gtest.h>
#include <sstream>
#include <utility>
#include <vector>

namespace {

using namespace relray::spectral;
namespace o = relray_test::spectral;

// A table as our own piecewise-linear function (nm), zero outside it (zero extrapolation).
struct Table {
  std::vector<double> nm, v;
  bool clamp = false; // the end values beyond the table (kinks at the ends) instead of 0 (jumps)
  double at(double l) const {
    if (l < nm.front()) return clamp ? v.front() : 0.0;
    if (l > nm.back()) return clamp ? v.back() : 0.0;
    const std::size_t i =
        std::min(nm.size() - 2, std::size_t(std::upper_bound(nm.begin(), nm.end(), l) - nm.begin()) - 1);
    const double f = (l - nm[i]) / (nm[i + 1] - nm[i]);
    return v[i] + f * (v[i + 1] - v[i]);
  }
};

Table d65_table() {
  Table t;
  std::ifstream in(RELRAY_SOURCE_DIR "/data/cie_d65_5nm.csv");
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream s(line);
    double a, b;
    if (s >> a >> b) {
      t.nm.push_back(a);
      t.v.push_back(b);
    }
  }
  return t;
}

// XYZ (with K_m) of D^-5 T(lambda' / D) by the midpoint rule, 1e-4 nm steps.
glm::dvec3 brute(const Table& t, double D) {
  const auto& c = o::CieTable::get();
  glm::dvec3 s(0.0);
  const double step = 1e-4;
  for (double l = 360.0 + 0.5 * step; l < 830.0; l += step) {
    const double L = t.at(l / D);
    if (L == 0.0) continue;
    const auto cmf = c.at_nm(l);
    s += glm::dvec3(double(cmf[0]), double(cmf[1]), double(cmf[2])) * L;
  }
  return s * (step * 1e-9 * 683.0 * std::pow(D, -5.0));
}

void check(const Table& t, const std::string& name) {
  std::vector<double> lm;
  for (double nm : t.nm)
    lm.push_back(nm * 1e-9);
  const TabulatedSpectrum s(lm, t.v, t.clamp ? Extrapolation::Clamp : Extrapolation::Zero, name);
  const auto fx = o::fx(true, true);
  double worst = 0.0;
  std::vector<std::pair<SpectralQuadrature, SpectralQuadrature>> rules;
  for (int n : {128, 1024, 4096})
    rules.emplace_back(SpectralQuadrature(o::cmf(), n), SpectralQuadrature(o::cmf(), (n + 1) / 2));
  for (double D = 0.5; D <= 2.0; D *= 1.037) {
    const glm::dvec3 ref = brute(t, D); // once per D: it does not depend on the node count
    const double scale = std::max({ref.x, ref.y, ref.z});
    if (!(scale > 0.0)) continue;
    for (const auto& [q, half] : rules) {
      const glm::dvec3 got = observed_xyz(s, D, fx, q);
      const double actual =
          std::max({std::abs(got.x - ref.x), std::abs(got.y - ref.y), std::abs(got.z - ref.z)}) / scale;
      const QuadratureError b = quadrature_error(s, q, half, {D}, fx);
      // The brute force is good to ~1e-7 (its step against the jumps).
      EXPECT_GE(b.relative + 2e-7, actual) << name << ": " << q.size() << " nodes, D = " << D;
      worst = std::max(worst, actual / std::max(b.relative, 1e-12));
    }
  }
  std::printf("%s: largest actual / stated error %.3f\n", name.c_str(), worst);
}

TEST(JumpBound, ABoxTableWithZeroExtrapolationIsBoundedAtEveryD) {
  check({{450.0, 460.0, 600.0, 610.0}, {1.0, 1.0, 1.0, 1.0}}, "box 450-610 nm (jumps at both ends)");
}

TEST(JumpBound, D65WithZeroExtrapolationIsBoundedAtEveryD) {
  check(d65_table(), "CIE D65, zero beyond 300-780 nm");
}

TEST(JumpBound, D65WithClampExtrapolationIsBoundedAtEveryD) {
  Table t = d65_table();
  t.clamp = true; // kinks only: at every 5 nm row and at the ends
  check(t, "CIE D65, clamped beyond 300-780 nm");
}

TEST(JumpBound, PiecewiseDataWithKinksIsBoundedAtEveryD) {
  check({{380.0, 480.0, 520.0, 560.0, 700.0}, {0.2, 1.0, 0.1, 0.9, 0.3}},
        "kinked table, jumps at 380 and 700 nm");
}

} // namespace
