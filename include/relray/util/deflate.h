// The zlib format (RFC 1950: a deflate stream with its header and Adler-32), as OpenEXR's
// ZIP and ZIPS compressions store each line block, from one of three encoders: libdeflate
// (whole-buffer, about 2.4 times zlib's speed at level 1 for the same size: the EXR
// writer's), zlib itself (what OpenEXR 3.1 calls) or Intel's ISA-L (igzip, its level 1:
// about 3.4 times libdeflate's speed for 4-5 % more bytes, but its streams vary between
// runs in relray's process); the last two for comparison. Measured in docs/outputs.md,
// "Compression and half floats".
#pragma once

#include <cstddef>
#include <vector>

namespace relray::util {

enum class DeflateEncoder { Isal, Libdeflate, Zlib };

// The most bytes zlib_compress can write for n bytes of input.
std::size_t zlib_bound(std::size_t n, DeflateEncoder encoder);

// Compresses in[0, n) at `level` (1-9) into out[0, capacity) (capacity at least
// zlib_bound(n)) and returns the stream's length. libdeflate and zlib are deterministic:
// the same bytes for the same input and level; ISA-L is not always (docs/outputs.md, "Why
// not Intel ISA-L"). ISA-L takes level 1 only (its level 1; std::invalid_argument
// otherwise); a block it cannot fit in the bound is encoded by libdeflate instead.
// Throws std::runtime_error if the encoder fails (out of memory).
std::size_t zlib_compress(const unsigned char* in, std::size_t n, int level, DeflateEncoder encoder,
                          unsigned char* out, std::size_t capacity);

} // namespace relray::util
