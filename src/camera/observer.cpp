#include "relray/camera/observer.h"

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

} // namespace relray::camera
