// Observer::to_world over a batch (the render loop's primary-ray step: camera axes to S'
// to S in one pass) gives exactly what the two steps give one direction at a time:
// to_frame, then the inverse aberration (docs/physics.md section 2), bit for bit, in the
// fast lanes and in those that fall back to the scaled kernel.
#include "relray/camera/observer.h"

#include <cstring>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <random>
#include <vector>

namespace relray::camera {
namespace {

using relativity::Velocity;

void expect_same_bits(const glm::dvec3& a, const glm::dvec3& b, const char* what, size_t i) {
  EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << what << " " << i << ": " << a.x << " " << a.y << " " << a.z
                                              << " vs " << b.x << " " << b.y << " " << b.z;
}

TEST(ObserverBatch, ToWorldEqualsToFrameThenAberrationOneAtATime) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g;
  const glm::dvec3 z(0, 0, 1);
  // Rest, moderate and extreme rapidities (beyond ~345 the lanes with D >= 1e150 take the
  // scaled kernel, the others stay fast), along the view and oblique to it.
  for (const double eta : {0.0, 0.3, 1.0, 5.0, 19.0, 300.0, 400.0, 700.0})
    for (const glm::dvec3& n : {z, glm::normalize(glm::dvec3(0.3, -0.2, 1.0))}) {
      const Observer obs(0.0, glm::dvec3(1, 2, 3), Velocity::from_rapidity(eta, n),
                         glm::normalize(glm::dvec3(0.1, -0.1, 1.0)), glm::dvec3(0, 1, 0));
      const Observer ahead(0.0, glm::dvec3(0.0), Velocity::from_rapidity(eta, n), n, glm::dvec3(0, 1, 0));
      for (const Observer* o : {&obs, &ahead}) {
        std::vector<glm::dvec3> local;
        for (int i = 0; i < 300; ++i) // any length: the pinhole's (sx, sy, 1) is not unit
          local.emplace_back(g(rng), g(rng), 1.0 + std::abs(g(rng)));
        // Straight ahead: for the observer looking along n this is n itself (d - n = 0,
        // a lane of the scaled kernel); and a lane within 1e-150 of it.
        local.emplace_back(0.0, 0.0, 1.0);
        local.emplace_back(1e-150, 0.0, 1.0);
        std::vector<glm::dvec3> world(local.size());
        std::vector<double> D(local.size());
        o->to_world(local, world, D);
        for (size_t i = 0; i < local.size(); ++i) {
          const relativity::AberratedDirection one = o->aberration().to_world(o->to_frame(local[i]));
          expect_same_bits(world[i], one.direction, "direction", i);
          EXPECT_EQ(std::memcmp(&D[i], &one.doppler, sizeof D[i]), 0) << "eta " << eta << " lane " << i;
          EXPECT_NEAR(glm::length(world[i]), 1.0, 4e-16) << "eta " << eta << " lane " << i;
          EXPECT_GT(D[i], 0.0);
        }
        // And the same as the two batch steps the loop used to take.
        std::vector<glm::dvec3> frame = local, world2(local.size());
        std::vector<double> D2(local.size());
        o->to_frame(frame);
        o->aberration().to_world(frame, world2, D2);
        for (size_t i = 0; i < local.size(); ++i) {
          expect_same_bits(world[i], world2[i], "two-step direction", i);
          EXPECT_EQ(std::memcmp(&D[i], &D2[i], sizeof D[i]), 0) << "eta " << eta << " lane " << i;
        }
      }
    }
}

} // namespace
} // namespace relray::camera
