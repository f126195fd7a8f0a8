// `relray export`: a scene written as a glTF 2.0 file, .glb or .gltf (docs/export.md). The
// geometry is tessellated (spheres, planes as large quads, boxes), meshes and glTF objects
// are written as they are, materials as base colours, directional lights as
// KHR_lights_punctual and the camera as a glTF camera; what glTF cannot hold (spectra,
// the observer's velocity, the camera model, the background, the render settings) goes in
// `extras.relray` blocks, which a gltf object with "relray_extras": true reads back.
#pragma once

#include "relray/scene/scene.h"

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace relray::io {

struct GltfExportOptions {
  // A sphere's flat triangles lie within sphere_tolerance x radius of the sphere (the
  // sagitta of each triangle's longest edge); the segment counts follow from it.
  double sphere_tolerance = 5e-4;
  // A plane becomes a square of half-size plane_extent x the scene's size (the diagonal of
  // the bounds of its finite objects and the camera, at least 1 scene unit), centred on
  // the camera's foot point on the plane.
  double plane_extent = 1000.0;
  // A checker plane's squares are exact within checker_cells squares of the centre (each
  // way); beyond, rings of squares twice as large per ring, alternating the two materials.
  int checker_cells = 64;
};

struct GltfExportStats {
  std::size_t nodes = 0, meshes = 0, primitives = 0, triangles = 0, vertices = 0;
  std::size_t materials = 0, lights = 0;
  std::size_t json_bytes = 0, binary_bytes = 0, file_bytes = 0;
  std::vector<std::string> notes; // what was approximated or left out, one line each
};

// Writes `scene` to `out` (binary glTF for .glb, JSON with an embedded base64 buffer for
// .gltf, by the extension in any case) atomically: a temporary file beside it renamed into
// place. Throws IoError naming the file (an unknown extension, a folder that cannot be
// written).
GltfExportStats export_gltf(const scene::Scene& scene, const std::filesystem::path& out,
                            const GltfExportOptions& options = {});

} // namespace relray::io
