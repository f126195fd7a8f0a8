#include "inline_mesh_text.h"

#include "relray/scene/limits.h"
#include "relray/util/sha256.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <exception>
#include <mutex>
#include <string_view>
#include <system_error>
#include <thread>

namespace relray::scene::detail {

namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// A structural walk over the top of a scene document: enough of JSON to find the values of
// objects[i].vertices and objects[i].triangles, nothing more. Any surprise ends the walk
// with no arrays found, and the fast path is not used.
class Structure {
public:
  explicit Structure(const std::string& text)
      : s_(text.data()), p_(text.data()), end_(text.data() + text.size()) {}

  std::vector<MeshArraySpan> run() {
    std::vector<MeshArraySpan> out;
    ws();
    if (!eat('{')) return {};
    ws();
    if (peek() == '}') return {};
    for (;;) {
      std::string_view key;
      if (!member_key(key)) return {};
      if (key == "objects" && peek() == '[') {
        if (!objects(out)) return {};
      } else if (!skip_value()) {
        return {};
      }
      ws();
      if (eat(',')) continue;
      if (eat('}')) return out;
      return {};
    }
  }

private:
  const char* s_;
  const char* p_;
  const char* end_;

  char peek() const { return p_ < end_ ? *p_ : '\0'; }
  bool eat(char c) {
    if (p_ < end_ && *p_ == c) {
      ++p_;
      return true;
    }
    return false;
  }
  void ws() {
    while (p_ < end_ && is_space(*p_))
      ++p_;
  }

  // A string at p_; `raw` is its text between the quotes, left empty when it holds an
  // escape (a key spelt with escapes is not taken for "objects" or "vertices").
  bool string(std::string_view& raw) {
    if (!eat('"')) return false;
    const char* b = p_;
    bool escaped = false;
    while (p_ < end_ && *p_ != '"') {
      if (*p_ == '\\') {
        escaped = true;
        ++p_;
        if (p_ == end_) return false;
      }
      ++p_;
    }
    if (p_ == end_) return false;
    raw = escaped ? std::string_view() : std::string_view(b, std::size_t(p_ - b));
    ++p_;
    return true;
  }

  // `"key" :` and the whitespace after it.
  bool member_key(std::string_view& key) {
    ws();
    if (!string(key)) return false;
    ws();
    if (!eat(':')) return false;
    ws();
    return true;
  }

  // Any value: a string, a container with everything in it, or a scalar token.
  bool skip_value() {
    ws();
    std::string_view raw;
    if (peek() == '"') return string(raw);
    if (peek() == '[' || peek() == '{') {
      int depth = 0;
      while (p_ < end_) {
        const char c = *p_;
        if (c == '"') {
          if (!string(raw)) return false;
          continue;
        }
        if (c == '[' || c == '{') ++depth;
        if (c == ']' || c == '}') {
          if (--depth == 0) {
            ++p_;
            return true;
          }
        }
        ++p_;
      }
      return false;
    }
    const char* b = p_;
    while (p_ < end_ && !is_space(*p_) && *p_ != ',' && *p_ != ']' && *p_ != '}')
      ++p_;
    return p_ > b;
  }

  // The top-level "objects" array, at its '['.
  bool objects(std::vector<MeshArraySpan>& out) {
    ++p_;
    ws();
    if (eat(']')) return true;
    for (std::size_t i = 0;; ++i) {
      ws();
      if (peek() == '{') {
        if (!object(i, out)) return false;
      } else if (!skip_value()) {
        return false;
      }
      ws();
      if (eat(',')) continue;
      return eat(']');
    }
  }

  bool object(std::size_t index, std::vector<MeshArraySpan>& out) {
    ++p_;
    ws();
    if (eat('}')) return true;
    for (;;) {
      std::string_view key;
      if (!member_key(key)) return false;
      const bool v = key == "vertices", t = key == "triangles";
      MeshArraySpan span;
      if ((v || t) && peek() == '[' && numeric_array(span)) {
        span.object = index;
        span.vertices = v;
        if (span.length >= kMinFastArrayLength) out.push_back(span);
      } else if (!skip_value()) {
        return false;
      }
      ws();
      if (eat(',')) continue;
      return eat('}');
    }
  }

