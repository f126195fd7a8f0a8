// Equidistant fisheye projection (docs/conventions.md): the angle from forward grows
// linearly with the distance from the image centre, over an image circle inscribed in the
// image; fov_deg (up to 360) is the full angle across the circle's diameter.
#pragma once

#include "relray/camera/projection.h"

namespace relray::camera {

class FisheyeProjection final : public Projection {
public:
  explicit FisheyeProjection(const scene::CameraDesc& desc);
  // With (dx, dy) = (x - W/2, H/2 - y) / R, R = min(W, H) / 2 and r = |(dx, dy)|: no ray
  // for r > 1 (outside the circle); else the angle from forward is theta = r fov / 2 and
  // the direction (sin theta dx / r, sin theta dy / r, cos theta) (forward at r = 0).
  std::optional<glm::dvec3> direction(double x, double y) const override;
  std::string describe() const override;
  std::string model() const override { return "fisheye"; }
  std::vector<ProjectionParameter> parameters() const override;
  std::string pixel_convention() const override;

private:
  double half_fov_rad_, fov_deg_;
};

} // namespace relray::camera
