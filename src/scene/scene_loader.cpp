// Entry points of the scene loader: file reading, overrides, and the top level of a
// `relray-scene/1` document. The sections are parsed in their own files (sections.h).
#include "relray/scene/scene_loader.h"

#include "json_text.h"
#include "relray/scene/limits.h"
#include "relray/scene/memory_limit.h"
#include "relray/scene/sha256.h"
#include "sections.h"
#include "text_file.h"

namespace relray::scene {

namespace {

using detail::Json;

constexpr const char* kFormat = "relray-scene/1";

// The format key is checked before anything else, so that a JSON file that is not a
// scene at all gets that message instead of a list of unknown keys.
void check_format(const detail::Context& ctx, detail::ObjectReader& r) {
  const Json* f = r.find("format");
  if (!f)
    ctx.fail("format",
             std::string("missing required key (expected \"") + kFormat + "\"; is this a relray scene?)");
  const std::string format = detail::read_string(ctx, *f, "format");
  if (format.rfind("relray-scene/", 0) == 0 && format != kFormat)
    ctx.fail("format",
             "unsupported format version \"" + format + "\"; this relray reads \"" + kFormat + "\"");
  if (format != kFormat)
    ctx.fail("format", std::string("expected \"") + kFormat + "\", got " +
                           Json(format).dump(-1, ' ', false, Json::error_handler_t::replace));
}

// The JSON document costs far more memory than its text: each value is a 16-byte node,
// and arrays and objects add their element storage and the allocator's overhead (about 100
// bytes per value measured for a mesh's index arrays, relray info under /usr/bin/time).
// nlohmann's destructor allocates while it frees a document, so running out of memory half
// way through parsing would abort the process: a text that cannot fit is refused up front.
void check_parse_memory(const std::string& text, const std::string& name) {
  std::uint64_t values = 1;
  for (char c : text)
    values += (c == ',' || c == '[' || c == '{');
  const std::uint64_t need = text.size() + 100 * values;
  if (need < (64ull << 20)) return; // any machine relray runs on has that (and fuzzing stays fast)
  const MemoryLimit m = available_memory();
  if (m.bytes > 0 && need > m.bytes)
    throw SceneError(name + ": reading the scene needs about " + format_bytes(need) + " (" +
                     std::to_string(values) + " JSON values), more than the " + format_bytes(m.bytes) +
                     " available (" + m.source + ")");
}

Scene build_scene(const std::string& text, const std::string& name, const std::filesystem::path& base_dir,
                  const std::vector<std::string>& overrides) {
  check_parse_memory(text, name);
  Json root = detail::parse_json_text(text, name);
  std::vector<detail::AppliedOverride> applied;
  for (const std::string& o : overrides)
    applied.push_back(detail::apply_override(root, o, name));

  const detail::Context ctx(name, applied);
  if (!root.is_object())
    ctx.fail("", "expected a JSON object (a relray scene), got " + detail::describe_value(root));
  detail::ObjectReader r(ctx, root, "");
  check_format(ctx, r);
  Scene scene;
  scene.overrides = overrides;
  // Invalid UTF-8 can only come from a --set string; replace it rather than fail on it.
  scene.source_json = root.dump(2, ' ', false, Json::error_handler_t::replace);

  if (const Json* u = r.find("units")) scene.length_m = detail::parse_units(ctx, *u, "units");
  if (const Json* c = r.require("camera", "the camera object"))
    scene.camera = detail::parse_camera(ctx, *c, "camera");
  if (const Json* l = r.find("lights")) scene.lights = detail::parse_lights(ctx, *l, "lights");
  // Materials before objects: objects refer to them by name.
  if (const Json* m = r.find("materials")) scene.materials = detail::parse_materials(ctx, *m, "materials");
  if (const Json* o = r.find("objects"))
    scene.objects = detail::parse_objects(ctx, *o, "objects", scene.materials);
  if (const Json* b = r.find("background"))
    scene.background = detail::parse_background(ctx, *b, "background");
  if (const Json* rd = r.find("render")) scene.render = detail::parse_render(ctx, *rd, "render");
  const Json* out = r.find("output");
  scene.output = detail::parse_output(ctx, out ? *out : Json::object(), "output", base_dir);
  r.finish();
  return scene;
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

Scene load_scene_string(const std::string& json_text, const std::string& name,
                        const std::filesystem::path& base_dir, const std::vector<std::string>& overrides) {
  return guarded(name, [&] { return build_scene(json_text, name, base_dir, overrides); });
}

Scene load_scene_file(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  const std::string name = file.string();
  return guarded(name, [&] {
    if (name.empty()) throw SceneError("cannot open the scene file: the file name is empty");
    std::string bytes;
    const std::string err = detail::read_text_file(file, kMaxInputFileBytes, bytes);
    if (!err.empty()) throw SceneError(name + ": cannot open the scene file: " + err);

    Scene scene = build_scene(bytes, name, file.parent_path(), overrides);
    scene.file = file;
    scene.file_sha256 = sha256_hex(bytes);
    return scene;
  });
}

} // namespace relray::scene
