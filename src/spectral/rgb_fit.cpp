// Levenberg-Marquardt for the sigmoid-polynomial reflectance (rgb_fit.h; Jakob and Hanika
// 2019 section 3 fit the same model by Gauss-Newton on a CIELAB residual; relray's residual
// is XYZ, which has the same root, and the damping keeps steps bounded near the boundary).
#include "rgb_fit.h"

#include "relray/spectral/blackbody.h"
#include "relray/spectral/cmf.h"
#include "relray/spectral/colour.h"
#include "relray/spectral/data_path.h"

#include <cmath>
#include <fstream>
#include <glm/matrix.hpp>
#include <sstream>
#include <stdexcept>
#include <string>

namespace relray::spectral::detail {

namespace {

// The D65 table (wavelength_nm,relative_spd, one header line), linear between rows and
// zero beyond them, like the spectrum rgb lights and emitters emit (rgb_upsampling.h): the
// CMF reach 830 nm, the table 780 nm, and ybar(780) is 1.5e-5 of its peak.
struct D65Table {
  std::vector<double> nm, v;
  double at(double l) const {
    if (l < nm.front() || l > nm.back()) return 0.0;
    std::size_t i = 0;
    while (nm[i + 1] < l)
      ++i;
    const double f = (l - nm[i]) / (nm[i + 1] - nm[i]);
    return v[i] + f * (v[i + 1] - v[i]);
  }
};

D65Table load_d65() {
  const std::filesystem::path file = find_data_file("cie_d65_5nm.csv");
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open the CIE D65 table");
  D65Table t;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    if (++lineno == 1 || line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    double nm, v;
    char comma;
    if (!(s >> nm >> comma >> v) || comma != ',' || !std::isfinite(nm) || !std::isfinite(v) ||
        (!t.nm.empty() && !(nm > t.nm.back())))
      throw std::runtime_error(file.string() + ":" + std::to_string(lineno) +
                               ": expected 'wavelength_nm,relative_spd' with increasing wavelengths");
    t.nm.push_back(nm);
    t.v.push_back(v);
  }
  if (t.nm.size() < 2) throw std::runtime_error(file.string() + ": fewer than two rows");
  return t;
}

FitData make_fit_data() {
  const ColorMatchingFunctions cmf = ColorMatchingFunctions::load_cie1931();
  const D65Table d65 = load_d65();
  FitData d;
  std::vector<double> lambda_m;
  for (double nm : d65.nm)
    lambda_m.push_back(nm * 1e-9);
  d.d65 = std::make_shared<TabulatedSpectrum>(lambda_m, d65.v, Extrapolation::Zero, "CIE D65 (table)");
  d.first_nm = cmf.first_nm();
  const std::size_t n = cmf.samples().size();
  double y = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double l = cmf.first_nm() + double(i) * cmf.step_nm();
    const double trap = (i == 0 || i + 1 == n) ? 0.5 : 1.0;
    d.weights.push_back(trap * d65.at(l) * cmf.samples()[i]);
    d.cmf_weights.push_back(trap * cmf.samples()[i]);
    d.t.push_back((l - kFitFirstNm) / kFitSpanNm);
    y += d.weights.back().y;
  }
  d.white_y_nm = y;
  // The RGB white (RgbWhiteSpectrum): Planck at D65's correlated colour temperature with the
  // smooth correction whose coefficients give D65's XYZ. F(a) = sum_i w_i cmf_i B_i exp(g_i(a))
  // is nearly linear in a (|g| is a few per cent): Newton from a = 0 converges in a few steps.
  glm::dvec3 target(0.0);
  std::vector<double> planck(n);
  std::vector<std::array<double, 3>> basis(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double l = (cmf.first_nm() + double(i) * cmf.step_nm()) * 1e-9;
    target += d.cmf_weights[i] * d65.at(l * 1e9);
    planck[i] = planck_radiance(l, kRgbWhiteTemperatureK);
    basis[i] = RgbWhiteSpectrum::basis(l);
  }
  double planck_y = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    planck_y += d.cmf_weights[i].y * planck[i];
  const double scale = y / planck_y;
  std::array<double, 3> a{0.0, 0.0, 0.0};
  for (int it = 0; it < 50; ++it) {
    glm::dvec3 f(0.0);
    glm::dmat3 jac(0.0); // columns: d F / d a_k
    for (std::size_t i = 0; i < n; ++i) {
      const double g = a[0] * basis[i][0] + a[1] * basis[i][1] + a[2] * basis[i][2];
      const glm::dvec3 v = d.cmf_weights[i] * (scale * planck[i] * std::exp(g));
      f += v;
      for (int k = 0; k < 3; ++k)
        jac[k] += v * basis[i][size_t(k)];
    }
    const glm::dvec3 step = glm::inverse(jac) * (target - f);
    for (int k = 0; k < 3; ++k)
      a[size_t(k)] += step[k];
    if (glm::length(target - f) < 1e-13 * glm::length(target)) break;
  }
  d.white = std::make_shared<RgbWhiteSpectrum>(scale, a);
  for (glm::dvec3& w : d.weights)
    w /= y;
  d.xyz_to_rgb = xyz_to_rec709_matrix();
  d.rgb_to_xyz = glm::inverse(d.xyz_to_rgb);
  return d;
}

} // namespace

