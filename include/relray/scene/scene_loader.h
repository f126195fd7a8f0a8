// Loading and validating `relray-scene/1` JSON files.
//
// Every key is checked: an unknown key, a wrong type, a missing required field or an
// invalid value raises SceneError whose message names the file, the JSON path (for
// example `objects[3].radius`) and what was expected.
#pragma once

#include "relray/scene/scene.h"
#include "relray/scene/scene_error.h"

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace relray::scene {

// `overrides` are "path=value" strings (the CLI's --set): path uses dots and [i]
// (camera.velocity.beta, objects[0].radius); value is parsed as JSON and, when that
// fails, taken as a string. Setting one of a velocity's speed keys (beta, gamma,
// rapidity, proper_velocity) replaces whichever the file gave.
Scene load_scene_file(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});
// The same from a JSON text; `name` stands for the file in messages and relative paths
// resolve against `base_dir`.
Scene load_scene_string(const std::string& json_text, const std::string& name,
                        const std::filesystem::path& base_dir,
                        const std::vector<std::string>& overrides = {});

// Human-readable multi-line summary of the parsed scene (for `relray info`).
std::string describe_scene(const Scene& scene);

// Throws SceneError naming the table when a spectrum table with extrapolation "error"
// does not cover every world wavelength an observer of rapidity up to `max_rapidity` can
// evaluate (360 e^-eta to 830 e^eta nm with the Doppler effect on); `what` says whose
// rapidity it is ("the camera's velocity", "the worldline"). The loader checks the
// camera; a frame sequence checks its worldline.
void check_spectral_coverage(const Scene& scene, double max_rapidity, const std::string& what);

} // namespace relray::scene
