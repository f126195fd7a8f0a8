#include "container.h"

#include "relray/util/message_text.h"

#include <cstdint>
#include <cstring>
#include <regex>

namespace relray::scene::detail::gltf {

namespace {

std::uint32_t u32(const std::string& b, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, b.data() + at, 4); // GLB is little-endian (section 4.4.2), as relray's targets
  return v;
}

// No glTF needs deep nesting; the cap keeps a hostile file from costing memory and time
// in the parsers (relray's here and tinygltf's after it).
constexpr int kMaxDepth = 64;

nlohmann::json parse_json(const std::string& text, const GltfFail& fail) {
  struct TooDeep {};
  try {
    return nlohmann::json::parse(text, [](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
      if (depth > kMaxDepth) throw TooDeep{};
      return true;
    });
  } catch (const TooDeep&) {
    fail("", "cannot read the glTF: JSON nested deeper than " + std::to_string(kMaxDepth) + " levels");
  } catch (const nlohmann::json::exception& e) {
    fail("", "cannot read the glTF: not valid JSON: " + util::printable(e.what()));
  }
  return nlohmann::json(); // not reached: `fail` throws
}

// "<major>.<minor>" (section 3.2: the pattern ^[0-9]+\.[0-9]+$), or false.
bool parse_version(const nlohmann::json& v, long& major, long& minor) {
  if (!v.is_string()) return false;
  static const std::regex pattern("([0-9]{1,6})\\.([0-9]{1,6})");
  std::smatch m;
  const std::string s = v.get<std::string>();
  if (!std::regex_match(s, m, pattern)) return false;
  major = std::stol(m[1]);
  minor = std::stol(m[2]);
  return true;
}

} // namespace

Container open_container(const std::string& bytes, bool glb_name, const GltfFail& fail) {
  Container c;
  // A binary glTF starts with the magic "glTF" (section 4.4.2).
  if (bytes.size() < 4 || bytes.compare(0, 4, "glTF") != 0) {
    if (glb_name) fail("", "not a binary glTF: the file does not start with the magic \"glTF\"");
    c.json = parse_json(bytes, fail);
    return c;
  }
  c.binary = true;
  if (bytes.size() < 12) fail("", "cannot read the glTF: the binary glTF is truncated in its 12-byte header");
  const std::uint32_t version = u32(bytes, 4), length = u32(bytes, 8);
  // glTF 1.0's binary extension (KHR_binary_glTF) wrote container version 1.
  if (version == 1)
    fail("", "glTF 1.0 is not supported: relray reads glTF 2.0 (the binary container is version 1)");
  if (version != 2)
    fail("", "cannot read the glTF: unknown binary glTF container version " + std::to_string(version) +
                 " (expected 2)");
  if (length > bytes.size())
    fail("", "cannot read the glTF: the binary glTF is truncated: its header says " + std::to_string(length) +
                 " bytes, the file has " + std::to_string(bytes.size()));
  // Chunks (section 4.4.3): the JSON first, then an optional BIN; others are skipped.
  std::size_t at = 12;
  bool have_json = false;
  while (at < length) {
    if (length - at < 8) fail("", "cannot read the glTF: the binary glTF ends inside a chunk header");
    const std::uint32_t n = u32(bytes, at), type = u32(bytes, at + 4);
    if (n > length - at - 8)
      fail("", "cannot read the glTF: a chunk of " + std::to_string(n) + " bytes at byte " +
                   std::to_string(at) + " runs past the binary glTF's " + std::to_string(length) + " bytes");
    const std::size_t data = at + 8;
    if (!have_json) {
      if (type != 0x4E4F534Au) fail("", "cannot read the glTF: the binary glTF's first chunk is not JSON");
      c.json = parse_json(bytes.substr(data, n), fail);
      have_json = true;
    } else if (type == 0x004E4942u && c.bin.empty()) {
      c.bin.assign(bytes.begin() + std::ptrdiff_t(data), bytes.begin() + std::ptrdiff_t(data + n));
    }
    at = data + n;
  }
  if (!have_json) fail("", "cannot read the glTF: the binary glTF has no JSON chunk");
  return c;
}

void check_version(const nlohmann::json& j, const GltfFail& fail, const GltfWarn& warn) {
  if (!j.is_object()) fail("", "cannot read the glTF: expected a JSON object");
  const auto a = j.find("asset");
  if (a == j.end() || !a->is_object() || !a->contains("version"))
    fail("asset", "expected an object with the glTF \"version\" (glTF 2.0 section 3.2)");
  long major = 0, minor = 0;
  if (!parse_version((*a)["version"], major, minor)) {
    // glTF 1.0 files name their version "1.0" or "1.0.1"; anything else is unknown.
    const std::string s = (*a)["version"].is_string() ? (*a)["version"].get<std::string>() : "";
    if (s.rfind("1.", 0) == 0) fail("asset.version", "glTF 1.0 is not supported: relray reads glTF 2.0");
    fail("asset.version", "expected \"<major>.<minor>\", got " + util::printable((*a)["version"].dump()));
  }
  if (major == 1) fail("asset.version", "glTF 1.0 is not supported: relray reads glTF 2.0");
  if (major != 2)
    fail("asset.version", "glTF " + std::to_string(major) + "." + std::to_string(minor) +
                              " is not supported: relray reads glTF 2.0");
  if (const auto mv = a->find("minVersion"); mv != a->end()) {
    long mmaj = 0, mmin = 0;
    if (!parse_version(*mv, mmaj, mmin))
      fail("asset.minVersion", "expected \"<major>.<minor>\", got " + util::printable(mv->dump()));
    if (mmaj > major || (mmaj == major && mmin > minor))
      fail("asset.minVersion", "the minimum version " + mv->get<std::string>() + " is above the version " +
                                   (*a)["version"].get<std::string>());
    if (mmaj != 2 || mmin > 0)
      fail("asset.minVersion",
           "the file needs glTF " + mv->get<std::string>() + " or later: relray reads glTF 2.0");
  }
  if (minor > 0)
    warn("glTF " + std::to_string(major) + "." + std::to_string(minor) +
         " is read as glTF 2.0 (what a later minor version adds is ignored)");
}

} // namespace relray::scene::detail::gltf
