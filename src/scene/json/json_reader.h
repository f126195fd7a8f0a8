// Internal to the scene module: typed, validating access to nlohmann::json values.
//
// Every reader takes the JSON path of the value it reads, so that each failure becomes a
// SceneError of the form `<file>: <json.path>: expected <what>, got <found>`. Section
// parsers (camera_parser.cpp, object_parser.cpp, ...) are built only from these readers,
// which keeps the message format and the strictness (finite numbers, exact integers,
// known keys only: ObjectReader::finish) in one place.
#pragma once

#include "relray/scene/scene.h"
#include "relray/scene/scene_error.h"

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

namespace relray::scene::detail {

using Json = nlohmann::json;

// An override that was applied to the JSON: its canonical path and the --set text, so
// that an error in a value that came from the command line says so.
struct AppliedOverride {
  std::string path;
  std::string text;
};

struct InlineMeshes; // inline_mesh_text.h

// What every reader needs to build a message: the file name and the applied overrides.
class Context {
public:
  explicit Context(std::string file, std::vector<AppliedOverride> overrides = {},
                   std::filesystem::path base_dir = {})
      : file_(std::move(file)), overrides_(std::move(overrides)), base_dir_(std::move(base_dir)) {}

  const std::string& file() const { return file_; }
  // The folder that relative file names in the scene are resolved against (the scene
  // file's folder).
  const std::filesystem::path& base_dir() const { return base_dir_; }
  // Throws SceneError("<file>: <path>: <what>"), adding "(set by --set ...)" when the
  // value at `path` came from an override.
  [[noreturn]] void fail(const std::string& path, const std::string& what) const;
  // The mesh arrays the loader's fast path read from the text (inline_mesh_text.h), which
  // the document holds as [] placeholders; nullptr when there are none. The object parser
  // moves them into the scene.
  InlineMeshes* inline_meshes() const { return inline_meshes_; }
  void set_inline_meshes(InlineMeshes* m) { inline_meshes_ = m; }

private:
  std::string file_;
  std::vector<AppliedOverride> overrides_;
  std::filesystem::path base_dir_;
  InlineMeshes* inline_meshes_ = nullptr;
};

// Path building: `parent.key` (or `parent["odd key"]` for keys that are not plain
// identifiers) and `parent[i]`. The root has the empty path.
std::string key_path(const std::string& parent, const std::string& key);
std::string index_path(const std::string& parent, std::size_t index);

// "-1", "2.5", "nan", "true", "the string \"abc\"", "an object", "an array of 2 elements".
std::string describe_value(const Json& value);
// Shortest round-trip text of a double ("0.1", "1e-09", "inf").
std::string format_double(double value);

// A constraint on a number, printed as "> 0", ">= 0", "in (0, 180)" or "in [0, 1]".
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  static Range any() { return {}; }
  static Range greater(double lo) { return {lo, std::numeric_limits<double>::infinity(), true, false}; }
  static Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
  static Range open(double lo, double hi) { return {lo, hi, true, true}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }

  bool contains(double v) const;
  std::string text() const; // "" when unconstrained
};

// Free readers of one value at `path`.
double read_number(const Context& ctx, const Json& v, const std::string& path, const Range& range = {});
// An integer in [lo, hi]; 3.0 counts as an integer, 2.5 does not.
long long read_integer(const Context& ctx, const Json& v, const std::string& path, long long lo,
                       long long hi = std::numeric_limits<int>::max());
std::uint64_t read_uint64(const Context& ctx, const Json& v, const std::string& path);
bool read_bool(const Context& ctx, const Json& v, const std::string& path);
std::string read_string(const Context& ctx, const Json& v, const std::string& path);
// One of `choices`; the message lists them.
std::string read_choice(const Context& ctx, const Json& v, const std::string& path,
                        std::initializer_list<const char*> choices);
std::string read_choice(const Context& ctx, const Json& v, const std::string& path,
                        const std::vector<const char*>& choices);
