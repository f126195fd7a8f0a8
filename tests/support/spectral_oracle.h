// Independent oracles for the spectral tests (docs/physics.md sections 3-4 and 6).
//
// Nothing here calls relray: the CIE table is read by our own small CSV reader, Planck
// and Rayleigh-Jeans are written out in long double from the CODATA constants, and the
// tristimulus integrals are plain trapezoid sums over the 1 nm table, the same recipe
// that produced data/reference_values.md (colour-science, trapezoid, 360-830 nm). The
// results carry no K_m = 683 lm/W factor; the code's XYZ do, so tests divide by 683.
#pragma once

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace relray_test::spectral {

// CODATA 2018 exact values, typed again here on purpose (not taken from constants.h).
inline constexpr long double kH = 6.62607015e-34L;
inline constexpr long double kC = 299792458.0L;
inline constexpr long double kK = 1.380649e-23L;
inline constexpr long double kKm = 683.0L;

// B(lambda, T) in W sr^-1 m^-3, long double, textbook form.
inline long double planck(long double lambda_m, long double T) {
  const long double x = kH * kC / (lambda_m * kK * T);
  return 2.0L * kH * kC * kC / (std::pow(lambda_m, 5.0L) * std::expm1(x));
}

inline long double rayleigh_jeans(long double lambda_m, long double T) {
  return 2.0L * kC * kK * T / std::pow(lambda_m, 4.0L);
}

struct CmfRow {
  long double nm, x, y, z;
};

// Minimal reader of data/cie1931_2deg_xyz_1nm.csv: header line, then "nm,x,y,z" rows.
class CieTable {
public:
  static const CieTable& get() {
    static const CieTable t(std::string(RELRAY_SOURCE_DIR) + "/data/cie1931_2deg_xyz_1nm.csv");
    return t;
  }

  explicit CieTable(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open " + path);
    std::string line;
    std::getline(in, line); // header
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      for (char& c : line)
        if (c == ',') c = ' ';
      std::istringstream s(line);
      CmfRow r{};
      if (!(s >> r.nm >> r.x >> r.y >> r.z)) throw std::runtime_error("bad row in " + path + ": " + line);
      rows_.push_back(r);
    }
  }

  const std::vector<CmfRow>& rows() const { return rows_; }

  // Linear interpolation between the 1 nm samples, zero outside [first, last].
  std::array<long double, 3> at_nm(long double nm) const {
    const long double u = nm - rows_.front().nm;
    if (!(u >= 0.0L) || u > static_cast<long double>(rows_.size() - 1)) return {0.0L, 0.0L, 0.0L};
    size_t i = static_cast<size_t>(u);
    if (i + 1 >= rows_.size()) i = rows_.size() - 2;
    const long double f = u - static_cast<long double>(i);
    const CmfRow& a = rows_[i];
    const CmfRow& b = rows_[i + 1];
    return {a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), a.z + f * (b.z - a.z)};
  }

  // Trapezoid rule on the 1 nm grid of integral cmf(lambda) L(lambda) d lambda, with
  // d lambda in metres (no 683): the data/reference_values.md recipe.
  std::array<long double, 3> trapezoid_xyz(const std::function<long double(long double)>& L) const {
    std::array<long double, 3> s{0.0L, 0.0L, 0.0L};
    for (size_t i = 0; i < rows_.size(); ++i) {
      const long double w = (i == 0 || i + 1 == rows_.size()) ? 0.5L : 1.0L;
      const long double v = w * L(rows_[i].nm * 1e-9L);
      s[0] += v * rows_[i].x;
      s[1] += v * rows_[i].y;
      s[2] += v * rows_[i].z;
    }
    for (long double& c : s)
      c *= 1e-9L;
    return s;
  }

  // The same integral with the CMF linearly interpolated and L resolved finely:
  // composite Simpson with `sub` (even) pieces inside every 1 nm interval. This is the
  // integral the code's quadrature converges to as its node count grows, and it stays
  // accurate where L varies by large factors per nanometre (deep Wien tail), where the
  // 1 nm trapezoid itself is off by ~0.5 %.
  std::array<long double, 3> fine_xyz(const std::function<long double(long double)>& L, int sub = 16) const {
    std::array<long double, 3> s{0.0L, 0.0L, 0.0L};
    for (size_t i = 0; i + 1 < rows_.size(); ++i) {
      const CmfRow& a = rows_[i];
      const CmfRow& b = rows_[i + 1];
      for (int k = 0; k <= sub; ++k) {
        const long double f = static_cast<long double>(k) / sub;
        const long double w = (k == 0 || k == sub) ? 1.0L : (k % 2 ? 4.0L : 2.0L);
        const long double v = w * L((a.nm + f * (b.nm - a.nm)) * 1e-9L);
        s[0] += v * (a.x + f * (b.x - a.x));
        s[1] += v * (a.y + f * (b.y - a.y));
        s[2] += v * (a.z + f * (b.z - a.z));
      }
    }
    for (long double& c : s)
      c *= 1e-9L / (3.0L * sub);
    return s;
  }

private:
  std::vector<CmfRow> rows_;
};

// XYZ (no 683) of a blackbody of temperature T by the trapezoid recipe above.
inline std::array<long double, 3> blackbody_xyz(long double T) {
  return CieTable::get().trapezoid_xyz([T](long double l) { return planck(l, T); });
}

inline double rel_err(double got, double expected) { return std::abs(got - expected) / std::abs(expected); }

} // namespace relray_test::spectral
