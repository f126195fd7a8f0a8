#include "json_reader.h"

#include "relray/scene/limits.h"
#include "relray/util/message_text.h"

#include "relray/relativity/velocity.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>

namespace relray::scene::detail {

namespace {

// Edit distance, to suggest the allowed key a misspelt one was meant to be.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

bool is_identifier(const std::string& key) {
  if (key.empty()) return false;
  return std::all_of(key.begin(), key.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

// A string that spells a number: a likely quoting mistake or a NaN/inf from --set.
std::string numeric_string_hint(const Json& v) {
  if (!v.is_string()) return "";
  const std::string& s = v.get_ref<const std::string&>();
  if (s.empty()) return "";
  char* end = nullptr;
  const double d = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return "";
  if (!std::isfinite(d)) return " (NaN and infinity are not valid values; give a finite number)";
  return " (write the number without quotes)";
}

// Exact integer value of a JSON number, if it has one that fits in long long.
std::optional<long long> integral_value(const Json& v) {
  if (v.is_number_integer() && !v.is_number_unsigned()) return v.get<long long>();
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u <= std::uint64_t(std::numeric_limits<long long>::max())) return static_cast<long long>(u);
    return std::nullopt;
  }
  if (v.is_number_float()) {
    const double d = v.get<double>();
    // 2^62 keeps the conversion exact and far from overflow.
    if (std::isfinite(d) && d == std::floor(d) && std::abs(d) < 4.611686018427388e18)
      return static_cast<long long>(d);
  }
  return std::nullopt;
}

} // namespace

void Context::fail(const std::string& path, const std::string& what) const {
  std::string msg = file_ + ": " + (path.empty() ? std::string("(top level)") : path) + ": " + what;
  // The last override that covers the path is the one that set the offending value.
  for (auto it = overrides_.rbegin(); it != overrides_.rend(); ++it) {
    const std::string& p = it->path;
    const bool covers = path == p || (path.size() > p.size() && path.compare(0, p.size(), p) == 0 &&
                                      (path[p.size()] == '.' || path[p.size()] == '['));
    if (covers) {
      msg += " (set by --set " + it->text + ")";
      break;
    }
  }
  throw SceneError(msg);
}

std::string key_path(const std::string& parent, const std::string& key) {
  // Replacing invalid UTF-8 (only a --set value can hold it) keeps dump() from throwing.
  if (!is_identifier(key))
    return parent + "[" + Json(key).dump(-1, ' ', false, Json::error_handler_t::replace) + "]";
  return parent.empty() ? key : parent + "." + key;
}

std::string index_path(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

std::string format_double(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, res.ptr);
}

std::string describe_value(const Json& value) {
  switch (value.type()) {
  case Json::value_t::null:
    return "null";
  case Json::value_t::boolean:
    return value.get<bool>() ? "true" : "false";
  case Json::value_t::number_float:
    return format_double(value.get<double>());
  case Json::value_t::number_integer:
  case Json::value_t::number_unsigned:
    return value.dump();
  case Json::value_t::string: {
    // Quoted and escaped; long strings cut at a character boundary, never inside UTF-8.
    const std::string s = value.dump(-1, ' ', false, Json::error_handler_t::replace);
    if (s.size() <= 60) return "the string " + s;
    return "the string " + util::clip_utf8(std::string_view(s).substr(0, s.size() - 1), 56) + "\"";
  }
  case Json::value_t::object:
    return value.empty() ? "an empty object" : "an object";
  case Json::value_t::array:
    return value.size() == 1 ? "an array of 1 element"
                             : "an array of " + std::to_string(value.size()) + " elements";
  default:
    return "a value of an unsupported type";
  }
}

bool Range::contains(double v) const {
  const bool lo_ok = lo_open ? v > lo : v >= lo;
  const bool hi_ok = hi_open ? v < hi : v <= hi;
  return lo_ok && hi_ok;
}

std::string Range::text() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi)
    return std::string("in ") + (lo_open ? "(" : "[") + format_double(lo) + ", " + format_double(hi) +
           (hi_open ? ")" : "]");
  if (has_lo) return (lo_open ? "> " : ">= ") + format_double(lo);
  if (has_hi) return (hi_open ? "< " : "<= ") + format_double(hi);
  return "";
}

std::string expect_number(const Range& range) {
  const std::string r = range.text();
  return r.empty() ? "a number" : "a number " + r;
}

std::string expect_integer(long long lo, long long hi) {
  if (hi == std::numeric_limits<int>::max() || hi == std::numeric_limits<long long>::max())
    return "an integer >= " + std::to_string(lo);
  return "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
}

double read_number(const Context& ctx, const Json& v, const std::string& path, const Range& range) {
  if (!v.is_number())
    ctx.fail(path,
             "expected " + expect_number(range) + ", got " + describe_value(v) + numeric_string_hint(v));
  const double d = v.get<double>();
  if (!std::isfinite(d))
    ctx.fail(path, "expected a finite " + expect_number(range).substr(2) + ", got " + describe_value(v));
  if (!range.contains(d)) ctx.fail(path, "expected " + expect_number(range) + ", got " + describe_value(v));
  return d;
}

