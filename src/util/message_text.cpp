#include "relray/util/message_text.h"

#include <cstdio>

namespace relray::util {

namespace {

// Length of the valid UTF-8 sequence starting at s[i] (1 to 4), or 0 when the bytes there
// are not one: overlong forms, surrogates and code points beyond U+10FFFF are invalid
// (RFC 3629 section 4).
std::size_t utf8_length(std::string_view s, std::size_t i, unsigned& cp) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned c = b(i);
  std::size_t n;
  unsigned min;
  if (c < 0x80) {
    cp = c;
    return 1;
  } else if ((c & 0xE0) == 0xC0) {
    n = 2, cp = c & 0x1F, min = 0x80;
  } else if ((c & 0xF0) == 0xE0) {
    n = 3, cp = c & 0x0F, min = 0x800;
  } else if ((c & 0xF8) == 0xF0) {
    n = 4, cp = c & 0x07, min = 0x10000;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((b(i + k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (b(i + k) & 0x3F);
  }
  if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return n;
}

// The largest cut <= `at` that does not split a UTF-8 sequence.
std::size_t boundary_at_or_before(std::string_view s, std::size_t at) {
  if (at >= s.size()) return s.size();
  while (at > 0 && (static_cast<unsigned char>(s[at]) & 0xC0) == 0x80)
    --at;
  return at;
}

bool opens_quote(std::string_view s, std::size_t i) {
  if (i == 0) return true;
  const char p = s[i - 1];
  return p == ' ' || p == '(' || p == '[' || p == '=' || p == ':' || p == ',';
}

bool closes_quote(std::string_view s, std::size_t i) {
  if (s[i] == '"') return true;
  if (i + 1 >= s.size()) return true;
  const char n = s[i + 1];
  return !((n >= 'a' && n <= 'z') || (n >= 'A' && n <= 'Z') || (n >= '0' && n <= '9'));
}

} // namespace

std::string printable(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  char buf[16];
  for (std::size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c == '\n') {
      out += "\\n", ++i;
    } else if (c == '\r') {
      out += "\\r", ++i;
    } else if (c == '\t') {
      out += "\\t", ++i;
    } else if (c < 0x20 || c == 0x7F) {
      std::snprintf(buf, sizeof buf, "\\x%02X", c);
      out += buf, ++i;
    } else if (c < 0x80) {
      out += char(c), ++i;
    } else {
      unsigned cp = 0;
      const std::size_t n = utf8_length(s, i, cp);
      if (n == 0) {
        std::snprintf(buf, sizeof buf, "\\x%02X", c);
        out += buf, ++i;
      } else if (cp >= 0x80 && cp <= 0x9F) {
        std::snprintf(buf, sizeof buf, "\\u{%02X}", cp);
        out += buf, i += n;
      } else {
        out.append(s.substr(i, n)), i += n;
      }
    }
  }
  return out;
}

std::string clip_utf8(std::string_view s, std::size_t max_bytes) {
  if (s.size() <= max_bytes) return std::string(s);
  return std::string(s.substr(0, boundary_at_or_before(s, max_bytes))) + "...";
}

std::string message_line(std::string_view text, std::size_t max_quoted, std::size_t max_total) {
  const std::string p = printable(text);
  const std::string_view s = p;
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    const char q = s[i];
    if ((q == '"' || q == '\'') && opens_quote(s, i)) {
      std::size_t j = i + 1;
      while (j < s.size() && !(s[j] == q && closes_quote(s, j)))
        ++j;
      const std::string_view inner = s.substr(i + 1, j - i - 1);
      out += q;
      out += inner.size() > max_quoted ? clip_utf8(inner, max_quoted) : std::string(inner);
      if (j < s.size()) out += q;
      i = j + 1;
      continue;
    }
    out += q;
    ++i;
  }
  if (out.size() <= max_total) return out;
  const std::string_view o = out;
  const std::size_t head = boundary_at_or_before(o, max_total * 2 / 3);
  std::size_t tail = boundary_at_or_before(o, o.size() - max_total / 3);
  return std::string(o.substr(0, head)) + " [... " + std::to_string(tail - head) + " bytes ...] " +
         std::string(o.substr(tail));
}

} // namespace relray::util
