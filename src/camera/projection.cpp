#include "relray/camera/projection.h"

#include "relray/camera/equirect.h"
#include "relray/camera/fisheye.h"
#include "relray/camera/pinhole.h"

#include <functional>
#include <stdexcept>

namespace relray::camera {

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