  // An array of arrays of number characters, at its '[': its extent and its element count.
  // Leaves p_ where it was when it is not one. (This loop sees every byte of a mesh, hence
  // the table.)
  bool numeric_array(MeshArraySpan& span) {
    enum : unsigned char { kOther, kNumber, kOpen, kClose };
    static const auto kClass = [] {
      std::array<unsigned char, 256> c{};
      for (const char* q = "0123456789-+.eE, \t\n\r"; *q; ++q)
        c[static_cast<unsigned char>(*q)] = kNumber;
      c['['] = kOpen;
      c[']'] = kClose;
      return c;
    }();
    const char* b = p_;
    int depth = 0;
    std::size_t length = 0;
    for (const char* q = p_; q < end_; ++q) {
      switch (kClass[static_cast<unsigned char>(*q)]) {
      case kNumber:
        continue;
      case kOpen:
        if (++depth > 2) return false;
        length += depth == 2;
        continue;
      case kClose:
        if (--depth == 0) {
          span.begin = std::size_t(b - s_);
          span.end = std::size_t(q + 1 - s_);
          span.length = length;
          p_ = q + 1;
          return true;
        }
        continue;
      default:
        return false;
      }
    }
    return false;
  }
};

// One JSON number token (RFC 8259 grammar, nothing more), classified as nlohmann's lexer
// does: without fraction and exponent it is an integer.
struct Token {
  const char* begin;
  const char* end;
  bool negative;
  bool integer;
  int digits;              // of the integer part
  std::uint64_t magnitude; // of an integer token of at most 18 digits
};

bool scan_number(const char*& p, const char* end, Token& t) {
  t.begin = p;
  t.negative = p < end && *p == '-';
  if (t.negative) ++p;
  if (p == end) return false;
  const char* d = p;
  t.magnitude = 0;
  if (*p == '0') {
    ++p;
  } else if (*p >= '1' && *p <= '9') {
    while (p < end && *p >= '0' && *p <= '9') {
      t.magnitude = t.magnitude * 10 + std::uint64_t(*p - '0'); // wraps beyond 19 digits: unused then
      ++p;
    }
  } else {
    return false;
  }
  t.digits = int(p - d);
  t.integer = true;
  if (p < end && *p == '.') {
    ++p;
    if (p == end || !(*p >= '0' && *p <= '9')) return false;
    while (p < end && *p >= '0' && *p <= '9')
      ++p;
    t.integer = false;
  }
  if (p < end && (*p == 'e' || *p == 'E')) {
    ++p;
    if (p < end && (*p == '+' || *p == '-')) ++p;
    if (p == end || !(*p >= '0' && *p <= '9')) return false;
    while (p < end && *p >= '0' && *p <= '9')
      ++p;
    t.integer = false;
  }
  t.end = p;
  return true;
}

// The compact text nlohmann prints for the value it parsed from the token, appended to
// `out`: an integer token becomes a 64-bit integer printed in decimal (so "-0" prints "0"),
// any other a double printed by nlohmann's own shortest round-trip formatter.
void canonical_integer(std::int64_t v, std::string& out) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}
void canonical_double(double v, std::string& out) {
  char buf[64];
  char* e = nlohmann::detail::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, e);
}

// The double nlohmann gives for the token (get<double>() of what its lexer made): integers
// of up to 18 digits are exact int64 values converted to double; other tokens are rounded
// once, correctly (from_chars, as strtod). False for what the fast path leaves alone:
// longer integers (beyond any coordinate relray accepts) and numbers that overflow or
// underflow (nlohmann rejects the first and flushes the second; the generic path decides).
bool token_double(const Token& t, double& v, std::string& canonical) {
  if (t.integer) {
    if (t.digits > 18) return false;
    const std::int64_t i = t.negative ? -std::int64_t(t.magnitude) : std::int64_t(t.magnitude);
    v = double(i);
    canonical_integer(i, canonical);
    return true;
  }
  const auto r = std::from_chars(t.begin, t.end, v, std::chars_format::general);
  if (r.ec != std::errc() || r.ptr != t.end || !std::isfinite(v)) return false;
  canonical_double(v, canonical);
  return true;
}

// A vertex index as the generic path reads it (read_integer: an integer, or a float with
// an integral value), limited to int and >= 0; its range against the vertices is checked
// by the object parser.
bool token_index(const Token& t, int& index, std::string& canonical) {
  if (t.integer) {
    if (t.digits > 10 || t.magnitude > 2147483647u) return false;
    if (t.negative && t.magnitude != 0) return false; // "-0" is 0, as for nlohmann
    index = int(t.magnitude);
    canonical_integer(index, canonical);
    return true;
  }
  double d = 0.0;
  const auto r = std::from_chars(t.begin, t.end, d, std::chars_format::general);
  if (r.ec != std::errc() || r.ptr != t.end) return false;
  if (!(d >= 0.0 && d <= 2147483647.0 && d == std::floor(d))) return false; // -0.0 >= 0: index 0
  index = int(d);
  canonical_double(d, canonical);
  return true;
}