long long read_integer(const Context& ctx, const Json& v, const std::string& path, long long lo,
                       long long hi) {
  const std::optional<long long> i = v.is_number() ? integral_value(v) : std::nullopt;
  if (!i || *i < lo || *i > hi)
    ctx.fail(path,
             "expected " + expect_integer(lo, hi) + ", got " + describe_value(v) + numeric_string_hint(v));
  return *i;
}

std::uint64_t read_uint64(const Context& ctx, const Json& v, const std::string& path) {
  if (v.is_number_unsigned()) return v.get<std::uint64_t>();
  if (v.is_number_integer() && v.get<long long>() >= 0) return static_cast<std::uint64_t>(v.get<long long>());
  // Floats only where every integer is exact (2^53), so that a seed means what it says.
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (d >= 0 && d == std::floor(d) && d <= 9007199254740992.0) return static_cast<std::uint64_t>(d);
  }
  ctx.fail(path, "expected a non-negative integer (at most 2^64 - 1), got " + describe_value(v) +
                     numeric_string_hint(v));
}

bool read_bool(const Context& ctx, const Json& v, const std::string& path) {
  if (!v.is_boolean()) ctx.fail(path, "expected true or false, got " + describe_value(v));
  return v.get<bool>();
}

std::string read_string(const Context& ctx, const Json& v, const std::string& path) {
  if (!v.is_string()) ctx.fail(path, "expected a string, got " + describe_value(v));
  return v.get<std::string>();
}

std::string read_choice(const Context& ctx, const Json& v, const std::string& path,
                        std::initializer_list<const char*> choices) {
  return read_choice(ctx, v, path, std::vector<const char*>(choices));
}

std::string read_choice(const Context& ctx, const Json& v, const std::string& path,
                        const std::vector<const char*>& choices) {
  std::string list;
  for (const char* c : choices)
    list += (list.empty() ? "\"" : ", \"") + std::string(c) + "\"";
  if (v.is_string()) {
    const std::string& s = v.get_ref<const std::string&>();
    for (const char* c : choices)
      if (s == c) return s;
  }
  ctx.fail(path, "expected one of " + list + ", got " + describe_value(v));
}

glm::dvec3 read_vec3(const Context& ctx, const Json& v, const std::string& path) {
  if (!v.is_array() || v.size() != 3)
    ctx.fail(path, "expected an array of 3 numbers [x, y, z], got " + describe_value(v));
  glm::dvec3 out;
  for (int i = 0; i < 3; ++i)
    out[i] = read_number(ctx, v[std::size_t(i)], index_path(path, std::size_t(i)));
  return out;
}

glm::dvec3 read_position(const Context& ctx, const Json& v, const std::string& path) {
  const glm::dvec3 p = read_vec3(ctx, v, path);
  for (int i = 0; i < 3; ++i)
    if (std::abs(p[i]) > kMaxCoordinate)
      ctx.fail(index_path(path, std::size_t(i)),
               "expected a coordinate with magnitude <= " + format_double(kMaxCoordinate) +
                   " scene units (rays are traced in single precision), got " + format_double(p[i]));
  return p;
}

glm::dvec3 read_direction(const Context& ctx, const Json& v, const std::string& path) {
  if (!v.is_array() || v.size() != 3)
    ctx.fail(path, "expected a non-zero direction [x, y, z], got " + describe_value(v));
  const glm::dvec3 d = read_vec3(ctx, v, path);
  try {
    // The relativity helper normalises without under/overflow for tiny or huge inputs.
    return relativity::unit_direction(d, "direction");
  } catch (const relativity::VelocityError&) {
    ctx.fail(path, "expected a non-zero direction [x, y, z], got " +
                       v.dump(-1, ' ', false, Json::error_handler_t::replace));
  }
}

const Json& read_array(const Context& ctx, const Json& v, const std::string& path, const std::string& of) {
  if (!v.is_array()) ctx.fail(path, "expected an array of " + of + ", got " + describe_value(v));
  return v;
}

ObjectReader::ObjectReader(const Context& ctx, const Json& value, std::string path)
    : ctx_(&ctx), value_(&value), path_(std::move(path)) {
  if (!value.is_object()) ctx.fail(path_, "expected an object, got " + describe_value(value));
}

const Json* ObjectReader::find(const std::string& key) {
  if (std::find(read_.begin(), read_.end(), key) == read_.end()) read_.push_back(key);
  const auto it = value_->find(key);
  return it == value_->end() ? nullptr : &*it;
}

void ObjectReader::missing(const std::string& key, const std::string& expected) {
  if (!missing_) missing_.emplace(key, expected);
}

