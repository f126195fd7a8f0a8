// The driver of generate_worldline: rows, exact and integrated segments, the error
// estimate (acceleration_profile.h; docs/worldlines.md, "Generating a worldline").
#include "relray/relativity/acceleration_profile.h"

#include "fermi_walker_ode.h"
#include "hyperbolic_step.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <sstream>

namespace relray::relativity {

namespace {

using detail::ErrorBudget;
using detail::MotionState;

constexpr double kEps = std::numeric_limits<double>::epsilon();
// The second run, whose difference from the first estimates the first one's global error.
constexpr double kCheckRunFactor = 1.0 / 32.0;

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

double norm(const glm::dvec3& v) {
  const double m = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
  if (m == 0.0 || !std::isfinite(m)) return m;
  return m * glm::length(v / m);
}

double max_abs(const glm::dvec3& v) { return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}); }

struct Run {
  std::vector<WorldlineRow> rows;
  std::vector<ErrorBudget> errors;
  std::vector<int> segment;
  long steps = 0, exact = 0, integrated = 0;
};

void check_state(const MotionState& m, int j) {
  const bool u_finite = std::isfinite(m.u.x) && std::isfinite(m.u.y) && std::isfinite(m.u.z);
  const double eta = u_finite ? std::asinh(norm(m.u)) : INFINITY;
  if (!(eta <= kMaxProfileRapidity)) {
    std::ostringstream s;
    s.precision(17);
    s << "the four-velocity exceeds relray's cap of rapidity 700 (cosh overflows double above ~710): "
      << (u_finite ? "rapidity " + fmt(eta) : std::string("it overflows")) << " at tau = " << m.tau;
    throw AccelerationProfileError(j, s.str());
  }
  const bool finite =
      std::isfinite(m.X.t) && std::isfinite(m.X.x.x) && std::isfinite(m.X.x.y) && std::isfinite(m.X.x.z);
  if (!finite)
    throw AccelerationProfileError(j, "the event at tau = " + fmt(m.tau) +
                                          " is beyond the range of a double (the path goes too far)");
  try {
    (void)Velocity::from_proper_velocity_vector(m.u);
  } catch (const VelocityError& e) {
    throw AccelerationProfileError(j,
                                   std::string("the four-velocity at tau = ") + fmt(m.tau) + ": " + e.what());
  }
}

// Rows of one exact (hyperbolic) segment, every one from the segment's start. The
// rapidity change a * duration of one segment is at most 700, relray's cap for one step
// as in worldline files: sinh and cosh of it stay finite, and a longer segment could only
// pass rapidity 700 or, slowing down from beyond it, leave coordinate time stuck in double.
void exact_segment(const AccelerationSegment& seg, int j, MotionState& st, ErrorBudget& eb,
                   const std::vector<double>& taus, Run& run) {
  const glm::dvec3 a_prime = seg.frame == AccelerationFrame::Ship ? st.q * seg.from : seg.from;
  const double phi_total = norm(seg.from) * seg.duration;
  if (!(phi_total <= kMaxProfileRapidity))
    throw AccelerationProfileError(j,
                                   "the velocity changes by rapidity |a| * duration = " + fmt(phi_total) +
                                       " in this segment, above relray's cap of 700 for one step; split it");
  const double tb = st.tau;
  const MotionState s0 = st;
  const ErrorBudget e0 = eb;
  const detail::HyperbolicStep step(s0, a_prime);
  for (size_t i = 0; i < taus.size(); ++i) {
    const bool last = i + 1 == taus.size();
    MotionState m = step.at(last ? seg.duration : taus[i] - tb);
    m.tau = taus[i];
    check_state(m, j);
    const FourVector dX{m.X.t - s0.X.t, m.X.x - s0.X.x};
    // Inherited: a velocity error moves the event by itself times dt. Plus the rounding of
    // the closed form: a few ulp of the start event and of the displacement, and of gamma.
    ErrorBudget e;
    e.event = e0.event + e0.velocity * std::abs(dX.t) +
              8.0 * kEps * (detail::event_size(s0.X) + detail::event_size(dX));
    e.velocity = e0.velocity + 8.0 * kEps;
    e.orientation = e0.orientation + 8.0 * kEps;
    run.rows.push_back({m.tau, m.X, m.u, m.q});
    run.errors.push_back(e);
    run.segment.push_back(j);
    if (last) {
      st = m;
      eb = e;
    }
  }
}

