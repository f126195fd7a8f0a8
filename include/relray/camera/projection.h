// Projections: film position -> viewing direction in the camera's own axes (docs/camera.md).
//
// Camera axes: +x right, +y up, +z forward (the direction the camera looks). Pixel (i, j)
// counts from the top-left and its centre is at (i + 0.5, j + 0.5). A projection knows
// nothing of where the camera is or how it moves: camera::Observer turns its directions
// into S' and then into world rays. A projection may have no ray for a film point (a
// fisheye corner): it then returns std::nullopt, and the film counts the sample as black and
// out of the pixel's coverage (the alpha channel, docs/outputs.md).
//
// Adding a projection is one file: a class deriving from Projection plus one entry in the
// model table of projection.cpp (tests may also pass their own Projection to
// render::render_frame directly).
#pragma once

#include "relray/scene/scene.h"

#include <glm/vec3.hpp>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

namespace relray::camera {

// One parameter of a projection for the output metadata ("fov_deg" = 90).
struct ProjectionParameter {
  std::string name;
  std::variant<double, std::string> value;
};

class Projection {
public:
  virtual ~Projection() = default;
  // Viewing direction through the film point (x, y), in pixels from the top-left corner,
  // in camera axes. Need not be unit: Observer::to_frame normalises after rotating, so that
  // the direction is rounded once. std::nullopt: no ray through this point.
  virtual std::optional<glm::dvec3> direction(double x, double y) const = 0;
  // The same for many film points (the render loop's batches): has_ray[i] = 1 and
  // out[i] = *direction(x[i], y[i]) where there is a ray, has_ray[i] = 0 where not; the
  // same numbers. One virtual call per batch: the default loops over direction(), a
  // projection may override it with one loop the compiler can vectorise. Equal sizes.
  virtual void directions(std::span<const double> x, std::span<const double> y, std::span<glm::dvec3> out,
                          std::span<char> has_ray) const;
  // "pinhole 640x360, fov 100 deg (x axis)".
  virtual std::string describe() const = 0;
  virtual std::string model() const = 0;
  virtual std::vector<ProjectionParameter> parameters() const = 0;
  // How film points map to directions, for the metadata.
  virtual std::string pixel_convention() const = 0;
  int width() const { return width_; }
  int height() const { return height_; }

protected:
  Projection(int w, int h) : width_(w), height_(h) {}

private:
  int width_, height_;
};

// The projection named by desc.model; throws std::invalid_argument for an unknown one.
std::unique_ptr<const Projection> make_projection(const scene::CameraDesc& desc);

} // namespace relray::camera
