#include "relray/scene/sha256.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#include <immintrin.h>
#define RELRAY_SHA_X86 1
#endif

namespace relray::scene {

namespace {

// First 32 bits of the fractional parts of the cube roots of the first 64 primes.
alignas(16) constexpr std::array<std::uint32_t, 64> kRound = {
    0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
    0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
    0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
    0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
    0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
    0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
    0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
    0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2};

using State = std::array<std::uint32_t, 8>;
// Runs `blocks` consecutive 64-byte blocks into the state.
using BlockFn = void (*)(State& h, const unsigned char* data, std::size_t blocks);

constexpr std::uint32_t rotr(std::uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }

void compress(State& h, const unsigned char* block) {
  std::array<std::uint32_t, 64> w{};
  for (int i = 0; i < 16; ++i) // message words are big-endian
    w[i] = std::uint32_t(block[4 * i]) << 24 | std::uint32_t(block[4 * i + 1]) << 16 |
           std::uint32_t(block[4 * i + 2]) << 8 | std::uint32_t(block[4 * i + 3]);
  for (int i = 16; i < 64; ++i) {
    const std::uint32_t s0 = rotr(w[i - 15], 7) ^ rotr(w[i - 15], 18) ^ (w[i - 15] >> 3);
    const std::uint32_t s1 = rotr(w[i - 2], 17) ^ rotr(w[i - 2], 19) ^ (w[i - 2] >> 10);
    w[i] = w[i - 16] + s0 + w[i - 7] + s1;
  }
  std::uint32_t a = h[0], b = h[1], c = h[2], d = h[3], e = h[4], f = h[5], g = h[6], k = h[7];
  for (int i = 0; i < 64; ++i) {
    const std::uint32_t s1 = rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25);
    const std::uint32_t ch = (e & f) ^ (~e & g);
    const std::uint32_t t1 = k + s1 + ch + kRound[i] + w[i];
    const std::uint32_t s0 = rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22);
    const std::uint32_t maj = (a & b) ^ (a & c) ^ (b & c);
    const std::uint32_t t2 = s0 + maj;
    k = g;
    g = f;
    f = e;
    e = d + t1;
    d = c;
    c = b;
    b = a;
    a = t1 + t2;
  }
  h[0] += a;
  h[1] += b;
  h[2] += c;
  h[3] += d;
  h[4] += e;
  h[5] += f;
  h[6] += g;
  h[7] += k;
}

void blocks_portable(State& h, const unsigned char* data, std::size_t blocks) {
  for (std::size_t i = 0; i < blocks; ++i)
    compress(h, data + 64 * i);
}

#ifdef RELRAY_SHA_X86
// The block function on the x86 SHA extensions (Intel's "New Instructions Supporting the
// Secure Hash Algorithm on Intel Architecture Processors", 2013): sha256rnds2 does two
// rounds on the state held as ABEF and CDGH, sha256msg1/msg2 the message schedule, four
// words (one group of four rounds) per 128-bit register.
__attribute__((target("sha,ssse3,sse4.1"))) void blocks_x86(State& h, const unsigned char* data,
                                                            std::size_t blocks) {
  const __m128i kSwap = _mm_set_epi64x(0x0c0d0e0f08090a0bULL, 0x0405060700010203ULL); // big-endian words
  __m128i tmp = _mm_loadu_si128(reinterpret_cast<const __m128i*>(&h[0]));
  __m128i state1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(&h[4]));
  tmp = _mm_shuffle_epi32(tmp, 0xB1);               // CDAB
  state1 = _mm_shuffle_epi32(state1, 0x1B);         // EFGH
  __m128i state0 = _mm_alignr_epi8(tmp, state1, 8); // ABEF
  state1 = _mm_blend_epi16(state1, tmp, 0xF0);      // CDGH
  for (std::size_t b = 0; b < blocks; ++b, data += 64) {
    const __m128i abef = state0, cdgh = state1;
    __m128i w[4];
#pragma GCC unroll 16
    for (int g = 0; g < 16; ++g) {
      if (g < 4)
        w[g] = _mm_shuffle_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(data + 16 * g)), kSwap);
      __m128i msg = _mm_add_epi32(w[g % 4], _mm_load_si128(reinterpret_cast<const __m128i*>(&kRound[4 * g])));
      state1 = _mm_sha256rnds2_epu32(state1, state0, msg);
      if (g >= 3 && g < 15) { // words 4(g+1)..4(g+1)+3 of the schedule
        __m128i& next = w[(g + 1) % 4];
        next = _mm_add_epi32(next, _mm_alignr_epi8(w[g % 4], w[(g + 3) % 4], 4));
        next = _mm_sha256msg2_epu32(next, w[g % 4]);
      }
      msg = _mm_shuffle_epi32(msg, 0x0E);
      state0 = _mm_sha256rnds2_epu32(state0, state1, msg);
      if (g >= 1 && g <= 12) w[(g + 3) % 4] = _mm_sha256msg1_epu32(w[(g + 3) % 4], w[g % 4]);
    }
    state0 = _mm_add_epi32(state0, abef);
    state1 = _mm_add_epi32(state1, cdgh);
  }
  tmp = _mm_shuffle_epi32(state0, 0x1B);       // FEBA
  state1 = _mm_shuffle_epi32(state1, 0xB1);    // DCHG
  state0 = _mm_blend_epi16(tmp, state1, 0xF0); // DCBA
  state1 = _mm_alignr_epi8(state1, tmp, 8);    // HGFE
  _mm_storeu_si128(reinterpret_cast<__m128i*>(&h[0]), state0);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(&h[4]), state1);
}

