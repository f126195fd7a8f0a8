// Lights, materials and the background: everything that says how much light leaves a
// direction.
#include "sections.h"

#include "relray/scene/limits.h"

namespace relray::scene::detail {

namespace {

// The "type" member of an object whose allowed keys depend on it. Read before the keys
// are checked, so that an unknown key is reported with the keys of the right type.
std::string read_type(const Context& ctx, const Json& v, const std::string& path,
                      std::initializer_list<const char*> types) {
  if (!v.is_object()) ctx.fail(path, "expected an object, got " + describe_value(v));
  const auto it = v.find("type");
  std::string list;
  for (const char* t : types)
    list += (list.empty() ? "\"" : ", \"") + std::string(t) + "\"";
  if (it == v.end()) ctx.fail(key_path(path, "type"), "missing required key (expected one of " + list + ")");
  return read_choice(ctx, *it, key_path(path, "type"), types);
}

} // namespace

std::vector<LightDesc> parse_lights(const Context& ctx, const Json& v, const std::string& path) {
  read_array(ctx, v, path, "light objects");
  std::vector<LightDesc> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string p = index_path(path, i);
    read_type(ctx, v[i], p, {"directional"});
    const ObjectReader r(ctx, v[i], p, {"type", "direction_to_light", "spectrum", "illuminance_lux"});
    LightDesc light;
    light.direction_to_light = r.direction("direction_to_light");
    light.spectrum =
        parse_spectrum(ctx, r.require("spectrum", "{\"planck\": ...} or {\"rayleigh_jeans\": ...}"),
                       r.path_of("spectrum"), SpectrumUse::Light);
    light.illuminance_lux = r.number("illuminance_lux", Range::open(0, kMaxScale), 1000.0);
    out.push_back(std::move(light));
  }
  return out;
}

std::vector<MaterialDesc> parse_materials(const Context& ctx, const Json& v, const std::string& path) {
  if (!v.is_object())
    ctx.fail(path, "expected an object mapping material names to materials, got " + describe_value(v));
  std::vector<MaterialDesc> out;
  // nlohmann keeps object keys sorted, so material indices follow name order: stable
  // under reformatting of the file.
  for (const auto& [name, body] : v.items()) {
    const std::string p = key_path(path, name);
    if (name.empty()) ctx.fail(p, "a material name must not be empty");
    MaterialDesc m;
    m.name = name;
    const std::string type = read_type(ctx, body, p, {"lambert", "emitter"});
    if (type == "lambert") {
      const ObjectReader r(ctx, body, p, {"type", "reflectance"});
      m.type = MaterialDesc::Type::Lambert;
      m.spectrum = parse_spectrum(ctx, r.require("reflectance", "a number in [0, 1] or {\"lines_nm\": ...}"),
                                  r.path_of("reflectance"), SpectrumUse::Reflectance);
    } else {
      const ObjectReader r(ctx, body, p, {"type", "spectrum", "scale"});
      m.type = MaterialDesc::Type::Emitter;
      m.spectrum = parse_spectrum(ctx, r.require("spectrum", "a spectrum"), r.path_of("spectrum"),
                                  SpectrumUse::Emission);
      m.scale = r.number("scale", Range::closed(0, kMaxScale), 1.0);
    }
    out.push_back(std::move(m));
  }
  return out;
}

BackgroundDesc parse_background(const Context& ctx, const Json& v, const std::string& path) {
  const ObjectReader r(ctx, v, path, {"spectrum", "scale"});
  BackgroundDesc bg;
  if (const Json* s = r.find("spectrum"))
    bg.spectrum = parse_spectrum(ctx, *s, r.path_of("spectrum"), SpectrumUse::Emission);
  bg.scale = r.number("scale", Range::closed(0, kMaxScale), 1.0);
  return bg;
}

} // namespace relray::scene::detail
