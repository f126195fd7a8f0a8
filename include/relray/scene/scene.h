// The scene description: plain structs filled by the loader (scene_loader.h) from a
// `relray-scene/1` JSON file (docs/scene-format.md). Everything here is
// validated; downstream modules may rely on the invariants stated per field.
#pragma once

#include "relray/relativity/effects.h"
#include "relray/relativity/velocity.h"
#include "relray/scene/choices.h"
#include "relray/scene/mesh.h"
#include "relray/spectral/line_spectrum.h"
#include "relray/spectral/spectrum.h"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace relray::scene {

// A spectrum of the scene: a smooth spectrum object, or lines. The loader builds it from
// one of the forms of docs/scene-format.md (a grey number, {"planck": {...}},
// {"rayleigh_jeans": {...}} or {"lines_nm": [[nm, weight], ...]}; the table in
// src/scene/spectrum_parser.cpp); a scene built in C++ may hold any SmoothSpectrum.
// A spectrum table with extrapolation "error" must cover every world wavelength a render
// evaluates (check_spectral_coverage): lambda_observed / D for observed 360-830 nm.
struct CoverageRequirement {
  std::string path; // JSON path of the table, for the message
  double lo_nm = 0.0, hi_nm = 0.0;
};

struct SpectrumDesc {
  // The smooth spectrum at unit scale (emitters, lights and the background apply their
  // own scale): a radiance or irradiance shape, or a reflectance in [0, 1]. Null for lines.
  spectral::SpectrumPtr smooth;
  spectral::LineSpectrum lines; // when `smooth` is null: wavelengths in metres (> 0), weights >= 0
  std::optional<CoverageRequirement> coverage; // a table with extrapolation "error"

  bool is_lines() const { return !smooth; }
  std::string describe() const { return smooth ? smooth->describe() : lines.describe(); }
};

struct CameraDesc {
  std::string model = "pinhole";
  double fov_deg = 60.0;                    // in (0, 180)
  char fov_axis = 'x';                      // 'x' horizontal, 'y' vertical
  int width = 640, height = 480;            // >= 1
  double time = 0.0;                        // ct of the camera event in S
  glm::dvec3 position{0.0};                 // spatial event in S
  glm::dvec3 forward{0, 0, 1}, up{0, 1, 0}; // unit, in S'; up is orthogonalised against forward
  relativity::Velocity velocity;
};

struct LightDesc {
  std::string name;                       // "" for the scene's own; "<object>/<light>" from a glTF file
  glm::dvec3 direction_to_light{0, 1, 0}; // unit, in S
  SpectrumDesc spectrum;                  // smooth (planck or rayleigh_jeans in files), unit scale
  double illuminance_lux = 1000.0;        // > 0, normal to the light direction
  // The light's effective JSON as the scene file gave it (compact; a table's relative
  // "file" made absolute), for `relray export`; "" for a light from a glTF file.
  std::string json;
};

// A texture as a material uses it (glTF textureInfo): which texture, which UV set, and the
// KHR_texture_transform applied to the UV before the lookup.
struct TextureRef {
  int texture = -1; // index into Scene::textures; -1: none
  int texcoord = 0; // 0: TEXCOORD_0, 1: TEXCOORD_1 (a primitive without that set looks up UV (0, 0))
  // uv' = offset + R(rotation) S(scale) uv as KHR_texture_transform defines it:
  // u' = ox + sx u cos r + sy v sin r, v' = oy - sx u sin r + sy v cos r (columns of 2x3).
  bool transformed = false;
  double m[6] = {1, 0, 0, 1, 0, 0}; // u' = m0 u + m2 v + m4, v' = m1 u + m3 v + m5
  bool used() const { return texture >= 0; }
};

// glTF emission on top of reflection (glTF 2.0 section 3.9.3: a surface reflects its base
// colour and emits emissiveFactor x emissiveTexture): radiance = `spectrum` x scale, or,
// with a texture, the RGB radiance of factor x texel x luminance per hit.
struct SurfaceEmission {
  SpectrumDesc spectrum;  // without a texture: the upsampled emissive colour, luminance included
  double luminance = 1.0; // with a texture: cd/m^2 of a texel colour of luminance Y = 1
  TextureRef texture;
  glm::dvec3 factor{0.0}; // emissiveFactor (linear RGB)
};

struct MaterialDesc {
  enum class Type { Lambert, Emitter };
  std::string name;
  Type type = Type::Lambert;
  SpectrumDesc spectrum; // Lambert: reflectance (smooth in [0, 1], a grey number in files, or lines
                         // with weights in nm of equivalent width); Emitter: spectral radiance shape
  double scale = 1.0;    // Emitter: radiance multiplier (>= 0)
  // glTF Lambert materials (docs/scene-format.md, "gltf"): the base colour at a hit is
  // factor x texel (at the texture's UV) x the primitive's COLOR_0 there (when
  // vertex_colours), linear RGB, and the reflectance is that colour's RGB upsampling
  // (`spectrum` is then grey 1). Without a texture or vertex colours, `spectrum` is the
  // factor's upsampling, fitted once.
  TextureRef texture;
  glm::dvec3 factor{1.0};                  // the glTF baseColorFactor (linear RGB)
  bool vertex_colours = false;             // the hit primitive's COLOR_0 multiplies the base colour
  std::optional<SurfaceEmission> emission; // glTF emissive, added to the reflected light
  // The material's effective JSON as the scene file (or a glTF file's extras.relray) gave
  // it (compact; a table's relative "file" made absolute), for `relray export`; "" for a
  // material made from a glTF material.
  std::string json;
  bool per_hit_colour() const { return texture.used() || vertex_colours; }
};

