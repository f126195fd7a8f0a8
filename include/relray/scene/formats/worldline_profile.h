// Reading `relray-worldline-profile/1` JSON: the input of `relray worldline`
// (docs/worldlines.md, "Generating a worldline"). The result is a
// relativity::AccelerationProfile in scene units with c = 1, whatever units the file uses.
//
// Strict like the scene loader: unknown keys, missing required keys, wrong types,
// non-finite or out-of-range numbers are SceneErrors whose what() is one line,
// "<file>: <json.path>: expected ..., got ...".
#pragma once

#include "relray/relativity/acceleration_profile.h"
#include "relray/scene/scene_error.h"

#include <filesystem>
#include <string>

namespace relray::scene {

inline constexpr const char* kWorldlineProfileFormat = "relray-worldline-profile/1";

struct WorldlineProfile {
  relativity::AccelerationProfile profile; // scene units, c = 1
  bool si = false;                         // "units": "SI"
  double length_m = 0.0;                   // the scene unit in metres; 0 when not given
  // One unit of the file's time (a second for SI, else 1) in scene units / c.
  double time_unit = 1.0;
};

WorldlineProfile load_worldline_profile_file(const std::filesystem::path& file);
// The same from text; `name` stands for the file in messages.
WorldlineProfile load_worldline_profile_string(const std::string& text, const std::string& name);

} // namespace relray::scene
