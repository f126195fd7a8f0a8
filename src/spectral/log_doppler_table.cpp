#include "relray/spectral/log_doppler_table.h"

#include "relray/spectral/observed.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>

namespace relray::spectral {

namespace {

// A component value the table can take the logarithm of without losing relative
// precision (subnormals and zero cannot be tabulated in ln X).
bool tabulable(const glm::dvec3& x) {
  for (int c = 0; c < 3; ++c)
    if (!(std::isfinite(x[c]) && x[c] >= LogDopplerTable::kTiny)) return false;
  return true;
}

glm::dvec3 log3(const glm::dvec3& x) { return {std::log(x.x), std::log(x.y), std::log(x.z)}; }

// One interval under construction: ln X at s = 0, 1/4, 1/2, 3/4, 1 of [ua, ub].
struct Piece {
  double ua, ub;
  std::array<glm::dvec3, 5> f;
};

// The cubic Hermite of a piece, as c0 + s (c1 + s (c2 + s c3)) per component, with the
// end derivatives (times h) from the piece's own five values by the fourth-order
// one-sided differences f'(0) = (-25 f0 + 48 f1 - 36 f2 + 16 f3 - 3 f4) / (12 g), g = h/4
// (mirrored at s = 1). Why differences: the spectra have no derivative (tables, sigmoids,
// products of both) and the values are there anyway; their error, g^4 f^(5) / 5, enters
// the interpolant times h, O(h^5), below the Hermite term h^4 f'''' / 384, and the check
// points measure whatever remains. Each piece has its own end derivatives (the table is
// continuous, not C1, where neighbours differ in size), so splitting one piece leaves the
// others as they were checked.
std::array<glm::dvec3, 4> cubic(const Piece& p) {
  const std::array<glm::dvec3, 5>& f = p.f;
  const glm::dvec3 d0 = (-25.0 * f[0] + 48.0 * f[1] - 36.0 * f[2] + 16.0 * f[3] - 3.0 * f[4]) / 3.0;
  const glm::dvec3 d1 = (25.0 * f[4] - 48.0 * f[3] + 36.0 * f[2] - 16.0 * f[1] + 3.0 * f[0]) / 3.0;
  return {f[0], d0, 3.0 * (f[4] - f[0]) - 2.0 * d0 - d1, 2.0 * (f[0] - f[4]) + d0 + d1};
}

glm::dvec3 horner(const std::array<glm::dvec3, 4>& c, double s) {
  return c[0] + s * (c[1] + s * (c[2] + s * c[3]));
}

// The largest |X_table / X_direct - 1| of a piece at its midpoint and quarter points.
double piece_error(const Piece& p) {
  const std::array<glm::dvec3, 4> c = cubic(p);
  double worst = 0.0;
  for (int m = 1; m <= 3; ++m) {
    const glm::dvec3 h = horner(c, 0.25 * m);
    for (int k = 0; k < 3; ++k)
      worst = std::max(worst, std::abs(std::expm1(h[k] - p.f[size_t(m)][k])));
  }
  return worst;
}

} // namespace

glm::dvec3 LogDopplerTable::direct(double D) const { return observed_xyz(*s_, D, fx_, q_); }

std::unique_ptr<const LogDopplerTable> LogDopplerTable::build(const SpectrumPtr& s,
                                                              const SpectralQuadrature& q,
                                                              const relativity::Effects& fx, double d_lo,
                                                              double d_hi, double max_evaluations) {
  if (!s || !(d_lo > 0.0) || !std::isfinite(d_hi) || !(d_hi >= d_lo)) return nullptr;
  std::unique_ptr<LogDopplerTable> t(new LogDopplerTable(s, q, fx));
  long& evals = t->evaluations_;
  auto within_budget = [&](long more) { return double(evals + more) <= max_evaluations; };
  if (d_lo == d_hi) {
    // One D: the table is its value, computed by the same code as direct quadrature.
    if (!within_budget(1)) return nullptr;
    t->single_ = t->direct(d_lo);
    ++evals;
    t->d_a_ = t->d_b_ = d_lo;
    return t;
  }
  const double u_lo = std::log(d_lo), u_hi = std::log(d_hi);
  bool ok = true;
  auto eval = [&](double u) {
    const glm::dvec3 x = t->direct(std::exp(u));
    ++evals;
    if (!tabulable(x)) {
      ok = false;
      return glm::dvec3(0.0);
    }
    return log3(x);
  };

  // 1. A scan at steps of at most 1/4 in ln D (16 to 256 of them): the longest run of scan
  // points where every component is tabulable becomes the table's range, its steps the
  // first pieces.
  const int n_scan = std::clamp(int(std::ceil((u_hi - u_lo) / 0.25)), 16, 256);
  if (!within_budget(n_scan + 1)) return nullptr;
  std::vector<glm::dvec3> scan(size_t(n_scan + 1));
  std::vector<bool> good(size_t(n_scan + 1));
  auto scan_u = [&](int i) { return i == n_scan ? u_hi : u_lo + (u_hi - u_lo) * double(i) / n_scan; };
  int best_lo = 0, best_len = 0, run_lo = 0, run_len = 0;
  for (int i = 0; i <= n_scan; ++i) {
    const glm::dvec3 x = t->direct(i == 0 ? d_lo : i == n_scan ? d_hi : std::exp(scan_u(i)));
    ++evals;
    good[size_t(i)] = tabulable(x);
    if (!good[size_t(i)]) {
      run_len = 0;
      continue;
    }
    scan[size_t(i)] = log3(x);
    if (run_len == 0) run_lo = i;
    if (++run_len > best_len) best_lo = run_lo, best_len = run_len;
  }
  if (best_len < 2) return nullptr; // nowhere (or at one scan point only) tabulable
  const int best_hi = best_lo + best_len - 1;
  t->u_a_ = scan_u(best_lo);
  t->u_b_ = scan_u(best_hi);
  t->d_a_ = best_lo == 0 ? d_lo : std::exp(t->u_a_);
  t->d_b_ = best_hi == n_scan ? d_hi : std::exp(t->u_b_);

  // 2. The first pieces: the scan steps of that run, cut at every D that brings a
  // quadrature node onto a breakpoint of the spectrum (lambda_j / D = kappa, with the
  // Doppler switch; without it the spectrum's argument does not move), so that every
  // piece is smooth inside and its check points can see its error.
  const std::optional<std::vector<double>> kinks = s->breakpoints_m();
  if (!kinks) return nullptr; // a kink between check points would go unseen
  std::vector<double> cuts;
  for (int i = best_lo; i <= best_hi; ++i)
    cuts.push_back(scan_u(i));
  if (fx.doppler)
    for (double lj : q.wavelengths_m())
      for (double kappa : *kinks) {
        const double u = std::log(lj / kappa);
        if (u > t->u_a_ && u < t->u_b_) cuts.push_back(u);
      }
  std::sort(cuts.begin(), cuts.end());
  // Cuts closer than 1e-9 in ln D are one: a kink that near a piece's end moves the
  // values inside by ~1e-9 of its slope jump, far below the target.
  std::vector<double> bounds{cuts.front()};
  for (size_t i = 1; i < cuts.size(); ++i)
    if (cuts[i] - bounds.back() > 1e-9) bounds.push_back(cuts[i]);
  if (bounds.back() != t->u_b_) {
    if (bounds.size() > 1 && t->u_b_ - bounds.back() <= 1e-9)
      bounds.back() = t->u_b_;
    else
      bounds.push_back(t->u_b_);
  }
  if (int(bounds.size()) > kMaxNodes) return nullptr;
  // 3. Each piece gets its quarter points and midpoint; a piece whose check points miss
  // by more than kTarget is halved (its quarter points become the halves' midpoints, so a
  // split costs 4 evaluations), until every piece passes, the cap or the budget is hit.
  const long pieces = long(bounds.size()) - 1;
  if (!within_budget(3 * pieces + (long(bounds.size()) - best_len))) return nullptr;
  std::vector<glm::dvec3> bf(bounds.size());
  for (size_t i = 0, k = size_t(best_lo); i < bounds.size(); ++i) {
    while (k <= size_t(best_hi) && scan_u(int(k)) < bounds[i])
      ++k;
    bf[i] = k <= size_t(best_hi) && scan_u(int(k)) == bounds[i] ? scan[k] : eval(bounds[i]);
  }
  if (!ok) return nullptr;
  std::vector<Piece> stack; // pieces still to check, the leftmost last
  for (long i = pieces - 1; i >= 0; --i) {
    Piece p{bounds[size_t(i)], bounds[size_t(i + 1)], {}};
    const double h = p.ub - p.ua;
    p.f[0] = bf[size_t(i)];
    p.f[4] = bf[size_t(i + 1)];
    for (int m = 1; m <= 3; ++m)
      p.f[size_t(m)] = eval(p.ua + 0.25 * m * h);
    if (!ok) return nullptr;
    stack.push_back(p);
  }
  std::vector<Piece> done;
  double measured = 0.0;
  while (!stack.empty()) {
    const Piece p = stack.back();
    stack.pop_back();
    const double e = piece_error(p);
    if (e <= kTarget) {
      measured = std::max(measured, e);
      done.push_back(p);
      continue;
    }
    // Halve: one more piece. Nodes = pieces + 1 stay within the cap.
    if (int(done.size() + stack.size()) + 2 + 1 > kMaxNodes || !within_budget(4)) return nullptr;
    const double h = p.ub - p.ua, um = p.ua + 0.5 * h;
    // A piece this narrow that still misses holds a jump (a spectrum table's zero
    // extrapolation): no spacing will do.
    if (h < 1e-9) return nullptr;
    Piece left{p.ua, um, {p.f[0], eval(p.ua + 0.125 * h), p.f[1], eval(p.ua + 0.375 * h), p.f[2]}};
    Piece right{um, p.ub, {p.f[2], eval(um + 0.125 * h), p.f[3], eval(um + 0.375 * h), p.f[4]}};
    if (!ok) return nullptr;
    stack.push_back(right);
    stack.push_back(left);
  }
  for (const Piece& p : done) {
    t->u_.push_back(p.ua);
    t->inv_h_.push_back(1.0 / (p.ub - p.ua));
    t->c_.push_back(cubic(p));
  }
  t->u_.push_back(done.back().ub);
  t->measured_ = measured;
  // Twice the largest measured error: the Hermite error s^2 (1-s)^2 h^4 f''''(xi) / 24
  // peaks at the midpoint for a slowly varying f'''', and the factor covers its variation
  // within a piece and between the check points; plus the rounding of exp(ln X) for
  // |ln X| up to ~1e3 (the bound is checked against dense sweeps by the tests).
  t->bound_ = 2.0 * measured + kRounding;
  return t;
}

glm::dvec3 LogDopplerTable::xyz(double D) const {
  if (u_.empty()) return D == d_a_ ? single_ : direct(D);
  if (!(D >= d_a_ && D <= d_b_)) return direct(D); // outside the table: exact
  const double u = std::log(D);
  const size_t n = c_.size();
  const size_t i = std::min(
      size_t(std::max<std::ptrdiff_t>(std::upper_bound(u_.begin(), u_.end(), u) - u_.begin() - 1, 0)), n - 1);
  const double s = std::clamp((u - u_[i]) * inv_h_[i], 0.0, 1.0);
  const glm::dvec3 f = horner(c_[i], s);
  return {std::exp(f.x), std::exp(f.y), std::exp(f.z)};
}

glm::dvec3 LogDopplerTable::log_xyz(double D) const {
  if (u_.empty() || !(D >= d_a_ && D <= d_b_)) return observed_log_xyz(*s_, D, fx_, q_);
  const double u = std::log(D);
  const size_t n = c_.size();
  const size_t i = std::min(
      size_t(std::max<std::ptrdiff_t>(std::upper_bound(u_.begin(), u_.end(), u) - u_.begin() - 1, 0)), n - 1);
  return horner(c_[i], std::clamp((u - u_[i]) * inv_h_[i], 0.0, 1.0));
}

std::string LogDopplerTable::method() const {
  char buf[128];
  if (u_.empty())
    std::snprintf(buf, sizeof buf, "ln D table (1 node: the value at D = %.6g)", d_a_);
  else
    std::snprintf(buf, sizeof buf, "ln D table (%d nodes over D in [%.3g, %.3g], bound %.2g)", nodes(), d_a_,
                  d_b_, bound_);
  return buf;
}

} // namespace relray::spectral