// Reads the array at [b, e) strictly: '[' then elements '[' n ',' n ',' n ']' separated by
// ',', then ']', with JSON whitespace between tokens. The canonical text goes through a
// buffer into the SHA-256.
class ArrayReader {
public:
  ArrayReader(const char* b, const char* e) : p_(b), end_(e) { text_.reserve(kFlush + 256); }

  bool read(MeshArray& a) {
    if (!eat('[')) return false;
    text_ += '[';
    for (std::size_t i = 0;; ++i) {
      if (i > 0) text_ += ',';
      ws();
      if (!eat('[')) return false;
      text_ += '[';
      if (a.span.vertices) {
        glm::dvec3 v;
        for (int k = 0; k < 3; ++k)
          if (!component(k, v[k])) return false;
        a.vertices.push_back(v);
      } else {
        glm::ivec3 t;
        for (int k = 0; k < 3; ++k)
          if (!index(k, t[k])) return false;
        a.triangles.push_back(t);
      }
      text_ += ']';
      ws();
      if (eat(',')) {
        if (text_.size() > kFlush) flush();
        continue;
      }
      if (!eat(']')) return false;
      break;
    }
    text_ += ']';
    flush();
    if (p_ != end_) return false;
    a.sha256 = sha_.hex();
    return true;
  }

private:
  static constexpr std::size_t kFlush = 1 << 16;
  const char* p_;
  const char* end_;
  std::string text_;
  util::Sha256 sha_;

  bool eat(char c) {
    if (p_ < end_ && *p_ == c) {
      ++p_;
      return true;
    }
    return false;
  }
  void ws() {
    while (p_ < end_ && is_space(*p_))
      ++p_;
  }
  void flush() {
    sha_.update(text_);
    text_.clear();
  }
  // The k-th number of a triple and the separator after it.
  bool number(int k, Token& t) {
    ws();
    if (!scan_number(p_, end_, t)) return false;
    ws();
    if (k < 2) {
      if (!eat(',')) return false;
      return true;
    }
    return eat(']');
  }
  bool component(int k, double& v) {
    Token t;
    if (!number(k, t) || !token_double(t, v, text_)) return false;
    if (k < 2) text_ += ',';
    // read_position's bound (limits.h): beyond it the generic path has the message.
    return std::abs(v) <= kMaxCoordinate;
  }
  bool index(int k, int& i) {
    Token t;
    if (!number(k, t) || !token_index(t, i, text_)) return false;
    if (k < 2) text_ += ',';
    return true;
  }
};

} // namespace

std::vector<MeshArraySpan> locate_mesh_arrays(const std::string& text) { return Structure(text).run(); }

MeshArray* InlineMeshes::find(const std::string& path) {
  for (MeshArray& a : arrays)
    if (a.path == path && !a.taken) return &a;
  return nullptr;
}

InlineMeshes read_mesh_arrays(const std::string& text, const std::vector<MeshArraySpan>& spans) {
  // The arrays are independent (a mesh has two of similar cost: 3 doubles a vertex, 3
  // integers a triangle, twice as many triangles), so they are read on up to as many threads
  // as the machine has; each result depends only on its own text.
  std::vector<MeshArray> read(spans.size());
  std::vector<char> ok(spans.size(), 0);
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  std::exception_ptr error;
  auto work = [&] {
    for (std::size_t i; (i = next++) < spans.size();) {
      try {
        MeshArray& a = read[i];
        a.span = spans[i];
        a.path = key_path(index_path("objects", a.span.object), a.span.vertices ? "vertices" : "triangles");
        if (a.span.vertices)
          a.vertices.reserve(a.span.length);
        else
          a.triangles.reserve(a.span.length);
        ok[i] = ArrayReader(text.data() + a.span.begin, text.data() + a.span.end).read(a);
      } catch (...) { // out of memory: reported once all threads are done
        const std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  const std::size_t workers =
      std::min<std::size_t>(spans.size(), std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::thread> threads;
  for (std::size_t k = 1; k < workers; ++k) {
    try {
      threads.emplace_back(work);
    } catch (const std::system_error&) {
      break; // no more threads: the others do the work
    }
  }
  work();
  for (std::thread& t : threads)
    t.join();
  if (error) std::rethrow_exception(error);

  InlineMeshes out;
  for (std::size_t i = 0; i < spans.size(); ++i)
    if (ok[i]) out.arrays.push_back(std::move(read[i])); // the others are left to nlohmann
  if (out.arrays.empty()) return out;
  std::size_t at = 0; // the text before `at` is in out.rest
  for (const MeshArray& a : out.arrays) {
    out.rest.append(text, at, a.span.begin - at);
    out.rest += "[]";
    at = a.span.end;
  }
  out.rest.append(text, at, std::string::npos);
  return out;
}

} // namespace relray::scene::detail
