// The coefficient table for per-hit RGB upsampling (rgb_upsampling.h: RgbToSpectrumTable;
// Jakob and Hanika 2019 section 4: the "max component" parametrisation, z spacing
// smoothstep(smoothstep(k / (R - 1))), continuation along z, trilinear lookup).
#include "relray/spectral/rgb_upsampling.h"

#include "relray/spectral/data_path.h"
#include "rgb_fit.h"

#include <algorithm>
#include <atomic>
#include <thread>

namespace relray::spectral {

namespace {

constexpr int R = RgbToSpectrumTable::kResolution;

double smoothstep(double x) { return x * x * (3.0 - 2.0 * x); }

std::array<double, R> z_grid() {
  std::array<double, R> z{};
  for (int k = 0; k < R; ++k)
    z[std::size_t(k)] = smoothstep(smoothstep(double(k) / (R - 1)));
  return z;
}

std::size_t index(int block, int z, int y, int x) { return ((std::size_t(block) * R + z) * R + y) * R + x; }

// The colour of cell (block, z, y, x): the largest component `block` is z, the next two
// (cyclically) are x z and y z.
glm::dvec3 cell_rgb(int block, double z, double x, double y) {
  glm::dvec3 rgb;
  rgb[block] = z;
  rgb[(block + 1) % 3] = x * z;
  rgb[(block + 2) % 3] = y * z;
  return rgb;
}

} // namespace

RgbToSpectrumTable::RgbToSpectrumTable()
    : z_(z_grid()), coefficients_(std::size_t(3) * R * R * R, {0.0, 0.0, 0.0}) {
  for (int b = 0; b <= kZBuckets; ++b) {
    const double lo = double(b) / kZBuckets;
    int n = 0;
    for (int k = 1; k < R; ++k)
      n += z_[std::size_t(k)] <= lo ? 1 : 0;
    z_start_[std::size_t(b)] = std::uint8_t(n);
  }
}

// One column (block, y, x): fitted from z_start outward in both directions, each cell
// starting from its neighbour's solution. Columns are independent, so the table is the same
// for any number of threads and a single column can be refitted alone (the test of the
// shipped file does).
RgbToSpectrumTable::Column RgbToSpectrumTable::fit_column(int block, int yi, int xi) {
  const detail::FitData& d = detail::FitData::shared();
  const std::array<double, R> z = z_grid();
  const int start = R / 5;
  const double x = double(xi) / (R - 1), y = double(yi) / (R - 1);
  Column out{};
  detail::Coefficients c{0.0, 0.0, 0.0};
  const glm::dvec3 first = cell_rgb(block, z[start], x, y);
  constexpr int kSteps = 8; // continuation from grey 0.5 to the first cell
  for (int s = 1; s <= kSteps; ++s)
    d.solve(glm::dvec3(0.5) + (double(s) / kSteps) * (first - glm::dvec3(0.5)), c, 40);
  const detail::Coefficients at_start = c;
  for (int k = start; k < R; ++k) {
    d.solve(cell_rgb(block, z[k], x, y), c, 200);
    out[std::size_t(k)] = c;
  }
  c = at_start;
  for (int k = start - 1; k >= 0; --k) {
    d.solve(cell_rgb(block, z[k], x, y), c, 200);
    out[std::size_t(k)] = c;
  }
  return out;
}

RgbToSpectrumTable RgbToSpectrumTable::fit() {
  detail::FitData::shared(); // load the CIE tables before the threads start
  RgbToSpectrumTable t;
  std::atomic<int> next{0};
  auto worker = [&] {
    for (int task; (task = next.fetch_add(1)) < 3 * R * R;) {
      const int block = task / (R * R), yi = (task / R) % R, xi = task % R;
      const Column col = fit_column(block, yi, xi);
      for (int k = 0; k < R; ++k)
        t.coefficients_[index(block, k, yi, xi)] = col[std::size_t(k)];
    }
  };
  const unsigned n = std::max(1u, std::min(8u, std::thread::hardware_concurrency()));
  std::vector<std::thread> threads;
  for (unsigned i = 1; i < n; ++i)
    threads.emplace_back(worker);
  worker();
  for (std::thread& th : threads)
    th.join();
  return t;
}

const RgbToSpectrumTable& RgbToSpectrumTable::shared() {
  // Thread-safe initialisation (C++11); a throwing load is retried on the next call.
  static const RgbToSpectrumTable table = load(find_data_file(kFileName));
  return table;
}

const std::array<double, 3>& RgbToSpectrumTable::cell(int block, int zi, int yi, int xi) const {
  return coefficients_.at(index(block, zi, yi, xi));
}

SigmoidPolynomial RgbToSpectrumTable::lookup(glm::dvec3 rgb) const {
  for (int k = 0; k < 3; ++k)
    rgb[k] = std::clamp(std::isnan(rgb[k]) ? 0.0 : rgb[k], 0.0, 1.0);
  if (rgb.x == rgb.y && rgb.y == rgb.z) return {0.0, 0.0, inverse_sigmoid(rgb.x)}; // exact greys
  const int block = rgb.x >= rgb.y && rgb.x >= rgb.z ? 0 : rgb.y >= rgb.z ? 1 : 2;
  const double z = rgb[block]; // > 0: not all components are equal
  const double x = rgb[(block + 1) % 3] / z * (R - 1), y = rgb[(block + 2) % 3] / z * (R - 1);
  const int xi = std::min(int(x), R - 2), yi = std::min(int(y), R - 2);
  // The last grid value <= z (upper_bound's answer less one): the number of grid values
  // after z_[0] = 0 < z that are <= z. The grid increases strictly, so they are z_[1..zl]:
  // from those <= z's bucket's lower end (z kZBuckets is exact, so that end is <= z), a walk
  // up over the few in its bucket (three at most, in the first: the grid is dense near 0).
  int zl = z_start_[std::size_t(z * kZBuckets)];
  while (zl + 1 < R && z_[std::size_t(zl) + 1] <= z)
    ++zl;
  const int zi = std::min(zl, R - 2);
  const double fx = x - xi, fy = y - yi, fz = (z - z_[zi]) / (z_[zi + 1] - z_[zi]);
  detail::Coefficients c{0.0, 0.0, 0.0};
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) {
        const double w = (dz ? fz : 1.0 - fz) * (dy ? fy : 1.0 - fy) * (dx ? fx : 1.0 - fx);
        const auto& cell = coefficients_[index(block, zi + dz, yi + dy, xi + dx)];
        for (int k = 0; k < 3; ++k)
          c[k] += w * cell[k];
      }
  return detail::to_nm(c);
}

} // namespace relray::spectral