// [x, y, z] of finite numbers.
glm::dvec3 read_vec3(const Context& ctx, const Json& v, const std::string& path);
// A non-zero [x, y, z], returned unit length.
glm::dvec3 read_direction(const Context& ctx, const Json& v, const std::string& path);
// A point in scene units: a vec3 with every |component| <= kMaxCoordinate (limits.h).
glm::dvec3 read_position(const Context& ctx, const Json& v, const std::string& path);
// Checks that `v` is an array (the message says what its elements should be).
const Json& read_array(const Context& ctx, const Json& v, const std::string& path, const std::string& of);

// A JSON object under validation, read the way pbrt's ParameterDictionary and Mitsuba's
// Properties are: every access records the key as known, and finish() then reports the
// keys nobody read. So the keys an object accepts are exactly the keys its parser reads
// (for the object's model: a plane's keys are unknown on a sphere), written once.
//
// Values are checked as they are read. A missing required key is recorded and reported
// by finish(), after any unread key: a misspelt required key is reported as the unknown
// key it is, with the keys read as the allowed ones. A parser therefore reads every key
// first, calls finish(), and only then uses required values or checks several together.
class ObjectReader {
public:
  // Fails unless `value` is an object.
  ObjectReader(const Context& ctx, const Json& value, std::string path);

  const Context& ctx() const { return *ctx_; }
  const std::string& path() const { return path_; }
  std::string path_of(const std::string& key) const { return key_path(path_, key); }
  const Json& json() const { return *value_; }

  // The member, or nullptr when absent; the key is known from now on. An explicit null is
  // not "absent": it fails the type check, so that a stray null never selects a default.
  const Json* find(const std::string& key);
  bool has(const std::string& key) { return find(key) != nullptr; }
  // A member that must be given. When absent, records "missing required key (expected
  // <expected>)" for finish() and returns nullptr.
  const Json* require(const std::string& key, const std::string& expected);

  // Typed members. With a fallback the key is optional; without one it is required, and
  // when absent the result (NaN, or "" for a string) is a placeholder until finish().
  double number(const std::string& key, const Range& range, std::optional<double> fallback = {});
  long long integer(const std::string& key, long long lo, long long hi,
                    std::optional<long long> fallback = {});
  bool boolean(const std::string& key, std::optional<bool> fallback = {});
  std::string string(const std::string& key, std::optional<std::string> fallback = {});
  glm::dvec3 vec3(const std::string& key, std::optional<glm::dvec3> fallback = {});
  glm::dvec3 position(const std::string& key, std::optional<glm::dvec3> fallback = {});
  glm::dvec3 direction(const std::string& key, std::optional<glm::dvec3> fallback = {});

  // A key the format reserves for a later version: finish() reports it, when present,
  // with `message` (and the allowed keys) instead of as an unknown key.
  void planned(const std::string& key, std::string message);

  // Reports the first member (in the object's order) whose key was not read: "unknown
  // key", a "did you mean" among the keys read and "allowed keys: <the keys read, in
  // reading order>"; else the first missing required key. Call once, after every read.
  void finish() const;

private:
  void missing(const std::string& key, const std::string& expected);
  std::string known_keys() const; // the keys read, in reading order, comma separated

  const Context* ctx_;
  const Json* value_;
  std::string path_;
  std::vector<std::string> read_;                              // keys read, in order
  std::vector<std::pair<std::string, std::string>> planned_;   // key, message
  std::optional<std::pair<std::string, std::string>> missing_; // first missing key, expectation
};

// The document's "format" key, checked before any other key so that a JSON file of another
// kind gets that message instead of a list of unknown keys. `kind` names what `expected`
// is for the missing-key hint ("a relray scene"). With `name_other_versions`, a value of
// the same family (up to the last '/' of `expected`, e.g. "relray-scene/2") is reported as
// an unsupported version.
void check_format_key(const Context& ctx, ObjectReader& r, const std::string& expected,
                      const std::string& kind, bool name_other_versions);

// Expectation texts shared by readers and the "missing required key" messages.
std::string expect_number(const Range& range);
std::string expect_integer(long long lo, long long hi);

} // namespace relray::scene::detail
