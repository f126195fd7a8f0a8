// Entry points of the scene loader: file reading, overrides, and the top level of a
// `relray-scene/1` document. The sections are parsed in their own files (sections.h).
#include "relray/scene/scene_loader.h"

#include "inline_mesh_text.h"
#include "relray/scene/limits.h"
#include "relray/util/memory_limit.h"
#include "relray/util/sha256.h"
#include "relray/util/text_file.h"
#include "sections.h"
#include "json/json_text.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <optional>
#include <system_error>

namespace relray::scene {

namespace {

using detail::Json;

constexpr const char* kFormat = "relray-scene/1";

// The JSON document costs far more memory than its text: each value is a 16-byte node,
// and arrays and objects add their element storage and the allocator's overhead (about 100
// bytes per value measured for a mesh's index arrays, relray info under /usr/bin/time).
// nlohmann's destructor allocates while it frees a document, so running out of memory half
// way through parsing would abort the process: a text that cannot fit is refused up front.
// The mesh arrays the fast path reads (`fast`) cost their vectors instead: 24 bytes per
// vertex, 12 per triangle.
void check_parse_memory(const std::string& text, const std::string& name,
                        const std::vector<detail::MeshArraySpan>& fast) {
  std::uint64_t in_document = 1, in_vectors = 0, vector_bytes = 0; // JSON values; bytes
  std::size_t at = 0;
  auto count = [&](std::size_t from, std::size_t to) {
    for (std::size_t i = from; i < to; ++i) {
      const char c = text[i];
      in_document += (c == ',' || c == '[' || c == '{');
    }
  };
  for (const detail::MeshArraySpan& a : fast) {
    count(at, a.begin);
    in_vectors += 4 * a.length; // a triple and its three numbers
    vector_bytes += a.length * (a.vertices ? sizeof(glm::dvec3) : sizeof(glm::ivec3));
    at = a.end;
  }
  count(at, text.size());
  const std::uint64_t values = in_document + in_vectors;
  const std::uint64_t need = text.size() + 100 * in_document + vector_bytes;
  if (need < (64ull << 20)) return; // any machine relray runs on has that (and fuzzing stays fast)
  const util::MemoryLimit m = util::available_memory();
  if (m.bytes > 0 && need > m.bytes)
    throw SceneError(name + ": reading the scene needs about " + util::format_bytes(need) + " (" +
                     std::to_string(values) + " JSON values), more than the " + util::format_bytes(m.bytes) +
                     " available (" + m.source + ")");
}

// Whether an override may reach into the objects array (its path starts with the key
// "objects"): the fast path then stays off, and the override sees the whole document.
bool overrides_objects(const std::vector<std::string>& overrides) {
  for (const std::string& o : overrides)
    if (o.substr(0, o.find('=')).find("objects") != std::string::npos) return true;
  return false;
}

// The fast path's arrays are [] in the document, where the text had them.
bool placeholders_in_place(const Json& root, const detail::InlineMeshes& fast) {
  for (const detail::MeshArray& a : fast.arrays) {
    const auto objects = root.find("objects");
    if (objects == root.end() || !objects->is_array() || a.span.object >= objects->size()) return false;
    const Json& o = (*objects)[a.span.object];
    const auto v = o.is_object() ? o.find(a.span.vertices ? "vertices" : "triangles") : o.end();
    if (v == o.end() || !v->is_array() || !v->empty()) return false;
  }
  return true;
}

std::string g4(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

// The first table with extrapolation "error" that an observer of rapidity up to
// `max_rapidity` would evaluate outside its range: (JSON path, what is wrong).
std::optional<std::pair<std::string, std::string>> coverage_problem(const Scene& scene, double max_rapidity,
                                                                    const std::string& what) {
  // Observed 360-830 nm come from world wavelengths lambda'/D, D in [e^-eta, e^eta] over all
  // directions (docs/physics.md section 2); without the Doppler effect lambda = lambda'.
  const double eta = scene.render.effects.doppler ? max_rapidity : 0.0;
  const double lo = 360.0 * std::exp(-eta), hi = 830.0 * std::exp(eta);
  for (const CoverageRequirement& c : scene.coverage)
    if (c.lo_nm > lo || c.hi_nm < hi)
      return std::pair{c.path, "the table covers " + g4(c.lo_nm) + "-" + g4(c.hi_nm) +
                                   " nm with extrapolation \"error\", but " + what + " (rapidity " +
                                   g4(max_rapidity) + ") needs world wavelengths " + g4(lo) + "-" + g4(hi) +
                                   " nm; extend the table or give \"extrapolation\": \"zero\" or \"clamp\""};
  return std::nullopt;
}

// With `fast`, large inline mesh arrays are read by the fast path (inline_mesh_text.h); it
// throws FastPathRetry where only the generic path can say what is wrong.
Scene build_scene(const std::string& text, const std::string& name, const std::filesystem::path& base_dir,
                  const std::vector<std::string>& overrides, bool fast) {
  const std::vector<detail::MeshArraySpan> spans = fast && !overrides_objects(overrides)
                                                       ? detail::locate_mesh_arrays(text)
                                                       : std::vector<detail::MeshArraySpan>();
  check_parse_memory(text, name, spans);
  detail::InlineMeshes meshes =
      spans.empty() ? detail::InlineMeshes() : detail::read_mesh_arrays(text, spans);
  const bool packed = !meshes.arrays.empty();
  if (meshes.arrays.size() < spans.size()) { // some were left in the document after all
    std::vector<detail::MeshArraySpan> read;
    for (const detail::MeshArray& a : meshes.arrays)
      read.push_back(a.span);
    check_parse_memory(text, name, read);
  }
  Json root;
  try {
    root = detail::parse_json_text(packed ? meshes.rest : text, name);
  } catch (const SceneError&) {
    if (packed) throw detail::FastPathRetry{}; // the message must give the original text's line and column
    throw;
  }
  if (packed) {
    // A text without the arrays frees their memory now.
    std::string().swap(meshes.rest);
    if (!placeholders_in_place(root, meshes)) throw detail::FastPathRetry{};
  }
  std::vector<detail::AppliedOverride> applied;
  for (const std::string& o : overrides)
    applied.push_back(detail::apply_override(root, o, name, detail::replace_speed_keys));

  detail::Context ctx(name, applied, base_dir);
  if (packed) ctx.set_inline_meshes(&meshes);
  if (!root.is_object())
    ctx.fail("", "expected a JSON object (a relray scene), got " + detail::describe_value(root));
  detail::ObjectReader r(ctx, root, "");
  detail::check_format_key(ctx, r, kFormat, "a relray scene", true);
  Scene scene;
  scene.overrides = overrides;
  scene.source_json = detail::compact_scene_json(root, packed ? &meshes : nullptr);

  if (const Json* u = r.find("units")) scene.length_m = detail::parse_units(ctx, *u, "units");
  if (const Json* c = r.require("camera", "the camera object"))
    scene.camera = detail::parse_camera(ctx, *c, "camera");
  if (const Json* l = r.find("lights")) scene.lights = detail::parse_lights(ctx, *l, "lights");
  // Materials before objects: objects refer to them by name.
  if (const Json* m = r.find("materials")) scene.materials = detail::parse_materials(ctx, *m, "materials");
  if (const Json* o = r.find("objects")) detail::parse_objects(ctx, *o, "objects", scene);
  // A glTF camera places the camera and sets its field of view: the camera section may not
  // say otherwise (which of the two would win is not for the reader to guess).
  if (!scene.camera_source.empty())
    if (const Json* c = r.find("camera"); c && c->is_object())
      for (const char* key : {"position", "forward", "up", "fov_deg", "fov_axis"})
        if (c->contains(key))
          ctx.fail(detail::key_path("camera", key),
                   "not allowed with a glTF camera (" + scene.camera_source + " places the camera)");
  if (const Json* b = r.find("background"))
    scene.background = detail::parse_background(ctx, *b, "background");
  if (const Json* rd = r.find("render")) scene.render = detail::parse_render(ctx, *rd, "render");
  const Json* out = r.find("output");
  scene.output = detail::parse_output(ctx, out ? *out : Json::object(), "output", base_dir);
  r.finish();
  auto need = [&](const SpectrumDesc& d) {
    if (d.coverage) scene.coverage.push_back(*d.coverage);
  };
  for (const LightDesc& l : scene.lights)
    need(l.spectrum);
  for (const MaterialDesc& m : scene.materials)
    need(m.spectrum);
  if (scene.background.spectrum) need(*scene.background.spectrum);
  if (const auto p = coverage_problem(scene, scene.camera.velocity.rapidity(), "the camera's velocity"))
    ctx.fail(p->first, p->second);
  return scene;
}

// The fast path first; the generic path where it cannot tell what is wrong.
Scene build_scene(const std::string& text, const std::string& name, const std::filesystem::path& base_dir,
                  const std::vector<std::string>& overrides) {
  try {
    return build_scene(text, name, base_dir, overrides, true);
  } catch (const detail::FastPathRetry&) {
    return build_scene(text, name, base_dir, overrides, false);
  }
}

// The loader's contract is that only SceneError escapes. Our code checks types before
// every access, so a JSON library exception here would be a loader bug; it is still
// reported against the file rather than escaping as a different type.
template <class F> Scene guarded(const std::string& name, F&& f) {
  try {
    return f();
  } catch (const SceneError&) {
    throw;
  } catch (const Json::exception& e) {
    throw SceneError(name + ": internal error while reading the scene: " + e.what());
  } catch (const std::filesystem::filesystem_error& e) {
    throw SceneError(name + ": " + e.what());
  }
}

} // namespace

void check_spectral_coverage(const Scene& scene, double max_rapidity, const std::string& what) {
  if (const auto p = coverage_problem(scene, max_rapidity, what))
    throw SceneError(scene.display_name() + ": " + p->first + ": " + p->second);
}

Scene load_scene_string(const std::string& json_text, const std::string& name,
                        const std::filesystem::path& base_dir, const std::vector<std::string>& overrides) {
  return guarded(name, [&] { return build_scene(json_text, name, base_dir, overrides); });
}

Scene load_scene_file(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  const std::string name = file.string();
  return guarded(name, [&] {
    if (name.empty()) throw SceneError("cannot open the scene file: the file name is empty");
    std::string bytes;
    const std::string err = util::read_text_file(file, kMaxInputFileBytes, bytes);
    if (!err.empty()) throw SceneError(name + ": cannot open the scene file: " + err);

    Scene scene = build_scene(bytes, name, file.parent_path(), overrides);
    scene.file = file;
    scene.file_sha256 = util::sha256_hex(bytes);
    return scene;
  });
}

} // namespace relray::scene
