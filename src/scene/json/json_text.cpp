#include "json_text.h"

#include <algorithm>
#include <cstddef>
#include <variant>

namespace relray::scene::detail {

namespace {

// "line L, column C" (both 1-based) of the byte at `index`.
std::string line_column(const std::string& text, std::size_t index) {
  index = std::min(index, text.size());
  const std::size_t line =
      1 + std::size_t(std::count(text.begin(), text.begin() + std::ptrdiff_t(index), '\n'));
  const std::size_t last_nl = index == 0 ? std::string::npos : text.rfind('\n', index - 1);
  const std::size_t column = last_nl == std::string::npos ? index + 1 : index - last_nl;
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

// nlohmann's message without its "[json.exception.parse_error.101] parse error at line
// 3, column 3: " prefix, since we print our own position.
std::string bare_message(const std::string& what) {
  std::string s = what;
  if (!s.empty() && s[0] == '[') {
    const std::size_t close = s.find("] ");
    if (close != std::string::npos) s = s.substr(close + 2);
  }
  if (s.rfind("parse error", 0) == 0) {
    const std::size_t colon = s.find(": ");
    if (colon != std::string::npos) s = s.substr(colon + 2);
  }
  return s;
}

// SAX handler that builds the DOM like nlohmann's own, but rejects duplicate keys and
// keeps the error position (also for number overflow, which json::parse reports
// without one).
class DomBuilder {
public:
  static constexpr std::size_t kMaxDepth = 64;
  Json root;
  std::string error_path; // set for a duplicate key
  std::string error_what; // set for any error
  std::size_t error_index = 0;

  bool null() { return put(Json(nullptr)); }
  bool boolean(bool v) { return put(Json(v)); }
  bool number_integer(Json::number_integer_t v) { return put(Json(v)); }
  bool number_unsigned(Json::number_unsigned_t v) { return put(Json(v)); }
  bool number_float(Json::number_float_t v, const Json::string_t&) { return put(Json(v)); }
  bool string(Json::string_t& v) { return put(Json(std::move(v))); }
  bool binary(Json::binary_t&) { return false; } // JSON text has no binary values
  bool start_object(std::size_t) { return open(Json::object()); }
  bool start_array(std::size_t) { return open(Json::array()); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }

  bool key(Json::string_t& k) {
    if (stack_.back()->contains(k)) {
      error_path = key_path(paths_.back(), k);
      error_what = "duplicate key (each key may appear only once in an object)";
      return false;
    }
    key_ = k;
    return true;
  }

  bool parse_error(std::size_t position, const std::string& last_token, const Json::exception& ex) {
    error_what = bare_message(ex.what());
    // The position is one past the last byte read. When the culprit is a whole token (a
    // misplaced literal, a number too large), the lexer has read all of it, and its
    // first byte is the place to point at.
    const std::size_t end = position == 0 ? 0 : position - 1;
    bool whole_token = ex.id == 406;
    for (const char* kind : {"string", "number", "true", "false", "null"})
      if (error_what.find(std::string("unexpected ") + kind + " literal") != std::string::npos)
        whole_token = true;
    error_index = whole_token && last_token.size() <= position ? position - last_token.size() : end;
    return false;
  }

private:
  std::vector<Json*> stack_;       // open containers, innermost last
  std::vector<std::string> paths_; // their JSON paths
  std::string key_;                // key of the next member of the innermost object

  // Inserts `v` where the parser is and returns it with its path.
  std::pair<Json*, std::string> insert(Json&& v) {
    if (stack_.empty()) {
      root = std::move(v);
      return {&root, ""};
    }
    Json& top = *stack_.back();
    if (top.is_array()) {
      top.push_back(std::move(v));
      return {&top.back(), index_path(paths_.back(), top.size() - 1)};
    }
    Json& slot = top[key_];
    slot = std::move(v);
    return {&slot, key_path(paths_.back(), key_)};
  }
  bool put(Json&& v) {
    insert(std::move(v));
    return true;
  }
  // Pointers to open containers stay valid: only the innermost one grows.
  bool open(Json&& container) {
    // No scene needs deep nesting; the cap keeps hostile files from costing memory and
    // time quadratic in their depth (every open container keeps its path).
    if (stack_.size() >= kMaxDepth) {
      error_path = paths_.back();
      error_what = "JSON nested deeper than " + std::to_string(kMaxDepth) + " levels";
      return false;
    }
    auto [ptr, path] = insert(std::move(container));
    stack_.push_back(ptr);
    paths_.push_back(std::move(path));
    return true;
  }
  bool close() {
    stack_.pop_back();
    paths_.pop_back();
    return true;
  }
};

// One step of an override path: an object key or an array index.
using Segment = std::variant<std::string, std::size_t>;

[[noreturn]] void override_error(const std::string& file, const std::string& text, const std::string& what) {
  throw SceneError(file + ": --set " + text + ": " + what);
}

// Splits `camera.velocity.beta`, `objects[0].radius` or `materials["a b"].type`.
std::vector<Segment> parse_path(const std::string& path, const std::string& file, const std::string& text) {
  std::vector<Segment> out;
  std::size_t i = 0;
  auto bad = [&](const std::string& why) {
    override_error(file, text,
                   "bad path \"" + path + "\" at character " + std::to_string(i + 1) + ": " + why +
                       " (expected keys separated by '.' and array indices like [0])");
  };
  while (i < path.size()) {
    if (path[i] == '[') {
      const std::size_t close = path.find(']', i);
      if (close == std::string::npos) bad("unclosed '['");
      const std::string inner = path.substr(i + 1, close - i - 1);
      if (inner.size() >= 2 && inner.front() == '"' && inner.back() == '"') {
        out.emplace_back(inner.substr(1, inner.size() - 2));
      } else {
        if (inner.empty() ||
            !std::all_of(inner.begin(), inner.end(), [](char c) { return c >= '0' && c <= '9'; }))
          bad("an array index must be a non-negative integer");
        if (inner.size() > 9) bad("array index too large");
        out.emplace_back(std::size_t(std::stoul(inner)));
      }
      i = close + 1;
      if (i < path.size() && path[i] == '.') {
        ++i;
        if (i == path.size()) bad("empty key after '.'");
      }
      continue;
    }
    std::size_t end = i;
    while (end < path.size() && path[end] != '.' && path[end] != '[')
      ++end;
    if (end == i) bad("empty key");
    out.emplace_back(path.substr(i, end - i));
    i = end;
    if (i < path.size() && path[i] == '.') {
      ++i;
      if (i == path.size()) bad("empty key after '.'");
    }
  }
  if (out.empty()) bad("empty path");
  return out;
}

} // namespace

Json parse_json_text(const std::string& text, const std::string& file) {
  DomBuilder builder;
  if (Json::sax_parse(text, &builder)) return std::move(builder.root);
  if (!builder.error_path.empty())
    throw SceneError(file + ": " + builder.error_path + ": " + builder.error_what);
  if (builder.error_what.empty()) builder.error_what = "invalid JSON";
  throw SceneError(file + ": " + line_column(text, builder.error_index) +
                   ": JSON syntax error: " + builder.error_what);
}

AppliedOverride apply_override(Json& root, const std::string& text, const std::string& file,
                               const OverrideHook& before_set) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos) override_error(file, text, "expected path=value");
  const std::string path_text = text.substr(0, eq);
  const std::string value_text = text.substr(eq + 1);
  const std::vector<Segment> segments = parse_path(path_text, file, text);