const Json* ObjectReader::require(const std::string& key, const std::string& expected) {
  const Json* v = find(key);
  if (!v) missing(key, expected);
  return v;
}

void ObjectReader::planned(const std::string& key, std::string message) {
  planned_.emplace_back(key, std::move(message));
}

std::string ObjectReader::known_keys() const {
  std::string list;
  for (const std::string& k : read_)
    list += (list.empty() ? "" : ", ") + k;
  return list;
}

void ObjectReader::finish() const {
  for (const auto& [key, member] : value_->items()) {
    if (std::find(read_.begin(), read_.end(), key) != read_.end()) continue;
    const std::string list = known_keys();
    for (const auto& [planned_key, message] : planned_)
      if (planned_key == key) ctx_->fail(path_of(key), message + "; allowed keys: " + list);
    std::string best;
    std::size_t best_distance = 3; // suggest only close matches
    for (const std::string& known : read_) {
      // A truncated key ("fov" for "fov_deg") is as good a guess as a typo.
      const bool prefix = key.size() >= 3 && known.rfind(key, 0) == 0;
      const std::size_t d = prefix ? 1 : edit_distance(key, known);
      if (d < best_distance) best_distance = d, best = known;
    }
    std::string msg = "unknown key";
    if (!best.empty()) msg += " (did you mean \"" + best + "\"?)";
    msg += list.empty() ? "; no keys are allowed here" : "; allowed keys: " + list;
    ctx_->fail(path_of(key), msg);
  }
  if (missing_)
    ctx_->fail(path_of(missing_->first), "missing required key (expected " + missing_->second + ")");
}

// Required typed members: absent, the key is recorded as missing and a placeholder returned.
double ObjectReader::number(const std::string& key, const Range& range, std::optional<double> fallback) {
  const Json* v = find(key);
  if (v) return read_number(*ctx_, *v, path_of(key), range);
  if (!fallback) missing(key, expect_number(range));
  return fallback.value_or(std::numeric_limits<double>::quiet_NaN());
}

long long ObjectReader::integer(const std::string& key, long long lo, long long hi,
                                std::optional<long long> fallback) {
  const Json* v = find(key);
  if (v) return read_integer(*ctx_, *v, path_of(key), lo, hi);
  if (!fallback) missing(key, expect_integer(lo, hi));
  return fallback.value_or(lo);
}

bool ObjectReader::boolean(const std::string& key, std::optional<bool> fallback) {
  const Json* v = find(key);
  if (v) return read_bool(*ctx_, *v, path_of(key));
  if (!fallback) missing(key, "true or false");
  return fallback.value_or(false);
}

std::string ObjectReader::string(const std::string& key, std::optional<std::string> fallback) {
  const Json* v = find(key);
  if (v) return read_string(*ctx_, *v, path_of(key));
  if (!fallback) missing(key, "a string");
  return fallback.value_or(std::string());
}

namespace {
const glm::dvec3 kNoVector(std::numeric_limits<double>::quiet_NaN());
}

glm::dvec3 ObjectReader::position(const std::string& key, std::optional<glm::dvec3> fallback) {
  const Json* v = find(key);
  if (v) return read_position(*ctx_, *v, path_of(key));
  if (!fallback) missing(key, "an array of 3 numbers [x, y, z]");
  return fallback.value_or(kNoVector);
}

glm::dvec3 ObjectReader::vec3(const std::string& key, std::optional<glm::dvec3> fallback) {
  const Json* v = find(key);
  if (v) return read_vec3(*ctx_, *v, path_of(key));
  if (!fallback) missing(key, "an array of 3 numbers [x, y, z]");
  return fallback.value_or(kNoVector);
}

glm::dvec3 ObjectReader::direction(const std::string& key, std::optional<glm::dvec3> fallback) {
  const Json* v = find(key);
  if (v) return read_direction(*ctx_, *v, path_of(key));
  if (!fallback) missing(key, "a non-zero direction [x, y, z]");
  return fallback.value_or(kNoVector);
}

void check_format_key(const Context& ctx, ObjectReader& r, const std::string& expected,
                      const std::string& kind, bool name_other_versions) {
  const Json* f = r.find("format");
  if (!f) ctx.fail("format", "missing required key (expected \"" + expected + "\"; is this " + kind + "?)");
  const std::string format = read_string(ctx, *f, "format");
  const std::string family = expected.substr(0, expected.rfind('/') + 1);
  if (name_other_versions && format.rfind(family, 0) == 0 && format != expected)
    ctx.fail("format",
             "unsupported format version \"" + format + "\"; this relray reads \"" + expected + "\"");
  // A --set value may be any bytes: replaced, not thrown on, if it is not UTF-8.
  if (format != expected)
    ctx.fail("format", "expected \"" + expected + "\", got " +
                           Json(format).dump(-1, ' ', false, Json::error_handler_t::replace));
}

} // namespace relray::scene::detail
