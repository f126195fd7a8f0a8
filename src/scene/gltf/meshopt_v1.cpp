#include "meshopt_v1.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace relray::scene::detail::gltf {

namespace {

constexpr std::size_t kGroup = 16;     // elements per delta group
constexpr std::size_t kMaxBlock = 256; // elements per attribute block at most
constexpr std::size_t kTailMin = 24;   // version 1's minimum tail (padding included)

// Bits per delta for the 2-bit group header, by the byte's control mode (0 or 1).
constexpr int kBits[2][4] = {{0, 1, 2, 4}, {1, 2, 4, 8}};

struct Reader {
  const unsigned char* p;
  const unsigned char* end; // the tail padding and tail block are never read as data
  bool take(std::size_t n, const unsigned char*& at) {
    if (std::size_t(end - p) < n) return false;
    at = p;
    p += n;
    return true;
  }
};

// One byte position's data block: 2-bit headers per group of 16, then each group's
// packed deltas, a delta of all ones (the sentinel) followed by its real byte.
bool decode_bytes(Reader& r, unsigned char* row, std::size_t aligned, const int bits_of[4]) {
  const std::size_t groups = aligned / kGroup;
  const unsigned char* header = nullptr;
  if (!r.take((groups + 3) / 4, header)) return false;
  for (std::size_t g = 0; g < groups; ++g) {
    const int bits = bits_of[(header[g / 4] >> (2 * (g % 4))) & 3];
    unsigned char* out = row + g * kGroup;
    const unsigned char* packed = nullptr;
    if (bits == 0) {
      std::memset(out, 0, kGroup);
      continue;
    }
    if (!r.take(kGroup * std::size_t(bits) / 8, packed)) return false;
    if (bits == 8) {
      std::memcpy(out, packed, kGroup);
      continue;
    }
    const unsigned sentinel = (1u << bits) - 1;
    for (std::size_t i = 0; i < kGroup; ++i) {
      // 1-bit deltas from the least significant bit up; 2- and 4-bit ones from the most.
      unsigned v = bits == 1   ? (packed[i / 8] >> (i % 8)) & 1u
                   : bits == 2 ? (packed[i / 4] >> (6 - 2 * (i % 4))) & 3u
                               : (packed[i / 2] >> (4 - 4 * (i % 2))) & 15u;
      if (v == sentinel) {
        const unsigned char* extra = nullptr;
        if (!r.take(1, extra)) return false;
        v = *extra;
      }
      out[i] = static_cast<unsigned char>(v);
    }
  }
  return true;
}

template <typename T> T unzigzag(T v) { return T((v & 1) ? ~(v >> 1) : (v >> 1)); }

std::uint32_t rotl(std::uint32_t v, unsigned r) { return r == 0 ? v : (v << r) | (v >> (32 - r)); }

// One attribute block of `n` elements: per 4-byte channel, its control byte's four modes
// and then the deltas from the previous element (`last` before the first), undone by the
// channel's mode from the tail.
const char* decode_block(Reader& r, unsigned char* out, std::size_t n, std::size_t stride,
                         unsigned char* last, const unsigned char* channels) {
  const std::size_t aligned = (n + kGroup - 1) / kGroup * kGroup;
  const unsigned char* control = nullptr;
  if (!r.take(stride / 4, control)) return "the stream ends inside a block's control header";
  std::array<unsigned char, 4 * kMaxBlock> rows{};
  for (std::size_t k = 0; k < stride; k += 4) {
    for (std::size_t j = 0; j < 4; ++j) {
      const int mode = (control[k / 4] >> (2 * j)) & 3;
      unsigned char* row = rows.data() + j * aligned;
      if (mode == 3) { // literal deltas, one byte per element
        const unsigned char* lit = nullptr;
        if (!r.take(n, lit)) return "the stream ends inside literal deltas";
        std::memcpy(row, lit, n);
      } else if (mode == 2) { // all deltas zero
        std::memset(row, 0, aligned);
      } else if (!decode_bytes(r, row, aligned, kBits[mode])) {
        return "the stream ends inside a data block";
      }
    }
    const unsigned ch = channels[k / 4], cmode = ch & 15, high = ch >> 4;
    if (cmode > 2 || (cmode < 2 && high != 0)) return "a channel mode is invalid";
    const unsigned char* b[4] = {rows.data(), rows.data() + aligned, rows.data() + 2 * aligned,
                                 rows.data() + 3 * aligned};
    if (cmode == 0) { // byte deltas, zigzag
      for (std::size_t j = 0; j < 4; ++j) {
        unsigned char p = last[k + j];
        for (std::size_t i = 0; i < n; ++i)
          out[i * stride + k + j] = p = static_cast<unsigned char>(unzigzag<unsigned char>(b[j][i]) + p);
      }
    } else if (cmode == 1) { // 2-byte deltas, zigzag, little-endian
      for (std::size_t h = 0; h < 4; h += 2) {
        std::uint16_t p = std::uint16_t(last[k + h] | last[k + h + 1] << 8);
        for (std::size_t i = 0; i < n; ++i) {
          const std::uint16_t e = std::uint16_t(b[h][i] | b[h + 1][i] << 8);
          p = std::uint16_t(unzigzag<std::uint16_t>(e) + p);
          out[i * stride + k + h] = static_cast<unsigned char>(p & 255);
          out[i * stride + k + h + 1] = static_cast<unsigned char>(p >> 8);
        }
      }
    } else { // 4-byte XOR deltas, rotated left by `high` when encoded
      std::uint32_t p = std::uint32_t(last[k]) | std::uint32_t(last[k + 1]) << 8 |
                        std::uint32_t(last[k + 2]) << 16 | std::uint32_t(last[k + 3]) << 24;
      for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t e = std::uint32_t(b[0][i]) | std::uint32_t(b[1][i]) << 8 |
                                std::uint32_t(b[2][i]) << 16 | std::uint32_t(b[3][i]) << 24;
        p ^= rotl(e, (32 - high) & 31);
        for (std::size_t j = 0; j < 4; ++j)
          out[i * stride + k + j] = static_cast<unsigned char>(p >> (8 * j));
      }
    }
  }
  std::memcpy(last, out + (n - 1) * stride, stride);
  return nullptr;
}

} // namespace

