// The moving observer: where and when it is, how fast it moves and where it looks.
//
// An Observer is an event (ct, x) in the world frame S, a velocity (stored as a rapidity,
// docs/physics.md section 1) and an orientation: the rotation from the camera's axes
// (+x right, +y up, +z forward; camera/projection.h) to the axes of S', the observer's
// rest frame, whose axes are the boost-aligned world axes (docs/camera.md). It carries
// the aberration constants of its velocity, so that turning a projection's direction into
// a world ray costs a rotation and the stable inverse aberration of docs/physics.md
// section 2 (the paper's eq. 1-4).
//
// Made from the scene's camera description today (from_camera); a worldline sample gives
// the same four things for each frame of an animation.
#pragma once

#include "relray/relativity/aberration.h"
#include "relray/relativity/velocity.h"
#include "relray/scene/scene.h"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <span>

namespace relray::camera {

class Observer {
public:
  // forward and up in S' (up need only be roughly up: it is orthogonalised against
  // forward, Gram-Schmidt); right = forward x up.
  Observer(double time, const glm::dvec3& position, const relativity::Velocity& velocity,
           const glm::dvec3& forward, const glm::dvec3& up);
  static Observer from_camera(const scene::CameraDesc& camera);

  double time() const { return time_; }                    // ct of the event in S
  const glm::dvec3& position() const { return position_; } // spatial event in S
  const relativity::Velocity& velocity() const { return velocity_; }
  const relativity::Aberration& aberration() const { return aberration_; }
  bool at_rest() const { return velocity_.at_rest(); }
  const glm::dvec3& forward() const { return forward_; }
  const glm::dvec3& right() const { return right_; }
  const glm::dvec3& up() const { return up_; }

  // A camera-axes direction (any length) as a unit direction in S'. Inline: the render
  // loop calls it once per sample. The columns (right, up, forward) are applied in this
  // order, so that a pinhole's (sx, sy, 1) becomes forward + sx right + sy up with one
  // rounding per operation.
  glm::dvec3 to_frame(const glm::dvec3& d) const {
    glm::dvec3 r;
    axes().to_frame(d.x, d.y, d.z, r.x, r.y, r.z);
    return r;
  }
  // The same in place over a batch, in one loop (bit for bit).
  void to_frame(std::span<glm::dvec3> d) const;
  // Camera-axes directions straight to world directions and their D: to_frame followed by
  // the inverse aberration (relativity::Aberration's batch), bit for bit, in one pass.
  void to_world(std::span<const glm::dvec3> camera_dirs, std::span<glm::dvec3> world,
                std::span<double> doppler) const {
    aberration_.to_world(camera_dirs, axes(), world, doppler);
  }
  relativity::Aberration::Axes axes() const { return {right_, up_, forward_}; }

private:
  double time_;
  glm::dvec3 position_;
  relativity::Velocity velocity_;
  relativity::Aberration aberration_;
  glm::dvec3 forward_, right_, up_;
};

} // namespace relray::camera
