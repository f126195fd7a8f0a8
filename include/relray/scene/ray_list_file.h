// Reading `relray-rays/1` CSV ray lists for `relray trace` (docs/trace.md): one
// observer-frame ray per row, its event (t, x, y, z) in S and its viewing direction
// (dx, dy, dz) in the axes of S' (the boost-aligned images of the world axes).
//
// Strict like the worldline reader: the header line, the column line `t,x,y,z,dx,dy,dz`,
// then rows of seven finite numbers with a non-zero direction and |x| <= 1e12; blank
// lines and lines starting with # are skipped. Problems raise RayListError, one line:
// "<file>:<line>: expected ..., got ...".
#pragma once

#include <filesystem>
#include <glm/vec3.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace relray::scene {

class RayListError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

inline constexpr const char* kRayListHeader =
    "# relray-rays/1 units: c = 1, lengths in scene units, t in scene units / c";

struct ObserverRay {
  int line = 0; // in the file, for messages
  double t = 0.0;
  glm::dvec3 position{0.0};
  glm::dvec3 direction{0.0, 0.0, 1.0}; // unit (normalised on reading), in S'
};

// One ray from its seven numbers t, x, y, z, dx, dy, dz (a row of the Python API's ray
// array): the checks and the normalisation of a file's row. Returns "" with `ray` filled,
// or what is wrong, "expected ... in column 2 (x), got ...", with no location (the caller
// adds it; `ray.line` is left as it was).
std::string observer_ray_from_values(const double (&v)[7], ObserverRay& ray);

std::vector<ObserverRay> load_ray_list_file(const std::filesystem::path& file);
std::vector<ObserverRay> load_ray_list_string(const std::string& text, const std::string& name);

} // namespace relray::scene
