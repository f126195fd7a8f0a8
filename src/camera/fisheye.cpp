#include "relray/camera/fisheye.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace relray::camera {

FisheyeProjection::FisheyeProjection(const scene::CameraDesc& d)
    : Projection(d.width, d.height), half_fov_rad_(0.5 * d.fov_deg * std::numbers::pi / 180.0),
      fov_deg_(d.fov_deg) {}

std::optional<glm::dvec3> FisheyeProjection::direction(double x, double y) const {
  const double radius = 0.5 * double(std::min(width(), height()));
  const double dx = (x - 0.5 * double(width())) / radius, dy = (0.5 * double(height()) - y) / radius;
  const double r = std::hypot(dx, dy);
  if (r > 1.0) return std::nullopt;
  if (r == 0.0) return glm::dvec3(0.0, 0.0, 1.0);
  const double theta = r * half_fov_rad_;
  // sin(theta) / r stays accurate as r -> 0 (theta / r = half_fov).
  const double s = std::sin(theta) / r;
  return glm::dvec3(s * dx, s * dy, std::cos(theta));
}

std::string FisheyeProjection::describe() const {
  std::ostringstream s;
  s << "fisheye " << width() << "x" << height() << ", equidistant, fov " << fov_deg_
    << " deg across the inscribed circle";
  return s.str();
}

std::vector<ProjectionParameter> FisheyeProjection::parameters() const { return {{"fov_deg", fov_deg_}}; }

std::string FisheyeProjection::pixel_convention() const {
  return "pixel (i, j) from the top-left, centre at (i + 0.5, j + 0.5); box filter; circle of radius min(W, H)/2 "
         "about the image centre, angle from forward = (distance / radius) fov/2, image +x = forward x up, "
         "+y = up; no ray outside the circle";
}

} // namespace relray::camera
