#include "relray/camera/equirect.h"

#include <cmath>
#include <numbers>
#include <sstream>

namespace relray::camera {

EquirectProjection::EquirectProjection(const scene::CameraDesc& d) : Projection(d.width, d.height) {}

std::optional<glm::dvec3> EquirectProjection::direction(double x, double y) const {
  const double phi = 2.0 * std::numbers::pi * (x / double(width()) - 0.5);
  const double theta = std::numbers::pi * (0.5 - y / double(height()));
  const double c = std::cos(theta);
  return glm::dvec3(c * std::sin(phi), std::sin(theta), c * std::cos(phi));
}

std::string EquirectProjection::describe() const {
  std::ostringstream s;
  s << "equirect " << width() << "x" << height() << ", full sky (longitude 360 deg across, latitude 180 deg down)";
  return s.str();
}

std::string EquirectProjection::pixel_convention() const {
  return "pixel (i, j) from the top-left, centre at (i + 0.5, j + 0.5); box filter in (x, y); "
         "longitude 2 pi (x/W - 1/2) from forward, positive towards right; latitude pi (1/2 - y/H), +pi/2 = up";
}

} // namespace relray::camera
