// The equirect and fisheye projections against their conventions (docs/conventions.md),
// written here from the documented formulas: longitude/latitude of the equirect, angle
// from forward linear in the radius for the equidistant fisheye, no ray outside its circle.
#include "relray/camera/projection.h"

#include <cmath>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <numbers>

namespace relray::camera {
namespace {

constexpr double kPi = std::numbers::pi;

scene::CameraDesc desc(const char* model, int w, int h, double fov = 180.0) {
  scene::CameraDesc d;
  d.model = model;
  d.width = w;
  d.height = h;
  d.fov_deg = fov;
  return d;
}

double angle(const glm::dvec3& a, const glm::dvec3& b) {
  // atan2 of |a x b| and a.b keeps full precision near 0 and pi.
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

TEST(Equirect, LongitudeAndLatitudeFollowTheConvention) {
  const auto p = make_projection(desc("equirect", 360, 180));
  EXPECT_EQ(p->model(), "equirect");
  // Every film point has a ray, of unit length.
  for (int j = 0; j <= 180; j += 15)
    for (int i = 0; i <= 360; i += 15) {
      const auto d = p->direction(i, j);
      ASSERT_TRUE(d);
      EXPECT_NEAR(glm::length(*d), 1.0, 1e-15);
      // Latitude: the angle above the x-z plane; longitude: the angle from forward, positive
      // towards +x (right), in the x-z plane.
      const double lat = kPi * (0.5 - j / 180.0), lon = 2.0 * kPi * (i / 360.0 - 0.5);
      EXPECT_NEAR(std::asin(d->y), lat, 1e-12) << i << "," << j;
      if (std::abs(std::cos(lat)) > 1e-9 && i % 360 != 0) {
        EXPECT_NEAR(std::atan2(d->x, d->z), lon, 1e-12) << i;
      }
    }
  // The image centre looks forward, the top edge up, the left and right edges backward,
  // the quarter points left and right.
  EXPECT_NEAR(angle(*p->direction(180, 90), {0, 0, 1}), 0.0, 1e-15);
  EXPECT_NEAR(angle(*p->direction(100, 0), {0, 1, 0}), 0.0, 1e-15);
  EXPECT_NEAR(angle(*p->direction(0, 90), {0, 0, -1}), 0.0, 1e-15);
  EXPECT_NEAR(angle(*p->direction(360, 90), {0, 0, -1}), 0.0, 1e-15);
  EXPECT_NEAR(angle(*p->direction(270, 90), {1, 0, 0}), 0.0, 1e-15);
  EXPECT_NEAR(angle(*p->direction(90, 90), {-1, 0, 0}), 0.0, 1e-15);
}

TEST(Equirect, PixelsCoverTheSphereOnce) {
  // The solid angle of the pixels, cos(lat) dlon dlat summed over a fine midpoint grid,
  // is 4 pi: the projection covers the whole sky, each direction once.
  const int W = 720, H = 360;
  const auto p = make_projection(desc("equirect", W, H));
  double omega = 0.0;
  for (int j = 0; j < H; ++j) {
    const auto d = p->direction(0.5, j + 0.5);
    omega += W * std::sqrt(d->x * d->x + d->z * d->z) * (2.0 * kPi / W) * (kPi / H);
  }
  EXPECT_NEAR(omega, 4.0 * kPi, 4.0 * kPi * 2e-5);
}

TEST(Fisheye, AngleFromForwardIsLinearInTheRadius) {
  for (const double fov : {60.0, 180.0, 270.0, 360.0}) {
    const int W = 200, H = 120; // the circle: radius 60 about (100, 60)
    const auto p = make_projection(desc("fisheye", W, H, fov));
    EXPECT_EQ(p->model(), "fisheye");
    for (double r = 0.0; r <= 60.0; r += 7.5)
      for (double psi = 0.0; psi < 2.0 * kPi; psi += 0.7) {
        const double x = 100.0 + r * std::cos(psi), y = 60.0 - r * std::sin(psi);
        const auto d = p->direction(x, y);
        ASSERT_TRUE(d) << r;
        EXPECT_NEAR(glm::length(*d), 1.0, 1e-15);
        const double theta = (r / 60.0) * 0.5 * fov * kPi / 180.0;
        EXPECT_NEAR(angle(*d, {0, 0, 1}), theta, 1e-12) << fov << " " << r;
        // The azimuth about forward is the film point's, +x right and +y up.
        if (r > 0.0 && std::sin(theta) > 1e-6) {
          EXPECT_NEAR(std::remainder(std::atan2(d->y, d->x) - psi, 2 * kPi), 0.0, 1e-12);
        }
      }
    // Outside the circle there is no ray: corners, and just beyond the rim.
    EXPECT_FALSE(p->direction(0.5, 0.5));
    EXPECT_FALSE(p->direction(199.5, 119.5));
    EXPECT_FALSE(p->direction(100.0 + 60.001, 60.0));
    EXPECT_FALSE(p->direction(100.0, 60.0 - 60.001));
    EXPECT_TRUE(p->direction(100.0 + 60.0, 60.0));
  }
  // At 360 degrees the rim looks backward.
  const auto p = make_projection(desc("fisheye", 100, 100, 360.0));
  EXPECT_NEAR(angle(*p->direction(100.0, 50.0), {0, 0, -1}), 0.0, 1e-12);
}

TEST(Projection, UnknownModelNamesTheAvailableOnes) {
  try {
    make_projection(desc("orthographic", 4, 4));
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "unknown camera model 'orthographic' (available: pinhole, equirect, fisheye)");
  }
}

} // namespace
} // namespace relray::camera