std::string decode_meshopt_attributes_v1(unsigned char* out, std::size_t count, std::size_t stride,
                                         const unsigned char* in, std::size_t size) {
  if (stride == 0 || stride % 4 != 0 || stride > 256 || count == 0) return "invalid element layout";
  if (size < 1 || in[0] != 0xa1) return "expected the header byte 0xa1";
  // The tail: the baseline element and one channel mode byte per 4 bytes, padded in
  // front with zeros to at least 24 bytes.
  const std::size_t tail = stride + stride / 4, tail_pad = std::max(tail, kTailMin);
  if (size - 1 < tail_pad) return "the stream is shorter than its tail";
  unsigned char last[256];
  std::memcpy(last, in + size - tail, stride);
  const unsigned char* channels = in + size - tail + stride;
  Reader r{in + 1, in + size - tail_pad};
  const std::size_t block = std::min<std::size_t>((8192 / stride) & ~(kGroup - 1), kMaxBlock);
  for (std::size_t at = 0; at < count; at += block)
    if (const char* why =
            decode_block(r, out + at * stride, std::min(block, count - at), stride, last, channels))
      return why;
  if (r.p != r.end) return "bytes remain between the last block and the tail";
  return "";
}

void decode_meshopt_filter_color(unsigned char* data, std::size_t count, std::size_t stride) {
  const bool wide = stride == 8;
  const double top = wide ? 65535.0 : 255.0;
  for (std::size_t i = 0; i < count; ++i) {
    unsigned char* e = data + i * stride;
    std::uint32_t c[4];
    for (std::size_t k = 0; k < 4; ++k)
      c[k] = wide ? std::uint32_t(e[2 * k] | e[2 * k + 1] << 8) : e[k];
    // The alpha component's highest set bit is bit K-1: `as` = 2^K - 1.
    std::uint32_t as = c[3];
    as |= as >> 1;
    as |= as >> 2;
    as |= as >> 4;
    as |= as >> 8;
    // Y unsigned, Co and Cg signed (two's complement in the component's width).
    const int y = int(c[0]);
    const int co = wide ? int(std::int16_t(c[1])) : int(std::int8_t(c[1]));
    const int cg = wide ? int(std::int16_t(c[2])) : int(std::int8_t(c[2]));
    int a = int(c[3] & (as >> 1));
    a = (a << 1) | (a & 1);
    const int rgba[4] = {y + co - cg, y + cg, y - co - cg, a};
    const float ss = as ? float(top) / float(as) : 0.0f;
    for (std::size_t k = 0; k < 4; ++k) {
      const double v = std::clamp(double(std::lround(float(rgba[k]) * ss)), 0.0, top);
      const std::uint32_t u = std::uint32_t(v);
      if (wide) {
        e[2 * k] = static_cast<unsigned char>(u & 255);
        e[2 * k + 1] = static_cast<unsigned char>(u >> 8);
      } else {
        e[k] = static_cast<unsigned char>(u);
      }
    }
  }
}

} // namespace relray::scene::detail::gltf
