#include "files.h"

#include "relray/scene/limits.h"
#include "relray/util/message_text.h"
#include "relray/util/text_file.h"

#include <cctype>

namespace relray::scene::detail::gltf {

namespace {

std::string quoted(const std::string& uri) { return "\"" + util::printable(uri) + "\""; }

int hex(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// RFC 3986 section 3.1: scheme = ALPHA *( ALPHA / DIGIT / "+" / "-" / "." ), then ":",
// before any "/", "?" or "#".
bool has_scheme(const std::string& uri) {
  const std::size_t colon = uri.find(':');
  if (colon == std::string::npos || colon == 0 || !std::isalpha(static_cast<unsigned char>(uri[0])))
    return false;
  for (std::size_t i = 1; i < colon; ++i) {
    const unsigned char c = static_cast<unsigned char>(uri[i]);
    if (!std::isalnum(c) && c != '+' && c != '-' && c != '.') return false;
  }
  return true;
}

// `p` lies in `folder` or below it (both absolute and normalised).
bool inside(const std::filesystem::path& p, const std::filesystem::path& folder) {
  auto f = folder.begin(), q = p.begin();
  for (; f != folder.end(); ++f, ++q) {
    if (f->empty()) continue; // the trailing "" of a folder written with a final "/"
    if (q == p.end() || *q != *f) return false;
  }
  return true;
}

} // namespace

bool is_data_uri(const std::string& uri) { return uri.rfind("data:", 0) == 0; }

std::filesystem::path resolve_uri(const std::string& uri, const std::filesystem::path& folder,
                                  bool allow_outside, const std::string& where, const GltfFail& fail) {
  if (uri.empty()) fail(where, "expected a file name or a data: URI, got an empty string");
  if (has_scheme(uri))
    fail(where, quoted(uri) + ": relray reads only files named relative to the model (and data: URIs), not " +
                    util::printable(uri.substr(0, uri.find(':') + 1)) + " URIs");
  // Percent-decoding (RFC 3986 section 2.1); a "?" or "#" would start a query or a
  // fragment, which a file has not, so they stay part of the name only when encoded.
  std::string name;
  for (std::size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] != '%') {
      name += uri[i];
      continue;
    }
    const int hi = i + 2 < uri.size() ? hex(uri[i + 1]) : -1, lo = i + 2 < uri.size() ? hex(uri[i + 2]) : -1;
    if (hi < 0 || lo < 0) fail(where, quoted(uri) + ": expected %XX (two hex digits) after each \"%\"");
    name += char(hi * 16 + lo);
    i += 2;
  }
  if (name.find('\0') != std::string::npos) fail(where, quoted(uri) + ": the name holds a NUL byte (%00)");
  std::error_code ec;
  const std::filesystem::path base =
      std::filesystem::weakly_canonical(std::filesystem::absolute(folder, ec), ec);
  // `base / name` is `name` itself when `name` is absolute; weakly_canonical follows every
  // symbolic link that exists and removes "." and "..", so the test below sees where the
  // bytes really are.
  const std::filesystem::path path =
      std::filesystem::weakly_canonical(base / std::filesystem::path(name), ec);
  if (ec) fail(where, quoted(uri) + ": cannot resolve the name (" + ec.message() + ")");
  if (!allow_outside && !inside(path, base))
    fail(where, quoted(uri) + " lies outside the model's folder " + util::printable(base.string()) +
                    " (resolved to " + util::printable(path.string()) +
                    "); the gltf object's \"allow_outside_folder\": true allows it");
  return path;
}

std::vector<unsigned char> read_uri_file(const std::filesystem::path& path, const std::string& uri,
                                         const std::string& where, const GltfFail& fail) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    fail(where, quoted(uri) + " not found (resolved to " + util::printable(path.string()) + ")");
  std::string bytes;
  const std::string why = util::read_text_file(path, kMaxInputFileBytes, bytes);
  if (!why.empty())
    fail(where,
         "cannot read " + quoted(uri) + " (resolved to " + util::printable(path.string()) + "): " + why);
  return std::vector<unsigned char>(bytes.begin(), bytes.end());
}

} // namespace relray::scene::detail::gltf