Run run_profile(const AccelerationProfile& p, double tol, const std::vector<double>* forced) {
  Run run;
  MotionState st;
  st.tau = p.tau0;
  st.X = FourVector{p.t0, p.x0};
  st.u = p.u0;
  st.q = glm::normalize(p.q0);
  ErrorBudget eb;
  run.rows.push_back({st.tau, st.X, st.u, st.q});
  run.errors.push_back(eb);
  run.segment.push_back(-1);
  size_t fi = 1;
  long grid_k = 1;
  const double step = p.row_step;
  double tb = p.tau0;
  for (size_t js = 0; js < p.segments.size(); ++js) {
    const int j = int(js);
    const AccelerationSegment& seg = p.segments[js];
    const double te = tb + seg.duration;
    if (!(te > tb))
      throw AccelerationProfileError(j, "the duration " + fmt(seg.duration) +
                                            " is too small to advance tau = " + fmt(tb) +
                                            " in double precision");
    std::vector<double> taus;
    if (forced) {
      while (fi < forced->size() && (*forced)[fi] <= te)
        taus.push_back((*forced)[fi++]);
    } else {
      // The row grid tau0 + k step; a grid point within 1e-9 step of a segment end is that end.
      while (step > 0.0) {
        const double g = p.tau0 + double(grid_k) * step;
        if (g > te + 1e-9 * step) break;
        ++grid_k;
        if (g > tb + 1e-9 * step && g < te - 1e-9 * step) taus.push_back(g);
      }
      taus.push_back(te);
    }
    const glm::dvec3 a_start = seg.frame == AccelerationFrame::Ship ? st.q * seg.from : seg.from;
    // A world-frame acceleration along the velocity (or from rest) keeps the two parallel:
    // no Thomas rotation, so the motion is hyperbolic as in the ship frame.
    const bool exact =
        !seg.linear && (seg.frame == AccelerationFrame::Ship || glm::cross(st.u, a_start) == glm::dvec3(0.0));
    if (exact) {
      ++run.exact;
      exact_segment(seg, j, st, eb, taus, run);
    } else {
      ++run.integrated;
      // The rows left (kMaxProfileRows): a world-frame segment across the velocity is seen
      // to be integrated only here, and its rows are counted as they come.
      const std::size_t left =
          std::size_t(kMaxProfileRows) - std::min(run.rows.size(), std::size_t(kMaxProfileRows));
      const auto points =
          detail::integrate_segment(seg, j, st, eb, tol, taus, forced == nullptr, left, run.steps);
      for (const auto& pt : points) {
        check_state(pt.state, j);
        run.rows.push_back({pt.state.tau, pt.state.X, pt.state.u, pt.state.q});
        run.errors.push_back(pt.error);
        run.segment.push_back(j);
      }
      st = points.back().state;
      st.tau = te;
      eb = points.back().error;
    }
    if (long(run.rows.size()) > kMaxProfileRows)
      throw AccelerationProfileError(j, "more than " + std::to_string(kMaxProfileRows) +
                                            " rows, more than a worldline file relray reads can hold "
                                            "(256 MiB at 300 bytes a row)");
    tb = te;
  }
  return run;
}

} // namespace

