#include "relray/camera/observer.h"

#include <algorithm>

#include <cmath>
#include <glm/geometric.hpp>

namespace relray::camera {

Observer::Observer(double time, const glm::dvec3& position, const relativity::Velocity& velocity,
                   const glm::dvec3& forward, const glm::dvec3& up)
    : time_(time), position_(position), velocity_(velocity), aberration_(velocity) {
  forward_ = glm::normalize(forward);
  // Gram-Schmidt: the loader rejects up parallel to forward.
  up_ = glm::normalize(up - glm::dot(up, forward_) * forward_);
  right_ = glm::cross(forward_, up_);
}

Observer Observer::from_camera(const scene::CameraDesc& c) {
  return Observer(c.time, c.position, c.velocity, c.forward, c.up);
}

void Observer::to_frame(std::span<glm::dvec3> d) const {
  const relativity::Aberration::Axes a = axes();
  // In chunks of plain arrays, so that the loop runs in SIMD lanes.
  constexpr size_t kChunk = 64;
  for (size_t base = 0; base < d.size(); base += kChunk) {
    const size_t m = std::min(kChunk, d.size() - base);
    double x[kChunk], y[kChunk], z[kChunk];
    for (size_t i = 0; i < m; ++i) {
      x[i] = d[base + i].x;
      y[i] = d[base + i].y;
      z[i] = d[base + i].z;
    }
    for (size_t i = 0; i < m; ++i)
      a.to_frame(x[i], y[i], z[i], x[i], y[i], z[i]);
    for (size_t i = 0; i < m; ++i)
      d[base + i] = glm::dvec3(x[i], y[i], z[i]);
  }
}

} // namespace relray::camera
