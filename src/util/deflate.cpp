#include "relray/util/deflate.h"

#include <algorithm>
#include <cstdint>
#include <isa-l/igzip_lib.h>
#include <libdeflate.h>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>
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

// ISA-L's level 1 with its default work buffer, one per thread: the benchmark's and the
// tests' comparison encoder, not the EXR writer's. In relray's process about one block in
// 3000 compressed to another valid stream of the same bytes than the same call made again
// at once, so files would not be reproducible (docs/outputs.md, "Why not Intel ISA-L").
std::size_t isal_compress(const unsigned char* in, std::size_t n, unsigned char* out, std::size_t capacity) {
  thread_local std::vector<std::uint8_t> level_buf(ISAL_DEF_LVL1_DEFAULT);
  // Zeroed first: isal_deflate_stateless_init sets only some of the stream's fields, and
  // ISA-L 2.30's stateless deflate reads others (valgrind: "conditional jump depends on
  // uninitialised value", from this stack variable). This did not make its streams
  // reproducible (above).
  isal_zstream s{};
  isal_deflate_stateless_init(&s);
  s.level = 1;
  s.level_buf = level_buf.data();
  s.level_buf_size = std::uint32_t(level_buf.size());
  s.gzip_flag = IGZIP_ZLIB;
  s.end_of_stream = 1;
  s.flush = NO_FLUSH;
  s.next_in = const_cast<std::uint8_t*>(in); // (ISA-L's field is not const; it only reads)
  s.avail_in = std::uint32_t(n);
  s.next_out = out;
  s.avail_out = std::uint32_t(std::min<std::size_t>(capacity, UINT32_MAX));
  const int rc = isal_deflate_stateless(&s);
  if (rc == COMP_OK) return s.total_out;
  if (rc == STATELESS_OVERFLOW) return 0; // not within the bound: the caller uses libdeflate
  throw std::runtime_error("ISA-L: isal_deflate_stateless failed (" + std::to_string(rc) + ")");
}

} // namespace

std::size_t zlib_bound(std::size_t n, DeflateEncoder encoder) {
  // libdeflate's bound does not depend on the compressor (a null one is allowed).
  // ISA-L's blocks are kept only where they fit libdeflate's bound (else libdeflate's).
  return encoder == DeflateEncoder::Zlib ? std::size_t(compressBound(uLong(n)))
                                         : libdeflate_zlib_compress_bound(nullptr, n);
}

std::size_t zlib_compress(const unsigned char* in, std::size_t n, int level, DeflateEncoder encoder,
                          unsigned char* out, std::size_t capacity) {
  if (level < 1 || level > 9)
    throw std::invalid_argument("zlib level " + std::to_string(level) + " is not in 1-9");
  if (capacity < zlib_bound(n, encoder))
    throw std::invalid_argument("zlib_compress: capacity below zlib_bound");
  if (encoder == DeflateEncoder::Isal && level != 1)
    throw std::invalid_argument("ISA-L: level " + std::to_string(level) + " is not 1, the one relray uses");
  if (encoder == DeflateEncoder::Isal && n <= std::size_t(UINT32_MAX)) {
    const std::size_t got = isal_compress(in, n, out, capacity);
    if (got > 0) return got;
  }
  if (encoder != DeflateEncoder::Zlib) {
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
