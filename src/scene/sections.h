// Internal to the scene module: one parser per section of a `relray-scene/1` file. Each
// takes the section's JSON value and path and returns the validated description, or
// throws SceneError through the Context. Each object is read by an ObjectReader whose
// finish() rejects the keys its parser did not read (json_reader.h).
#pragma once

#include "relray/scene/scene.h"
#include "json/json_reader.h"

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace relray::scene::detail {

// Which spectrum forms a place accepts (kForms in spectrum_parser.cpp), and the bounds on
// grey values.
enum class SpectrumUse {
  Emission,    // emitters and background: grey >= 0, planck, rayleigh_jeans, lines (weights >= 0)
  Reflectance, // lambert: grey in [0, 1] or lines (weights >= 0: equivalent widths in nm)
  Light,       // directional lights: planck or rayleigh_jeans (the shape; lux sets the scale)
};

// spectrum_parser.cpp
SpectrumDesc parse_spectrum(const Context& ctx, const Json& v, const std::string& path, SpectrumUse use);

// camera_parser.cpp
CameraDesc parse_camera(const Context& ctx, const Json& v, const std::string& path);
relativity::Velocity parse_velocity(const Context& ctx, const Json& v, const std::string& path);
// A velocity's speed keys: exactly one is given (and a --set of one replaces the others:
// replace_speed_keys).
inline constexpr std::array<const char*, 4> kSpeedKeys = {"beta", "gamma", "rapidity", "proper_velocity"};
// The --set hook of apply_override (json/json_text.h): setting one of camera.velocity's
// speed keys removes the other speed keys, and a vector proper_velocity also removes the
// direction (the vector carries it).
void replace_speed_keys(const std::string& parent_path, const std::string& key, const Json& value,
                        Json& parent);

// lighting_parser.cpp
std::vector<LightDesc> parse_lights(const Context& ctx, const Json& v, const std::string& path);
std::vector<MaterialDesc> parse_materials(const Context& ctx, const Json& v, const std::string& path);
BackgroundDesc parse_background(const Context& ctx, const Json& v, const std::string& path);
// A section's JSON, compact, with each spectrum table's relative "file" made absolute
// (MaterialDesc::json, LightDesc::json, BackgroundDesc::json).
std::string effective_json(const Context& ctx, const Json& v);

// object_parser.cpp: fills scene.objects; material names resolve against scene.materials,
// and gltf objects append their meshes, textures and materials to the scene.
void parse_objects(const Context& ctx, const Json& v, const std::string& path, Scene& scene);

// options_parser.cpp
double parse_units(const Context& ctx, const Json& v, const std::string& path);
RenderOptions parse_render(const Context& ctx, const Json& v, const std::string& path);
// Relative output paths resolve against `base_dir` (the scene file's folder).
OutputDesc parse_output(const Context& ctx, const Json& v, const std::string& path,
                        const std::filesystem::path& base_dir);

} // namespace relray::scene::detail
