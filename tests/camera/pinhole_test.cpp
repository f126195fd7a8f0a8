// The pinhole convention of docs/camera.md: the centre looks along forward, image +x is
// forward x up, +y is up, fov_deg spans the width (or the height with fov_axis "y").
#include "relray/camera/observer.h"
#include "relray/camera/pinhole.h"

#include <cmath>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <numbers>

namespace relray::camera {
namespace {

scene::CameraDesc desc(int w, int h, double fov, char axis = 'x') {
  scene::CameraDesc d;
  d.width = w;
  d.height = h;
  d.fov_deg = fov;
  d.fov_axis = axis;
  d.forward = {0, 0, 1};
  d.up = {0, 1, 0};
  return d;
}

// The S' viewing direction of the scene camera: the pinhole's camera-axes direction turned
// by the observer's orientation, as the renderer composes them.
struct PinholeCamera {
  explicit PinholeCamera(const scene::CameraDesc& d) : observer(Observer::from_camera(d)), projection(d) {}
  glm::dvec3 direction(double x, double y) const { return observer.to_frame(*projection.direction(x, y)); }
  const glm::dvec3& forward() const { return observer.forward(); }
  const glm::dvec3& right() const { return observer.right(); }
  const glm::dvec3& up() const { return observer.up(); }
  Observer observer;
  PinholeProjection projection;
};

double angle(const glm::dvec3& a, const glm::dvec3& b) {
  return std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0));
}

TEST(Pinhole, CentreLooksForward) {
  const PinholeCamera c(desc(100, 50, 60));
  const glm::dvec3 d = c.direction(50, 25);
  EXPECT_NEAR(d.z, 1.0, 1e-15);
}

TEST(Pinhole, RightIsForwardCrossUp) {
  const PinholeCamera c(desc(100, 50, 60));
  // forward x up = z x y = -x: the right edge looks toward -x, the top toward +y.
  EXPECT_LT(c.direction(100, 25).x, 0.0);
  EXPECT_GT(c.direction(50, 0).y, 0.0);
  EXPECT_NEAR(glm::dot(c.right(), glm::cross(c.forward(), c.up())), 1.0, 1e-15);
}

TEST(Pinhole, HorizontalFieldOfView) {
  const PinholeCamera c(desc(200, 100, 90));
  EXPECT_NEAR(angle(c.direction(0, 50), c.direction(200, 50)), std::numbers::pi / 2, 1e-12);
  // Square pixels: the vertical extent is tan-scaled by the aspect ratio.
  EXPECT_NEAR(std::tan(0.5 * angle(c.direction(100, 0), c.direction(100, 100))), 0.5, 1e-12);
}

TEST(Pinhole, VerticalFieldOfView) {
  const PinholeCamera c(desc(200, 100, 40, 'y'));
  EXPECT_NEAR(angle(c.direction(100, 0), c.direction(100, 100)), 40 * std::numbers::pi / 180, 1e-12);
}

TEST(Pinhole, UpIsOrthogonalised) {
  scene::CameraDesc d = desc(10, 10, 50);
  d.forward = glm::normalize(glm::dvec3(0, 1, 1));
  d.up = {0, 1, 0};
  const PinholeCamera c(d);
  EXPECT_NEAR(glm::dot(c.up(), c.forward()), 0.0, 1e-15);
  EXPECT_NEAR(glm::length(c.up()), 1.0, 1e-15);
}

TEST(Pinhole, UnknownModelIsAnError) {
  scene::CameraDesc d = desc(10, 10, 50);
  d.model = "orthographic";
  EXPECT_THROW(make_projection(d), std::invalid_argument);
}

} // namespace
} // namespace relray::camera