  // JSON first (numbers, booleans, arrays, objects, quoted strings); anything else,
  // like foo.exr, is meant as a plain string.
  // The same depth-capped builder as for files, so a hostile value cannot recurse deeply.
  Json value;
  {
    DomBuilder builder;
    if (Json::sax_parse(value_text, &builder)) {
      value = std::move(builder.root);
    } else {
      if (builder.error_what.find("nested deeper") != std::string::npos)
        override_error(file, text, builder.error_what);
      value = value_text;
    }
  }

  if (!root.is_object()) override_error(file, text, "the scene's top level is not an object");
  Json* node = &root;
  std::string path;
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const bool last = s + 1 == segments.size();
    if (const auto* key = std::get_if<std::string>(&segments[s])) {
      // A missing (or null) parent becomes an object, so that --set can add sections.
      if (node->is_null()) *node = Json::object();
      if (!node->is_object())
        override_error(file, text,
                       (path.empty() ? "(top level)" : path) + " is " + describe_value(*node) +
                           ", not an object, so it has no key \"" + *key + "\"");
      if (last && before_set) before_set(path, *key, value, *node);
      path = key_path(path, *key);
      node = &(*node)[*key];
    } else {
      const std::size_t index = std::get<std::size_t>(segments[s]);
      if (node->is_null())
        override_error(file, text, path + " does not exist, so it has no index " + std::to_string(index));
      if (!node->is_array())
        override_error(file, text,
                       (path.empty() ? "(top level)" : path) + " is " + describe_value(*node) +
                           ", not an array, so it has no index " + std::to_string(index));
      if (index >= node->size())
        override_error(file, text,
                       "index " + std::to_string(index) + " is out of range: " + path + " has " +
                           std::to_string(node->size()) + " element" + (node->size() == 1 ? "" : "s"));
      path = index_path(path, index);
      node = &(*node)[index];
    }
  }
  *node = std::move(value);
  return {path, text};
}

} // namespace relray::scene::detail