bool cpu_has_sha() {
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (!__get_cpuid(1, &a, &b, &c, &d)) return false;
  const bool ssse3 = c & (1u << 9), sse41 = c & (1u << 19);
  if (!__get_cpuid_count(7, 0, &a, &b, &c, &d)) return false;
  return ssse3 && sse41 && (b & (1u << 29));
}
#endif

BlockFn pick() {
#ifdef RELRAY_SHA_X86
  if (cpu_has_sha()) return blocks_x86;
#endif
  return blocks_portable;
}

BlockFn fastest() {
  static const BlockFn f = pick();
  return f;
}

void update_with(BlockFn fn, State& h, std::array<unsigned char, 64>& block, std::size_t& fill,
                 std::uint64_t& length, std::string_view bytes) {
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  std::size_t n = bytes.size();
  length += n;
  if (fill > 0) {
    const std::size_t take = std::min(n, 64 - fill);
    std::memcpy(block.data() + fill, p, take);
    fill += take, p += take, n -= take;
    if (fill < 64) return;
    fn(h, block.data(), 1);
    fill = 0;
  }
  fn(h, p, n / 64);
  p += 64 * (n / 64);
  n %= 64;
  std::memcpy(block.data(), p, n);
  fill = n;
}

std::string hex_with(BlockFn fn, State& h, std::array<unsigned char, 64>& block, std::size_t fill,
                     std::uint64_t length) {
  // Padding: the tail, a 0x80 byte, zeros, and the message length in bits (big-endian),
  // which needs a second block when fewer than 9 bytes are left in the first.
  std::array<unsigned char, 128> tail{};
  std::memcpy(tail.data(), block.data(), fill);
  tail[fill] = 0x80;
  const std::size_t tail_len = fill + 9 <= 64 ? 64 : 128;
  const std::uint64_t bits = length * 8;
  for (int i = 0; i < 8; ++i)
    tail[tail_len - 1 - std::size_t(i)] = static_cast<unsigned char>(bits >> (8 * i));
  fn(h, tail.data(), tail_len / 64);

  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(64);
  for (std::uint32_t word : h)
    for (int shift = 28; shift >= 0; shift -= 4)
      out += kHex[(word >> shift) & 0xf];
  return out;
}

std::string digest(BlockFn fn, std::string_view bytes) {
  // Initial state: fractional parts of the square roots of the first 8 primes.
  State h = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  std::array<unsigned char, 64> block{};
  std::size_t fill = 0;
  std::uint64_t length = 0;
  update_with(fn, h, block, fill, length, bytes);
  return hex_with(fn, h, block, fill, length);
}

} // namespace

void Sha256::update(std::string_view bytes) { update_with(fastest(), h_, block_, fill_, length_, bytes); }

std::string Sha256::hex() { return hex_with(fastest(), h_, block_, fill_, length_); }

std::string sha256_hex(std::string_view bytes) { return digest(fastest(), bytes); }

bool sha256_uses_cpu_instructions() { return fastest() != blocks_portable; }

std::string sha256_hex_portable(std::string_view bytes) { return digest(blocks_portable, bytes); }

} // namespace relray::scene
