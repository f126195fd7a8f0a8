// RgbToSpectrumTable::lookup (spectral/rgb_upsampling.h) is the trilinear interpolation of
// the table's cells, written here from the table's definition: the largest component picks
// the block, the z grid smoothstep(smoothstep(k / 31)) is searched with std::upper_bound,
// the cells are read through the public cell() accessor, and the sum over t is turned into
// nm by expanding a ((l - 360) / 470)^2 + b (l - 360) / 470 + c. Colours whose largest
// component lies exactly on, just above and just below every z grid value check the cell
// search where it can go wrong.
#include "relray/spectral/rgb_upsampling.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <random>

namespace {

using namespace relray::spectral;
constexpr int R = RgbToSpectrumTable::kResolution;

double smoothstep(double x) { return x * x * (3.0 - 2.0 * x); }

std::array<double, R> z_grid() {
  std::array<double, R> z{};
  for (int k = 0; k < R; ++k)
    z[std::size_t(k)] = smoothstep(smoothstep(double(k) / (R - 1)));
  return z;
}

// The polynomial in nm of the trilinear interpolation at rgb (in [0, 1]^3, not grey).
SigmoidPolynomial reference_lookup(const RgbToSpectrumTable& table, glm::dvec3 rgb) {
  const std::array<double, R> zg = z_grid();
  const int block = rgb.x >= rgb.y && rgb.x >= rgb.z ? 0 : rgb.y >= rgb.z ? 1 : 2;
  const double z = rgb[block];
  const double x = rgb[(block + 1) % 3] / z * (R - 1), y = rgb[(block + 2) % 3] / z * (R - 1);
  const int xi = std::min(int(std::floor(x)), R - 2), yi = std::min(int(std::floor(y)), R - 2);
  const int zi = std::min(int(std::upper_bound(zg.begin(), zg.end(), z) - zg.begin()) - 1, R - 2);
  const double fx = x - xi, fy = y - yi,
               fz = (z - zg[std::size_t(zi)]) / (zg[std::size_t(zi) + 1] - zg[std::size_t(zi)]);
  std::array<double, 3> c{0.0, 0.0, 0.0};
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) {
        const double w = (dz ? fz : 1 - fz) * (dy ? fy : 1 - fy) * (dx ? fx : 1 - fx);
        const std::array<double, 3>& cell = table.cell(block, zi + dz, yi + dy, xi + dx);
        for (int k = 0; k < 3; ++k)
          c[std::size_t(k)] += w * cell[std::size_t(k)];
      }
  // x(t) = a t^2 + b t + c with t = (l - 360) / 470, expanded in l.
  const double a = c[0] / (470.0 * 470.0), b = c[1] / 470.0;
  return {a, b - 720.0 * a, a * 360.0 * 360.0 - 360.0 * b + c[2]};
}

// The sigmoid's argument at a few visible wavelengths, which is what a render uses: the
// polynomials agree to rounding of the coefficients' size there. (The reference takes the
// same operations in the same order, so they agree bit for bit unless the cell search
// differs: counted in `exact` and printed.)
int exact = 0, compared = 0;
void expect_same(const SigmoidPolynomial& got, const SigmoidPolynomial& want, const glm::dvec3& rgb) {
  ++compared;
  if (got.c0 == want.c0 && got.c1 == want.c1 && got.c2 == want.c2) ++exact;
  for (const double nm : {380.0, 450.0, 550.0, 650.0, 780.0}) {
    const double g = (got.c0 * nm + got.c1) * nm + got.c2, w = (want.c0 * nm + want.c1) * nm + want.c2;
    const double scale = std::abs(want.c0) * nm * nm + std::abs(want.c1) * nm + std::abs(want.c2);
    ASSERT_NEAR(g, w, 1e-12 * std::max(scale, 1.0)) << rgb.x << "," << rgb.y << "," << rgb.z << " at " << nm;
  }
}

TEST(RgbTableLookup, IsTheTrilinearInterpolationOfTheCells) {
  const RgbToSpectrumTable& table = RgbToSpectrumTable::shared();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 3000; ++i) {
    const glm::dvec3 rgb(u(rng), u(rng), u(rng));
    expect_same(table.lookup(rgb), reference_lookup(table, rgb), rgb);
  }
}

TEST(RgbTableLookup, FindsTheCellOnAndBesideEveryZGridValue) {
  const RgbToSpectrumTable& table = RgbToSpectrumTable::shared();
  const std::array<double, R> zg = z_grid();
  for (int k = 1; k < R; ++k)
    for (const double z : {zg[std::size_t(k)], std::nextafter(zg[std::size_t(k)], 0.0),
                           std::nextafter(zg[std::size_t(k)], 2.0)}) {
      if (!(z > 0.0 && z <= 1.0)) continue;
      for (int block = 0; block < 3; ++block) {
        glm::dvec3 rgb;
        rgb[block] = z;
        rgb[(block + 1) % 3] = 0.3 * z;
        rgb[(block + 2) % 3] = 0.8 * z;
        expect_same(table.lookup(rgb), reference_lookup(table, rgb), rgb);
      }
    }
  std::printf("lookup: %d of %d colours bit for bit the reference's\n", exact, compared);
}

} // namespace