struct CheckerDesc {
  double size = 1.0; // > 0, edge length of a square in scene units
  int material = -1; // index into Scene::materials of the alternate squares
};

struct ObjectDesc {
  enum class Type { Sphere, Plane, Box, Mesh, Gltf };
  Type type = Type::Sphere;
  std::string name;  // optional, "objects[i]" when not given
  int material = -1; // index into Scene::materials
  // Sphere
  glm::dvec3 center{0.0};
  double radius = 1.0; // > 0
  // Plane (infinite; normal unit)
  glm::dvec3 point{0.0}, normal{0, 1, 0};
  std::optional<CheckerDesc> checker;
  // Box (axis-aligned, min < max per axis)
  glm::dvec3 box_min{0.0}, box_max{1.0};
  // Mesh: vertices and triangles (indices valid, triangles non-degenerate)
  std::vector<glm::dvec3> vertices;
  std::vector<glm::ivec3> triangles;
  // Gltf: the file and the nodes that place its meshes (Scene::meshes); each primitive has
  // its own material, so `material` is -1.
  std::filesystem::path gltf_file;
  std::vector<InstanceDesc> instances;
  glm::dvec3 bounds_min{0.0}, bounds_max{0.0}; // world bounds of the placed vertices
};

struct SpectralOptions {
  SpectralMethod method = SpectralMethod::Auto;
  int samples = 128; // observer-frame wavelength nodes over 360-830 nm, >= 2
};

struct RenderOptions {
  int spp = 16; // >= 1
  // render.replicas: the spp samples are this many independently scrambled patterns, whose
  // spread gives the noise estimate (render/sampler.h, replica_count); 1: none.
  int replicas = 4;
  std::uint64_t seed = 1;
  relativity::Effects effects;
  SpectralOptions spectral;
  ColourObserver observer = ColourObserver::Cie1931_2deg; // render.observer
};

struct OutputDesc {
  std::filesystem::path exr = "out.exr"; // resolved against the scene file's folder
  std::vector<Aov> aovs;                 // each at most once, in the order the scene lists them
  OutputColourSpace colorspace = OutputColourSpace::Rec709; // output.colorspace
  // output.compression (lossless ZIP by default); a lossy one needs output.lossy: true
  // and a file of colour only (lossy_refusal).
  ExrCompression compression = ExrCompression::Zip;
  bool lossy = false;     // output.lossy: the user asks for a lossy preview file
  bool half_aovs = false; // output.half_aovs: unit-vector AOVs as HALF
  // output.cryptomatte_depth: the ranks (id, coverage pairs) per pixel of each Cryptomatte
  // AOV, two per RGBA layer (docs/outputs.md, "Cryptomatte"); set only with one of them.
  int cryptomatte_depth = 6;
  // The spectral EXR (docs/outputs.md): empty for none; resolved like exr.
  std::filesystem::path spectral_exr;
  // Its observer-frame wavelengths in nm, increasing (output.spectral_wavelengths;
  // 360, 370, ..., 830 when not given).
  std::vector<double> spectral_wavelengths_nm;
};

// Why output.compression cannot be used with the rest of `out` ("" when it can): a lossy
// compression (dwaa, dwab) needs output.lossy: true, and is for preview files of colour
// only, so not with AOVs (ids, depth) or a spectral EXR. The loader and the CLI (after its
// flags) both ask.
std::string lossy_refusal(const OutputDesc& out);

struct BackgroundDesc {
  std::optional<SpectrumDesc> spectrum; // none: black
  double scale = 1.0;
  std::string json; // the section's effective JSON (as MaterialDesc::json); "" when not given
};

struct Scene {
  std::filesystem::path file; // the scene file as given ("" for a scene from a string)
  std::string file_sha256;    // hex SHA-256 of the file's bytes ("" for a string scene)
  // The effective JSON after --set overrides, compact, long numeric arrays summarised
  // (for metadata; detail::compact_scene_json).
  std::string source_json;
  std::vector<std::string> overrides; // the --set arguments applied, in order
  double length_m = 1.0;              // units.length_m
  CameraDesc camera;
  // Where the camera's placement and field of view came from when not the camera section:
  // "objects[i].camera: <glTF file>: node ..." (a glTF camera), else "".
  std::string camera_source;
  std::vector<LightDesc> lights;
  std::vector<MaterialDesc> materials;
  std::vector<ObjectDesc> objects;
  BackgroundDesc background;
  RenderOptions render;
  OutputDesc output;
  std::vector<CoverageRequirement> coverage; // tables with extrapolation "error"
  // Loaded from gltf objects: meshes (instanced by ObjectDesc::instances) and textures
  // (MaterialDesc::texture), and what the loader ignored (one line each, printed by the CLI).
  std::vector<MeshPtr> meshes;
  std::vector<TexturePtr> textures;
  std::vector<std::string> warnings;

  // What messages call the scene: its file as given, "scene" for a scene from a string.
  std::string display_name() const { return file.empty() ? std::string("scene") : file.string(); }
};

} // namespace relray::scene
