// The `relray-worldline-profile/1` reader (worldline_profile.h), built from the scene
// loader's validating JSON readers (json_reader.h): unread keys are errors.
#include "relray/scene/formats/worldline_profile.h"

#include "../json/json_text.h"
#include "../sections.h"
#include "relray/relativity/units.h"
#include "relray/scene/limits.h"
#include "relray/util/text_file.h"

#include <cmath>
#include <fstream>
#include <iterator>
#include <system_error>

namespace relray::scene {

namespace {

using detail::Context;
using detail::Json;
using detail::ObjectReader;
using detail::Range;

// Unit conversions into scene units with c = 1 (docs/physics.md section 1).
struct Units {
  bool si = false;
  double length_m = 0.0; // 0: not given
  double time = 1.0;     // the file's time unit in scene units / c: c / L for SI
  double length = 1.0;   // the file's length unit in scene units: 1 / L for SI
  double accel = 1.0;    // the file's acceleration unit in 1 / scene unit: L / c^2 for SI
};

// `value` times `factor`, which must stay finite (a huge value in seconds can overflow
// in scene units).
double scaled(const Context& ctx, const std::string& path, double value, double factor) {
  const double v = value * factor;
  if (!std::isfinite(v))
    ctx.fail(path, "expected a value that stays finite in scene units, got " + detail::format_double(value) +
                       " (times " + detail::format_double(factor) + ")");
  return v;
}

glm::dvec3 scaled(const Context& ctx, const std::string& path, const glm::dvec3& v, double factor) {
  return {scaled(ctx, path, v.x, factor), scaled(ctx, path, v.y, factor), scaled(ctx, path, v.z, factor)};
}

// An acceleration: [x, y, z] (constant) or {"from": [x, y, z], "to": [x, y, z]} (linear in tau).
void read_acceleration(const Context& ctx, const Json& v, const std::string& path, double factor,
                       relativity::AccelerationSegment& seg) {
  if (v.is_array()) {
    seg.from = seg.to = scaled(ctx, path, detail::read_vec3(ctx, v, path), factor);
    seg.linear = false;
    return;
  }
  if (!v.is_object())
    ctx.fail(path, "expected [x, y, z] (constant) or {\"from\": [x, y, z], \"to\": [x, y, z]} (linear in "
                   "tau), got " +
                       detail::describe_value(v));
  ObjectReader r(ctx, v, path);
  const glm::dvec3 from = r.vec3("from");
  const glm::dvec3 to = r.vec3("to");
  r.finish();
  seg.from = scaled(ctx, r.path_of("from"), from, factor);
  seg.to = scaled(ctx, r.path_of("to"), to, factor);
  seg.linear = true;
}

relativity::AccelerationSegment read_segment(const Context& ctx, const Json& v, const std::string& path,
                                             const Units& u) {
  ObjectReader r(ctx, v, path);
  relativity::AccelerationSegment seg;
  const double duration = r.number("duration", Range::greater(0));
  const Json* a = r.find("acceleration");
  const Json* ag = r.find("acceleration_g");
  if (const Json* f = r.find("frame")) {
    const std::string frame = detail::read_choice(ctx, *f, r.path_of("frame"), {"ship", "world"});
    seg.frame = frame == "ship" ? relativity::AccelerationFrame::Ship : relativity::AccelerationFrame::World;
  }
  r.finish();
  seg.duration = scaled(ctx, r.path_of("duration"), duration, u.time);
  if ((a != nullptr) == (ag != nullptr))
    ctx.fail(path, std::string("expected exactly one of acceleration (in the file's units) or acceleration_g "
                               "(in units of g = 9.80665 m/s^2), got ") +
                       (a ? "both" : "neither"));
  if (a) {
    read_acceleration(ctx, *a, r.path_of("acceleration"), u.accel, seg);
  } else {
    if (u.length_m == 0.0)
      ctx.fail(r.path_of("acceleration_g"),
               "expected length_m (the scene unit in metres) at the top level to convert g into scene units, "
               "got no length_m");
    const double g =
        relativity::kStandardGravity * u.length_m / (relativity::kSpeedOfLight * relativity::kSpeedOfLight);
    read_acceleration(ctx, *ag, r.path_of("acceleration_g"), g, seg);
  }
  return seg;
}

void read_start(const Context& ctx, const Json& v, const std::string& path, const Units& u,
                relativity::AccelerationProfile& p) {
  ObjectReader r(ctx, v, path);
  const double tau = r.number("tau", Range::any(), 0.0);
  const double t = r.number("t", Range::any(), 0.0);
  const glm::dvec3 x = r.vec3("position", glm::dvec3(0.0));
  if (const Json* vel = r.find("velocity"))
    p.u0 = detail::parse_velocity(ctx, *vel, r.path_of("velocity")).proper_velocity();
  if (const Json* q = r.find("orientation")) {
    const std::string qp = r.path_of("orientation");
    if (!q->is_array() || q->size() != 4)
      ctx.fail(qp, "expected a unit quaternion [w, x, y, z] (body axes -> S' axes), got " +
                       detail::describe_value(*q));
    double c[4];
    for (size_t i = 0; i < 4; ++i)
      c[i] = detail::read_number(ctx, (*q)[i], detail::index_path(qp, i));
    const glm::dquat quat(c[0], c[1], c[2], c[3]);
    const double len = std::sqrt(glm::dot(quat, quat));
    if (!(std::abs(len - 1.0) <= 1e-6))
      ctx.fail(qp,
               "expected a unit quaternion (|q| = 1 within 1e-6), got |q| = " + detail::format_double(len));
    p.q0 = quat / len;
  }
  r.finish();
  p.tau0 = scaled(ctx, r.path_of("tau"), tau, u.time);
  p.t0 = scaled(ctx, r.path_of("t"), t, u.time);
  p.x0 = scaled(ctx, r.path_of("position"), x, u.length);
}

WorldlineProfile build(const std::string& text, const std::string& name) {
  const Json root = detail::parse_json_text(text, name);
  const Context ctx(name);
  if (!root.is_object())
    ctx.fail("", "expected a JSON object (a relray worldline profile), got " + detail::describe_value(root));
  ObjectReader r(ctx, root, "");
  detail::check_format_key(ctx, r, kWorldlineProfileFormat, "a relray worldline profile", false);

  Units u;
  if (const Json* un = r.find("units")) u.si = detail::read_choice(ctx, *un, "units", {"c=1", "SI"}) == "SI";
  u.length_m = r.number("length_m", Range::greater(0), 0.0);
  if (u.si) {
    if (u.length_m == 0.0)
      ctx.fail("length_m", "missing required key (expected the scene unit in metres, > 0: \"units\": \"SI\" "
                           "needs it to convert seconds and metres into scene units)");
    u.time = relativity::kSpeedOfLight / u.length_m;
    u.length = 1.0 / u.length_m;
    u.accel = u.length_m / (relativity::kSpeedOfLight * relativity::kSpeedOfLight);
  }

  WorldlineProfile out;
  relativity::AccelerationProfile& p = out.profile;
  if (const Json* s = r.find("start")) read_start(ctx, *s, "start", u, p);
  if (const Json* segs = r.require("segments", "an array of segments")) {
    detail::read_array(ctx, *segs, "segments", "segments");
    if (segs->empty()) ctx.fail("segments", "expected at least one segment, got an empty array");
    for (size_t i = 0; i < segs->size(); ++i)
      p.segments.push_back(read_segment(ctx, (*segs)[i], detail::index_path("segments", i), u));
  }
  if (const Json* rows = r.find("rows")) {
    ObjectReader rr(ctx, *rows, "rows");
    const Json* per = rr.find("per_tau");
    const Json* step = rr.find("step");
    rr.finish();
    if ((per != nullptr) == (step != nullptr))
      ctx.fail("rows",
               std::string("expected exactly one of per_tau (rows per unit of proper time) or step (the "
                           "proper time between rows), got ") +
                   (per ? "both" : "neither"));
    if (per) {
      const double n = detail::read_number(ctx, *per, "rows.per_tau", Range::greater(0));
      p.row_step = scaled(ctx, "rows.per_tau", 1.0 / n, u.time);
    } else {
      p.row_step =
          scaled(ctx, "rows.step", detail::read_number(ctx, *step, "rows.step", Range::greater(0)), u.time);
    }
    if (!(p.row_step > 0.0))
      ctx.fail(per ? "rows.per_tau" : "rows.step", "expected a row step > 0 in scene units");
  }
  p.tolerance = r.number("tolerance", Range::closed(1e-13, 1e-3), 1e-10);
  r.finish();
  out.si = u.si;
  out.length_m = u.length_m;
  out.time_unit = u.time;
  return out;
}

template <class F> WorldlineProfile guarded(const std::string& name, F&& f) {
  try {
    return f();
  } catch (const SceneError&) {
    throw;
  } catch (const Json::exception& e) {
    throw SceneError(name + ": internal error while reading the profile: " + e.what());
  }
}

} // namespace

WorldlineProfile load_worldline_profile_string(const std::string& text, const std::string& name) {
  return guarded(name, [&] { return build(text, name); });
}

WorldlineProfile load_worldline_profile_file(const std::filesystem::path& file) {
  // The readers' one file reader: regular files only (a FIFO or /dev/zero would block or
  // never end), at most kMaxInputFileBytes, checked while read.
  std::string bytes;
  if (const std::string err = util::read_text_file(file, kMaxInputFileBytes, bytes); !err.empty())
    throw SceneError(file.string() + ": cannot open the worldline profile: " + err);
  return load_worldline_profile_string(bytes, file.string());
}

} // namespace relray::scene
