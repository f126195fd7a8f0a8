// Camera models in the observer frame S' (docs/camera.md conventions):
// the camera looks along `forward`; image +x is forward x up (right), image +y is up;
// pixel (i, j) counts from the top-left and its centre is at (i + 0.5, j + 0.5).
// Directions returned are unit viewing directions d' in S' (from the eye outward).
#pragma once

#include "relray/scene/scene.h"

#include <glm/vec3.hpp>
#include <memory>
#include <string>

namespace relray::camera {

class Camera {
public:
  virtual ~Camera() = default;
  // Viewing direction through the film point (x, y), in pixels from the top-left corner.
  virtual glm::dvec3 direction(double x, double y) const = 0;
  virtual std::string describe() const = 0;
  int width() const { return width_; }
  int height() const { return height_; }

protected:
  Camera(int w, int h) : width_(w), height_(h) {}

private:
  int width_, height_;
};

// Perspective pinhole. fov_deg spans the image width (fov_axis 'x') or height ('y');
// pixels are square.
class PinholeCamera final : public Camera {
public:
  explicit PinholeCamera(const scene::CameraDesc& desc);
  glm::dvec3 direction(double x, double y) const override;
  std::string describe() const override;

  const glm::dvec3& forward() const { return forward_; }
  const glm::dvec3& right() const { return right_; }
  const glm::dvec3& up() const { return up_; }

private:
  glm::dvec3 forward_, right_, up_;
  double tan_half_x_, tan_half_y_;
  double fov_deg_;
  char fov_axis_;
};

// The camera model named by desc.model; throws std::invalid_argument for an unknown one.
std::unique_ptr<Camera> make_camera(const scene::CameraDesc& desc);

} // namespace relray::camera
