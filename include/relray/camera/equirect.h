// Equirectangular full-sky projection (docs/conventions.md): longitude across the image
// width, latitude down its height, about the camera's axes (+x right, +y up, +z forward).
#pragma once

#include "relray/camera/projection.h"

namespace relray::camera {

class EquirectProjection final : public Projection {
public:
  explicit EquirectProjection(const scene::CameraDesc& desc);
  // Longitude phi = 2 pi (x / W - 1/2), 0 at the image's centre column (forward), positive
  // to the right; latitude theta = pi (1/2 - y / H), +pi/2 at the top edge (up). The
  // direction is (cos theta sin phi, sin theta, cos theta cos phi): every film point has one.
  std::optional<glm::dvec3> direction(double x, double y) const override;
  std::string describe() const override;
  std::string model() const override { return "equirect"; }
  std::vector<ProjectionParameter> parameters() const override { return {}; }
  std::string pixel_convention() const override;
};

} // namespace relray::camera
