#include "relray/camera/camera.h"

#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace relray::camera {

PinholeCamera::PinholeCamera(const scene::CameraDesc& d)
    : Camera(d.width, d.height), fov_deg_(d.fov_deg), fov_axis_(d.fov_axis) {
  forward_ = glm::normalize(d.forward);
  // Gram-Schmidt: `up` need only be roughly up; the loader rejects up parallel to forward.
  up_ = glm::normalize(d.up - glm::dot(d.up, forward_) * forward_);
  right_ = glm::cross(forward_, up_);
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

glm::dvec3 PinholeCamera::direction(double x, double y) const {
  const double sx = (2.0 * x / double(width()) - 1.0) * tan_half_x_;
  const double sy = (1.0 - 2.0 * y / double(height())) * tan_half_y_;
  return glm::normalize(forward_ + sx * right_ + sy * up_);
}

std::string PinholeCamera::describe() const {
  std::ostringstream s;
  s << "pinhole " << width() << "x" << height() << ", fov " << fov_deg_ << " deg (" << fov_axis_ << " axis)";
  return s.str();
}

std::unique_ptr<Camera> make_camera(const scene::CameraDesc& desc) {
  if (desc.model == "pinhole") return std::make_unique<PinholeCamera>(desc);
  throw std::invalid_argument("unknown camera model '" + desc.model + "' (available: pinhole)");
}

} // namespace relray::camera
