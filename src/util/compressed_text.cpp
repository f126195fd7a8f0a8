#include "relray/util/compressed_text.h"

#include <array>
#include <stdexcept>
#include <zlib.h>

namespace relray::util {

namespace {

constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

std::string base64(const unsigned char* p, std::size_t n) {
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (std::size_t i = 0; i < n; i += 3) {
    const unsigned v =
        unsigned(p[i]) << 16 | (i + 1 < n ? unsigned(p[i + 1]) << 8 : 0u) | (i + 2 < n ? p[i + 2] : 0u);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < n ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < n ? kAlphabet[v & 63] : '=';
  }
  return out;
}

std::string unbase64(std::string_view s) {
  std::array<int, 256> value;
  value.fill(-1);
  for (int i = 0; i < 64; ++i)
    value[static_cast<unsigned char>(kAlphabet[i])] = i;
  if (s.size() % 4 != 0) throw std::runtime_error("base64 text of a length not a multiple of 4");
  std::string out;
  out.reserve(s.size() / 4 * 3);
  for (std::size_t i = 0; i < s.size(); i += 4) {
    unsigned v = 0;
    int pad = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      const char c = s[i + k];
      if (c == '=' && i + 4 == s.size() && k >= 2) {
        ++pad;
        v <<= 6;
        continue;
      }
      const int d = value[static_cast<unsigned char>(c)];
      if (d < 0 || pad > 0) throw std::runtime_error("not base64 text");
      v = v << 6 | unsigned(d);
    }
    out += char((v >> 16) & 255);
    if (pad < 2) out += char((v >> 8) & 255);
    if (pad < 1) out += char(v & 255);
  }
  return out;
}

} // namespace

std::string deflate_base64(std::string_view text) {
  uLongf size = compressBound(uLong(text.size()));
  std::string buf(size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(buf.data()), &size, reinterpret_cast<const Bytef*>(text.data()),
                uLong(text.size()), 9) != Z_OK)
    throw std::runtime_error("zlib could not compress the text");
  return base64(reinterpret_cast<const unsigned char*>(buf.data()), size);
}

std::string inflate_base64(std::string_view encoded) {
  const std::string z = unbase64(encoded);
  z_stream s{};
  if (inflateInit(&s) != Z_OK) throw std::runtime_error("zlib: cannot start decompressing");
  s.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(z.data()));
  s.avail_in = uInt(z.size());
  std::string out;
  std::array<char, 65536> chunk;
  int rc = Z_OK;
  while (rc == Z_OK) {
    s.next_out = reinterpret_cast<Bytef*>(chunk.data());
    s.avail_out = uInt(chunk.size());
    rc = inflate(&s, Z_NO_FLUSH);
    out.append(chunk.data(), chunk.size() - s.avail_out);
  }
  inflateEnd(&s);
  if (rc != Z_STREAM_END) throw std::runtime_error("not a complete zlib stream");
  return out;
}

} // namespace relray::util