GeneratedWorldline generate_worldline(const AccelerationProfile& p) {
  if (p.segments.empty()) throw AccelerationProfileError(-1, "expected at least one segment");
  if (!(p.tolerance >= 1e-13 && p.tolerance <= 1e-3))
    throw AccelerationProfileError(-1, "expected a tolerance in [1e-13, 1e-3], got " + fmt(p.tolerance));
  if (!(std::isfinite(p.tau0) && std::isfinite(p.t0) && std::isfinite(max_abs(p.x0))))
    throw AccelerationProfileError(-1, "expected a finite start event and tau");
  try {
    (void)Velocity::from_proper_velocity_vector(p.u0);
  } catch (const VelocityError& e) {
    throw AccelerationProfileError(-1, std::string("start velocity: ") + e.what());
  }
  const double qlen = std::sqrt(glm::dot(p.q0, p.q0));
  if (!(std::abs(qlen - 1.0) <= 1e-6))
    throw AccelerationProfileError(-1, "expected a unit start orientation (|q| = 1 within 1e-6), got |q| = " +
                                           fmt(qlen));
  double span = 0.0;
  for (size_t j = 0; j < p.segments.size(); ++j) {
    const AccelerationSegment& s = p.segments[j];
    if (!(s.duration > 0.0 && std::isfinite(s.duration)))
      throw AccelerationProfileError(int(j), "expected a finite duration > 0, got " + fmt(s.duration));
    if (!std::isfinite(max_abs(s.from)) || !std::isfinite(max_abs(s.to)))
      throw AccelerationProfileError(int(j), "expected a finite acceleration");
    span += s.duration;
  }
  if (!(p.row_step >= 0.0 && std::isfinite(p.row_step)))
    throw AccelerationProfileError(-1, "expected a row step >= 0, got " + fmt(p.row_step));
  // The rows the profile fixes, counted before any work (kMaxProfileRows). In double, not
  // converted to an integer until known to be small: span / step may be 1e300 or inf.
  const std::string limit = " rows, more than the " + std::to_string(kMaxProfileRows) +
                            " a worldline file relray reads can hold (256 MiB at 300 bytes a row)";
  if (p.row_step > 0.0) {
    // One row at the start and one per grid point tau0 + k step up to the end (a grid point
    // near a segment end is that end's row).
    const double q = span / p.row_step;
    if (!(q + 1.0 <= double(kMaxProfileRows)))
      throw AccelerationProfileError(
          -1, "the row step " + fmt(p.row_step) + " over the profile's span of proper time " + fmt(span) +
                  " (tau " + fmt(p.tau0) + " to " + fmt(p.tau0 + span) + ") makes " +
                  (q < 1e15 ? std::to_string((long long)(q) + 1) : "about " + fmt(q)) + limit +
                  "; give a larger rows.step (fewer rows.per_tau) or a shorter profile");
  }
  for (size_t j = 0; j < p.segments.size(); ++j) {
    // A linear segment is integrated, with a row whenever the largest |a| still ahead in the
    // segment, times the proper time since the last row, reaches kRowArc of rapidity; that
    // |a| is never below |a| at the end, so the segment makes at least
    // |a_end| duration / kRowArc - 1 rows.
    const AccelerationSegment& s = p.segments[j];
    const double arc = norm(s.to) * s.duration / detail::kRowArc;
    if (s.linear && !(arc - 1.0 <= double(kMaxProfileRows)))
      throw AccelerationProfileError(int(j), "this linear segment ends at |a| = " + fmt(norm(s.to)) +
                                                 " and lasts tau " + fmt(s.duration) +
                                                 ": integrated, it gets a row every 0.2 of rapidity along "
                                                 "the path, at least " +
                                                 fmt(arc - 1.0) + limit +
                                                 "; lower the acceleration or shorten the segment");
  }

  Run r1 = run_profile(p, p.tolerance, nullptr);
  std::optional<Run> r2;
  if (r1.integrated > 0) {
    std::vector<double> taus;
    for (const auto& r : r1.rows)
      taus.push_back(r.tau);
    r2 = run_profile(p, p.tolerance * kCheckRunFactor, &taus);
  }

  GeneratedWorldline g;
  g.exact_segments = r1.exact;
  g.integrated_segments = r1.integrated;
  g.steps = r1.steps;
  for (size_t i = 0; i < r1.rows.size(); ++i) {
    const WorldlineRow& a = r1.rows[i];
    ErrorBudget e = r1.errors[i];
    if (r2) {
      const WorldlineRow& b = r2->rows.at(i);
      const double dx = std::max(std::abs(a.event.t - b.event.t), max_abs(a.event.x - b.event.x));
      e.event = std::max(e.event, 2.0 * dx);
      e.velocity = std::max(e.velocity, 2.0 * max_abs(a.u - b.u) / detail::gamma_of(a.u));
      glm::dquat qb = *b.orientation;
      if (glm::dot(*a.orientation, qb) < 0.0) qb = -qb;
      const glm::dquat dq = *a.orientation - qb;
      const double dqm = std::max({std::abs(dq.w), std::abs(dq.x), std::abs(dq.y), std::abs(dq.z)});
      e.orientation = std::max(e.orientation, 2.0 * 2.0 * dqm);
    }
    const double size = detail::event_size(a.event);
    RowError re;
    re.event = e.event == 0.0 ? 0.0 : e.event / size;
    re.velocity = e.velocity;
    re.orientation = e.orientation;
    g.max_error.event = std::max(g.max_error.event, re.event);
    g.max_error.velocity = std::max(g.max_error.velocity, re.velocity);
    g.max_error.orientation = std::max(g.max_error.orientation, re.orientation);
    g.errors.push_back(re);
    if (i > 0)
      if (auto problem = worldline_step_problem(r1.rows[i - 1], a))
        throw AccelerationProfileError(r1.segment[i], "the rows at tau = " + fmt(r1.rows[i - 1].tau) +
                                                          " and " + fmt(a.tau) +
                                                          " do not make a worldline step: " + *problem);
  }
  g.rows = std::move(r1.rows);
  g.segment_of_row = std::move(r1.segment);
  return g;
}

} // namespace relray::relativity
