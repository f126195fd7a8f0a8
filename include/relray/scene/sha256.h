// SHA-256 (FIPS 180-4) of a byte string, for the scene file hash stored in the output
// metadata and the digests of long arrays in the header's compact scene. Self-contained so
// that the scene module needs no crypto library; on x86 CPUs with the SHA extensions the
// block function uses them (about 5x faster: a 40 MB scene file costs 25 ms, not 150 ms).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace relray::scene {

// Lower-case hexadecimal digest (64 characters) of `bytes`.
std::string sha256_hex(std::string_view bytes);

// The same digest computed piecewise: update() with consecutive parts of the message, then
// hex() once.
class Sha256 {
public:
  void update(std::string_view bytes);
  std::string hex(); // pads the message; the object is finished afterwards

private:
  std::array<std::uint32_t, 8> h_ = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                                     0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  std::array<unsigned char, 64> block_{}; // a partial block
  std::size_t fill_ = 0;                  // bytes in block_
  std::uint64_t length_ = 0;              // message bytes so far
};

// For tests: whether the CPU's SHA instructions are used, and the digest of `bytes` by the
// portable block function alone.
bool sha256_uses_cpu_instructions();
std::string sha256_hex_portable(std::string_view bytes);

} // namespace relray::scene