const FitData& FitData::shared() {
  static const FitData d = make_fit_data(); // thread-safe initialisation (C++11)
  return d;
}

const FitData& FitData::under_white() {
  static const FitData d = [] {
    FitData w = shared();
    // The same sums with the RGB white in place of D65; its Y sum is D65's (white_y_nm), so
    // rho = 1 still has Y = 1, and its XYZ is D65's, so white is still (1, 1, 1).
    for (std::size_t i = 0; i < w.weights.size(); ++i)
      w.weights[i] = w.cmf_weights[i] * (w.white->value((w.first_nm + double(i)) * 1e-9) / w.white_y_nm);
    return w;
  }();
  return d;
}

glm::dvec3 FitData::xyz(const Coefficients& c, glm::dmat3* jacobian) const {
  glm::dvec3 sum(0.0), da(0.0), db(0.0), dc(0.0);
  for (std::size_t i = 0; i < weights.size(); ++i) {
    const double ti = t[i];
    const double x = (c[0] * ti + c[1]) * ti + c[2];
    sum += weights[i] * sigmoid(x);
    if (jacobian) {
      // S'(x) = 1 / (2 (1 + x^2)^(3/2))
      const double q = 1.0 + x * x;
      const glm::dvec3 g = weights[i] * (0.5 / (q * std::sqrt(q)));
      da += g * (ti * ti);
      db += g * ti;
      dc += g;
    }
  }
  if (jacobian) *jacobian = glm::dmat3(da, db, dc); // columns
  return sum;
}

double FitData::solve(const glm::dvec3& rgb, Coefficients& c, int iterations) const {
  const glm::dvec3 target = rgb_to_xyz * rgb;
  glm::dmat3 j;
  glm::dvec3 r = xyz(c, &j) - target;
  double err = glm::length(r);
  double mu = 1e-3;
  for (int it = 0; it < iterations && err > 1e-13; ++it) {
    // (J^T J + mu diag(J^T J)) delta = -J^T r
    const glm::dmat3 jt = glm::transpose(j);
    const glm::dmat3 a = jt * j;
    const glm::dvec3 g = jt * r;
    bool improved = false;
    while (mu < 1e12) {
      glm::dmat3 damped = a;
      for (int k = 0; k < 3; ++k)
        damped[k][k] += mu * std::max(a[k][k], 1e-300);
      const glm::dvec3 delta = -(glm::inverse(damped) * g);
      const Coefficients trial{c[0] + delta[0], c[1] + delta[1], c[2] + delta[2]};
      if (!std::isfinite(trial[0]) || !std::isfinite(trial[1]) || !std::isfinite(trial[2])) {
        mu *= 10.0;
        continue;
      }
      glm::dmat3 jn;
      const glm::dvec3 rn = xyz(trial, &jn) - target;
      const double en = glm::length(rn);
      if (en < err) {
        c = trial;
        r = rn;
        j = jn;
        err = en;
        mu = std::max(mu * 0.1, 1e-12);
        improved = true;
        break;
      }
      mu *= 10.0;
    }
    if (!improved) break; // no step lowers the residual: as close as the model gets
  }
  return err;
}

} // namespace relray::spectral::detail
