// The zlib format (RFC 1950: a deflate stream with its header and Adler-32), as OpenEXR's
// ZIP and ZIPS compressions store each line block, from one of two encoders: libdeflate
// (whole-buffer, about twice zlib's speed at level 1 for the same size on relray's EXR
// data: docs/outputs.md, "Compression and half floats") or zlib itself (what OpenEXR 3.1
// calls, for comparison).
#pragma once

#include <cstddef>
#include <vector>

namespace relray::util {

enum class DeflateEncoder { Libdeflate, Zlib };

// The most bytes zlib_compress can write for n bytes of input.
std::size_t zlib_bound(std::size_t n, DeflateEncoder encoder);

// Compresses in[0, n) at `level` (1-9) into out[0, capacity) (capacity at least
// zlib_bound(n)) and returns the stream's length. Deterministic: the same bytes for the same
// input, level and encoder. Throws std::runtime_error if the encoder fails (out of memory).
std::size_t zlib_compress(const unsigned char* in, std::size_t n, int level, DeflateEncoder encoder,
                          unsigned char* out, std::size_t capacity);

} // namespace relray::util
