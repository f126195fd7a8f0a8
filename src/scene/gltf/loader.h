// Internal to the scene module: reading a glTF 2.0 file (.gltf or .glb) through tinygltf
// into the scene's meshes, textures, materials and one object's instances
// (docs/scene-format.md, "gltf").
#pragma once

#include "../json/json_reader.h"
#include "relray/scene/scene.h"

#include <filesystem>
#include <optional>
#include <string>

#include <glm/mat4x4.hpp>

namespace relray::scene::detail {

struct GltfRequest {
  std::filesystem::path file; // resolved against the scene file's folder
  std::string path;           // JSON path of the object's "file" key, for messages
  std::string object_name;    // prefix of the material names
  std::optional<long long> scene_index;
  std::optional<std::string> scene_name;
  glm::dmat4 transform{1.0};       // the object's transform, applied after the node hierarchy
  double emissive_luminance = 1.0; // cd/m^2 of emissive (1, 1, 1) at strength 1
  // The object's "lights": true: the chosen scene's KHR_lights_punctual directional lights
  // are appended to the scene's lights.
  bool import_lights = false;
  // The object's "relray_extras": true: materials and lights with an `extras.relray`
  // (written by `relray export`, docs/export.md) take their relray material or light
  // spectrum from it instead of the glTF colour.
  bool relray_extras = false;
  // The object's "camera": the node (index or name) whose glTF camera becomes the scene
  // camera (its position, orientation and field of view); `camera_path` its JSON path.
  std::optional<long long> camera_node;
  std::optional<std::string> camera_name;
  std::string camera_path;
  // The object's "allow_outside_folder": true: buffer and image URIs may name files
  // outside the glTF file's folder (gltf/files.h); refused by name otherwise.
  bool allow_outside_folder = false;
};

// Appends the file's meshes, textures and materials to `scene` and fills `obj`'s instances.
// Every failure is a SceneError through `ctx`: "<scene>: <path>: <gltf file>: <where in the
// glTF JSON>: <what>".
void load_gltf(const Context& ctx, const GltfRequest& request, Scene& scene, ObjectDesc& obj);

} // namespace relray::scene::detail
