#include "relray/util/deflate.h"

#include <libdeflate.h>
#include <memory>
#include <stdexcept>
#include <string>
#include <zlib.h>

namespace relray::util {

namespace {

struct FreeCompressor {
  void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
};

// One compressor per level and thread: allocating one costs more than compressing a small
// block, and a compressor must not be shared between threads (libdeflate.h).
libdeflate_compressor& compressor(int level) {
  thread_local std::unique_ptr<libdeflate_compressor, FreeCompressor> per_level[10];
  std::unique_ptr<libdeflate_compressor, FreeCompressor>& c = per_level[level];
  if (!c) c.reset(libdeflate_alloc_compressor(level));
  if (!c) throw std::runtime_error("libdeflate: cannot allocate a compressor (out of memory)");
  return *c;
}

} // namespace

std::size_t zlib_bound(std::size_t n, DeflateEncoder encoder) {
  // libdeflate's bound does not depend on the compressor (a null one is allowed).
  return encoder == DeflateEncoder::Libdeflate ? libdeflate_zlib_compress_bound(nullptr, n)
                                               : std::size_t(compressBound(uLong(n)));
}

std::size_t zlib_compress(const unsigned char* in, std::size_t n, int level, DeflateEncoder encoder,
                          unsigned char* out, std::size_t capacity) {
  if (level < 1 || level > 9)
    throw std::invalid_argument("zlib level " + std::to_string(level) + " is not in 1-9");
  if (capacity < zlib_bound(n, encoder))
    throw std::invalid_argument("zlib_compress: capacity below zlib_bound");
  if (encoder == DeflateEncoder::Libdeflate) {
    const std::size_t got = libdeflate_zlib_compress(&compressor(level), in, n, out, capacity);
    if (got == 0) throw std::runtime_error("libdeflate: the stream did not fit its own bound");
    return got;
  }
  uLongf len = uLongf(capacity);
  if (compress2(out, &len, in, uLong(n), level) != Z_OK)
    throw std::runtime_error("zlib: compress2 failed (out of memory)");
  return std::size_t(len);
}

} // namespace relray::util
