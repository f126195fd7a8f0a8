#include "relray/camera/pinhole.h"

#include <cmath>
#include <numbers>
#include <sstream>

namespace relray::camera {

PinholeProjection::PinholeProjection(const scene::CameraDesc& d)
    : Projection(d.width, d.height), fov_deg_(d.fov_deg), fov_axis_(d.fov_axis) {
  const double t = std::tan(0.5 * d.fov_deg * std::numbers::pi / 180.0);
  const double aspect = double(d.width) / double(d.height);
  if (d.fov_axis == 'y') {
    tan_half_y_ = t;
    tan_half_x_ = t * aspect;
  } else {
    tan_half_x_ = t;
    tan_half_y_ = t / aspect;
  }
}

std::optional<glm::dvec3> PinholeProjection::direction(double x, double y) const {
  const double sx = (2.0 * x / double(width()) - 1.0) * tan_half_x_;
  const double sy = (1.0 - 2.0 * y / double(height())) * tan_half_y_;
  return glm::dvec3(sx, sy, 1.0);
}

void PinholeProjection::directions(std::span<const double> x, std::span<const double> y,
                                   std::span<glm::dvec3> out, std::span<char> has_ray) const {
  // direction()'s arithmetic, in one loop over the batch.
  const double w = double(width()), h = double(height());
  for (size_t i = 0; i < x.size(); ++i) {
    const double sx = (2.0 * x[i] / w - 1.0) * tan_half_x_;
    const double sy = (1.0 - 2.0 * y[i] / h) * tan_half_y_;
    out[i] = glm::dvec3(sx, sy, 1.0);
    has_ray[i] = 1;
  }
}

std::string PinholeProjection::describe() const {
  std::ostringstream s;
  s << "pinhole " << width() << "x" << height() << ", fov " << fov_deg_ << " deg (" << fov_axis_ << " axis)";
  return s.str();
}

std::vector<ProjectionParameter> PinholeProjection::parameters() const {
  return {{"fov_deg", fov_deg_}, {"fov_axis", std::string(1, fov_axis_)}};
}

std::string PinholeProjection::pixel_convention() const {
  return "pixel (i, j) from the top-left, centre at (i + 0.5, j + 0.5); box filter; "
         "image +x = forward x up, +y = up";
}

} // namespace relray::camera
