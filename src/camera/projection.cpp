#include "relray/camera/projection.h"

#include "relray/camera/equirect.h"
#include "relray/camera/fisheye.h"
#include "relray/camera/pinhole.h"

#include <functional>
#include <stdexcept>

namespace relray::camera {

void Projection::directions(std::span<const double> x, std::span<const double> y, std::span<glm::dvec3> out,
                            std::span<char> has_ray) const {
  for (size_t i = 0; i < x.size(); ++i) {
    const std::optional<glm::dvec3> d = direction(x[i], y[i]);
    has_ray[i] = d ? 1 : 0;
    if (d) out[i] = *d;
  }
}

namespace {

// The one table of projection models: a new projection adds its line here.
struct ModelEntry {
  const char* name;
  std::function<std::unique_ptr<const Projection>(const scene::CameraDesc&)> make;
};

const ModelEntry kModels[] = {
    {"pinhole", [](const scene::CameraDesc& d) { return std::make_unique<const PinholeProjection>(d); }},
    {"equirect", [](const scene::CameraDesc& d) { return std::make_unique<const EquirectProjection>(d); }},
    {"fisheye", [](const scene::CameraDesc& d) { return std::make_unique<const FisheyeProjection>(d); }},
};

} // namespace

std::unique_ptr<const Projection> make_projection(const scene::CameraDesc& desc) {
  std::string names;
  for (const ModelEntry& m : kModels) {
    if (desc.model == m.name) return m.make(desc);
    names += (names.empty() ? "" : ", ") + std::string(m.name);
  }
  throw std::invalid_argument("unknown camera model '" + desc.model + "' (available: " + names + ")");
}

} // namespace relray::camera
