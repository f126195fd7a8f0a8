// The camera section and the observer velocity.
#include "sections.h"

#include "relray/scene/limits.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <iterator>

namespace relray::scene::detail {

void replace_speed_keys(const std::string& parent_path, const std::string& key, const Json& value,
                        Json& parent) {
  if (parent_path != "camera.velocity" ||
      std::find(std::begin(kSpeedKeys), std::end(kSpeedKeys), key) == std::end(kSpeedKeys))
    return;
  for (const char* k : kSpeedKeys)
    if (key != k) parent.erase(k);
  if (key == "proper_velocity" && value.is_array()) parent.erase("direction");
}

namespace {

// "beta, gamma, rapidity, proper_velocity".
std::string speed_key_list() {
  std::string list;
  for (const char* k : kSpeedKeys)
    list += (list.empty() ? "" : ", ") + std::string(k);
  return list;
}

relativity::Velocity read_velocity(ObjectReader& r) {
  const Context& ctx = r.ctx();
  std::vector<std::string> given;
  for (const char* k : kSpeedKeys)
    if (r.has(k)) given.emplace_back(k);
  if (given.size() != 1) {
    std::string found = given.empty() ? "none" : "";
    for (const std::string& g : given)
      found += (found.empty() ? "" : ", ") + g;
    ctx.fail(r.path(), "expected exactly one of " + speed_key_list() + ", got " + found);
  }
  const std::string& key = given.front();
  const std::string key_p = r.path_of(key);
  const Json& speed = *r.find(key);
  const Json* direction = r.find("direction");

  try {
    // The vector form carries its own direction.
    if (key == "proper_velocity" && speed.is_array()) {
      if (direction)
        ctx.fail(r.path_of("direction"),
                 "must not be given when proper_velocity is a vector (the vector is the direction)");
      return relativity::Velocity::from_proper_velocity_vector(read_vec3(ctx, speed, key_p));
    }

    const double value = read_number(ctx, speed, key_p);
    const auto make = [&](const glm::dvec3& dir) {
      if (key == "beta") return relativity::Velocity::from_beta(value, dir);
      if (key == "gamma") return relativity::Velocity::from_gamma(value, dir);
      if (key == "rapidity") return relativity::Velocity::from_rapidity(value, dir);
      return relativity::Velocity::from_proper_velocity(value, dir);
    };
    // Check the speed on its own first, so that beta = 1 is reported as such even when
    // the direction is missing too.
    const relativity::Velocity probe = make(glm::dvec3(0, 0, 1));
    if (direction) return make(read_direction(ctx, *direction, r.path_of("direction")));
    // At rest (beta = 0, gamma = 1, ...) the direction does not matter and may be left out.
    if (probe.at_rest()) return relativity::Velocity();
    ctx.fail(
        r.path_of("direction"),
        "missing required key (expected a non-zero direction [x, y, z] of the motion; it may be left out "
        "only at rest)");
  } catch (const relativity::VelocityError& e) {
    // Directions are validated by read_direction, so what is left is the speed value.
    ctx.fail(key_p, e.what());
  }
}

} // namespace

relativity::Velocity parse_velocity(const Context& ctx, const Json& v, const std::string& path) {
  ObjectReader r(ctx, v, path);
  const relativity::Velocity velocity = read_velocity(r);
  r.finish();
  return velocity;
}

CameraDesc parse_camera(const Context& ctx, const Json& v, const std::string& path) {
  ObjectReader r(ctx, v, path);
  CameraDesc cam;

  // The projections of camera/projection.cpp (docs/conventions.md); the scene module sits
  // below camera, so the names and their parameter rules are checked here.
  if (const Json* m = r.find("model"))
    cam.model = read_choice(ctx, *m, r.path_of("model"), {"pinhole", "equirect", "fisheye"});
  if (cam.model == "equirect") {
    // Always the full sky: a field of view would be ignored, so it is an error.
    for (const char* k : {"fov_deg", "fov_axis"})
      if (r.has(k))
        ctx.fail(r.path_of(k),
                 "the equirect camera always covers the full sky (360 x 180 deg); remove " + std::string(k));
  } else if (cam.model == "fisheye") {
    // Equidistant: up to the whole sphere (360 deg) across the inscribed circle.
    cam.fov_deg = r.number("fov_deg", Range{0.0, 360.0, true, false}, 180.0);
    if (r.has("fov_axis"))
      ctx.fail(r.path_of("fov_axis"), "the fisheye's fov_deg spans its inscribed circle; remove fov_axis");
  } else {
    cam.fov_deg = r.number("fov_deg", Range::open(0, 180), 60.0);
    if (const Json* a = r.find("fov_axis"))
      cam.fov_axis = read_choice(ctx, *a, r.path_of("fov_axis"), {"x", "y"})[0];
  }

  // Both sides are bounded so that width * height (and per-pixel buffers) fit easily.
  const std::string res_p = r.path_of("resolution");
  if (const Json* res = r.require("resolution", "[width, height] in pixels")) {
    if (!res->is_array() || res->size() != 2)
      ctx.fail(res_p, "expected [width, height] (two integers >= 1), got " + describe_value(*res));
    cam.width = int(read_integer(ctx, (*res)[0], index_path(res_p, 0), 1, 65536));
    cam.height = int(read_integer(ctx, (*res)[1], index_path(res_p, 1), 1, 65536));
    if ((long long)cam.width * cam.height > kMaxPixels)
      ctx.fail(res_p, "expected at most " + std::to_string(kMaxPixels) + " pixels (8192 x 8192), got " +
                          std::to_string(cam.width) + " x " + std::to_string(cam.height));
  }

  cam.position = r.position("position", glm::dvec3(0.0));
  cam.time = r.number("time", Range::any(), 0.0);
  cam.forward = r.direction("forward", glm::dvec3(0, 0, 1));
  const glm::dvec3 up = r.direction("up", glm::dvec3(0, 1, 0));
  // Orthogonalise up against forward; a (nearly) parallel up leaves the image's
  // orientation undefined.
  const glm::dvec3 up_perp = up - glm::dot(up, cam.forward) * cam.forward;
  if (glm::length(up_perp) < 1e-9) {
    const std::string forward_text = r.has("forward") ? r.find("forward")->dump() : "[0, 0, 1] (the default)";
    const std::string up_text = r.has("up") ? r.find("up")->dump() : "[0, 1, 0] (the default)";
    ctx.fail(r.has("up") ? r.path_of("up") : r.path_of("forward"),
             "expected up not parallel to forward " + forward_text + ", got up " + up_text);
  }
  cam.up = glm::normalize(up_perp);

  if (const Json* vel = r.find("velocity")) cam.velocity = parse_velocity(ctx, *vel, r.path_of("velocity"));
  r.finish();
  return cam;
}

} // namespace relray::scene::detail
