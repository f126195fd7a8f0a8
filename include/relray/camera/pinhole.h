// Perspective pinhole projection (docs/camera.md): fov_deg spans the image width
// (fov_axis 'x') or height ('y'); pixels are square.
#pragma once

#include "relray/camera/projection.h"

namespace relray::camera {

class PinholeProjection final : public Projection {
public:
  explicit PinholeProjection(const scene::CameraDesc& desc);
  // (sx, sy, 1) with sx, sy the film point's offsets on the plane at unit distance.
  std::optional<glm::dvec3> direction(double x, double y) const override;
  void directions(std::span<const double> x, std::span<const double> y, std::span<glm::dvec3> out,
                  std::span<char> has_ray) const override;
  std::string describe() const override;
  std::string model() const override { return "pinhole"; }
  std::vector<ProjectionParameter> parameters() const override;
  std::string pixel_convention() const override;

private:
  double tan_half_x_, tan_half_y_;
  double fov_deg_;
  char fov_axis_;
};

} // namespace relray::camera
