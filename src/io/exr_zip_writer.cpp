#include "exr_zip_writer.h"

#include "file_output.h"
#include "relray/io/exr.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfVersion.h>
#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>
#include <vector>

namespace relray::io {

namespace {

// A channel's values as the block needs them: its first value and its bytes per value.
struct Plane {
  const char* base;
  std::size_t bytes;
};

// OpenEXR's ZIP pre-processing (ImfZip.cpp) of a block's raw bytes (its lines one after
// another, each line the rows of its channels in the header's order): the bytes reordered,
// those at even offsets first (E), then those at odd offsets (O), then each byte of t = E ++ O
// replaced by its difference to the one before, plus 128 (mod 256), so that the smooth high
// bytes of neighbouring values become runs for deflate: out[0] = t[0], out[k] = t[k] -
// t[k - 1] + 128. Done straight from the channels' rows, without gathering the raw block
// first: every row holds an even number of bytes (2 or 4 per value), so each row gives one
// contiguous run of E and one of O, and only the byte before each run (the previous row's
// last even or odd byte; for O's first, E's last) crosses rows. Plain loops over restrict
// pointers, which the compiler vectorises.
class BlockPredictor {
public:
  // `n`: the block's raw size (even); `last_even`: the block's last byte at an even offset.
  BlockPredictor(unsigned char* out, std::size_t n, unsigned char last_even)
      : e_(out), o_(out + n / 2), carry_o_(last_even) {}
  void add_row(const unsigned char* __restrict row, std::size_t bytes) {
    const std::size_t half = bytes / 2;
    unsigned char* __restrict e = e_;
    unsigned char* __restrict o = o_;
    e[0] = static_cast<unsigned char>(row[0] - carry_e_ + 128);
    for (std::size_t i = 1; i < half; ++i)
      e[i] = static_cast<unsigned char>(row[2 * i] - row[2 * i - 2] + 128);
    o[0] = static_cast<unsigned char>(row[1] - carry_o_ + 128);
    for (std::size_t i = 1; i < half; ++i)
      o[i] = static_cast<unsigned char>(row[2 * i + 1] - row[2 * i - 1] + 128);
    carry_e_ = row[bytes - 2];
    carry_o_ = row[bytes - 1];
    e_ += half;
    o_ += half;
  }

private:
  unsigned char* e_;
  unsigned char* o_;
  unsigned char carry_e_ = 128; // t[0] is kept as it is: t[0] - 128 + 128
  unsigned char carry_o_;
};

// Little-endian, as the file stores every integer (x86 and ARM Linux are little-endian;
// OpenEXR's Xdr writes the same bytes).
template <class T> void put_le(std::vector<char>& b, T v) {
  static_assert(std::endian::native == std::endian::little, "relray writes EXR on little-endian hosts only");
  const std::size_t at = b.size();
  b.resize(at + sizeof v);
  std::memcpy(b.data() + at, &v, sizeof v);
}

// Imf's rule for the version field's long-names flag (ImfHeader.cpp, usesLongNames): an
// attribute name, attribute type name or channel name of 32 characters or more.
bool uses_long_names(const Imf::Header& h) {
  for (Imf::Header::ConstIterator i = h.begin(); i != h.end(); ++i)
    if (std::strlen(i.name()) >= 32 || std::strlen(i.attribute().typeName()) >= 32) return true;
  for (Imf::ChannelList::ConstIterator i = h.channels().begin(); i != h.channels().end(); ++i)
    if (std::strlen(i.name()) >= 32) return true;
  return false;
}

// An Imf::OStream collecting the header in memory.
class MemoryStream : public Imf::OStream {
public:
  MemoryStream() : Imf::OStream("header") {}
  void write(const char c[], int n) override {
    if (pos_ + std::size_t(n) > bytes.size()) bytes.resize(pos_ + std::size_t(n));
    std::memcpy(bytes.data() + pos_, c, std::size_t(n));
    pos_ += std::size_t(n);
  }
  uint64_t tellp() override { return pos_; }
  void seekp(uint64_t pos) override { pos_ = pos; }
  std::vector<char> bytes;

private:
  std::size_t pos_ = 0;
};

// The offset table, filled in at the end (as Imf::OutputFile fills in its own).
void finish(util::OutputFile& f, std::uint64_t table_at, const std::vector<char>& table) {
  const std::uint64_t end = f.position();
  f.seek(table_at);
  f.write(table.data(), table.size());
  f.seek(end);
}

} // namespace

void write_zip_exr(util::OutputFile& f, const Imf::Header& header, const Imf::FrameBuffer& fb, int threads,
                   util::DeflateEncoder encoder, std::size_t window_bytes) {
  header.sanityCheck(); // what Imf::OutputFile checks before it writes
  const Imf::Compression comp = header.compression();
  if (comp != Imf::ZIP_COMPRESSION && comp != Imf::ZIPS_COMPRESSION)
    throw IoError("write_zip_exr: the header's compression is not ZIP or ZIPS");
  if (header.lineOrder() != Imf::INCREASING_Y) throw IoError("write_zip_exr: expected increasing line order");
  const Imath::Box2i dw = header.dataWindow();
  const int width = dw.max.x - dw.min.x + 1, height = dw.max.y - dw.min.y + 1;
  const int lines = comp == Imf::ZIP_COMPRESSION ? 16 : 1; // per block (ImfCompressor.cpp)
  const int level = header.zipCompressionLevel();

  // The channels in the header's order (sorted by name: the order of each line's values).
  std::vector<Plane> planes;
  std::size_t line_bytes = 0;
  for (Imf::ChannelList::ConstIterator c = header.channels().begin(); c != header.channels().end(); ++c) {
    const Imf::Slice* s = fb.findSlice(c.name());
    if (!s || s->type != c.channel().type || c.channel().xSampling != 1 || c.channel().ySampling != 1)
      throw IoError(std::string("write_zip_exr: channel ") + c.name() + " has no planar slice of its type");
    const std::size_t bytes = s->type == Imf::HALF ? 2 : 4;
    if (std::size_t(s->xStride) != bytes || std::size_t(s->yStride) != bytes * std::size_t(width))
      throw IoError(std::string("write_zip_exr: channel ") + c.name() + " is not planar");
    planes.push_back({s->base, bytes});
    line_bytes += bytes * std::size_t(width);
  }
  if (planes.empty()) throw IoError("write_zip_exr: the header has no channels");

  // A block's size is a 32-bit field of the file.
  if (std::size_t(lines) * line_bytes > std::size_t(INT32_MAX))
    throw IoError("write_zip_exr: a line block of " + std::to_string(std::size_t(lines) * line_bytes) +
                  " bytes does not fit the format's 32-bit block size");
  // Magic, version, header (Imf's own serialisation), then the offset table, filled in at
  // the end (as Imf::OutputFile fills in its own), then the blocks.
  const std::size_t nblocks = std::size_t((height + lines - 1) / lines);
  MemoryStream head;
  {
    std::vector<char> mv;
    put_le<std::int32_t>(mv, Imf::MAGIC);
    put_le<std::int32_t>(mv, Imf::EXR_VERSION | (uses_long_names(header) ? Imf::LONG_NAMES_FLAG : 0));
    head.write(mv.data(), int(mv.size()));
  }
  header.writeTo(head);
  const std::uint64_t table_at = f.position() + head.bytes.size();
  f.write(head.bytes.data(), head.bytes.size());
  f.write(std::vector<char>(8 * nblocks, 0).data(), 8 * nblocks);

  // The blocks, compressed independently (each one's bytes depend on its lines alone),
  // each predicted straight from the channels' rows into a buffer of the thread that
  // compresses it (BlockPredictor) and compressed into an output buffer that is reused from block to block:
  // fresh buffers of a block's bound for every block cost a page fault per 4 KiB (measured: 7.5 % of a 1080p
  // render and write in the kernel's page clearing). On one thread each block is written as soon as it is
  // compressed; on several, through a pipeline (read in order, compress in parallel, write in order) of at
  // most `tokens` blocks in flight, each with an output buffer of its own, so that memory stays a few blocks'
  // at any image size.

  // A block's row of channel `p` at line y (slice bases are for pixel (0, 0) of the data
  // window's coordinates: row dw.min.y + y).
  const auto row_of = [&](const Plane& p, int y) {
    return reinterpret_cast<const unsigned char*>(p.base) +
           (std::ptrdiff_t(dw.min.y + y) * width + dw.min.x) * std::ptrdiff_t(p.bytes);
  };
  const auto compress_block = [&](std::size_t b, std::vector<unsigned char>& packed) {
    thread_local std::vector<unsigned char> predicted;
    const int y0 = int(b) * lines, n = std::min(lines, height - y0);
    const std::size_t raw_size = std::size_t(n) * line_bytes;
    predicted.resize(raw_size);
    const Plane& last = planes.back();
    BlockPredictor predict(predicted.data(), raw_size,
                           row_of(last, y0 + n - 1)[last.bytes * std::size_t(width) - 2]);
    for (int y = y0; y < y0 + n; ++y)
      for (const Plane& p : planes)
        predict.add_row(row_of(p, y), p.bytes * std::size_t(width));
    const std::size_t bound = std::max(util::zlib_bound(raw_size, encoder), raw_size);
    if (packed.size() < bound) packed.resize(bound);
    const std::size_t size =
        util::zlib_compress(predicted.data(), raw_size, level, encoder, packed.data(), bound);
    // Not smaller: the block is stored as it is (readers take a block whose size equals
    // its raw size as uncompressed).
    if (size < raw_size) return size;
    unsigned char* o = packed.data();
    for (int y = y0; y < y0 + n; ++y)
      for (const Plane& p : planes) {
        std::memcpy(o, row_of(p, y), p.bytes * std::size_t(width));
        o += p.bytes * std::size_t(width);
      }
    return raw_size;
  };
  std::vector<char> table;
  const auto put_block = [&](std::size_t b, const unsigned char* data, std::size_t size) {
    put_le<std::uint64_t>(table, f.position());
    char prefix[8];
    const std::int32_t first_line = dw.min.y + int(b) * lines, bytes = std::int32_t(size);
    std::memcpy(prefix, &first_line, 4); // little-endian (put_le checks the host)
    std::memcpy(prefix + 4, &bytes, 4);
    f.write(prefix, 8);
    f.write(data, size);
  };
  // Threads only where there is enough to share: below a couple of MiB (a 320x180 frame of
  // a sequence is 1.4 MB) waking a second thread costs more CPU than it saves wall time.
  constexpr std::size_t kParallelBytes = std::size_t(2) << 20;
  if (threads <= 1 || std::size_t(height) * line_bytes < kParallelBytes) {
    thread_local std::vector<unsigned char> packed;
    for (std::size_t b = 0; b < nblocks; ++b) {
      const std::size_t size = compress_block(b, packed); // (first: it may reallocate packed)
      put_block(b, packed.data(), size);
    }
    return finish(f, table_at, table);
  }
  struct Slot {
    std::size_t block = 0, size = 0;
    std::vector<unsigned char> data;
  };
  const std::size_t block_bytes = std::size_t(lines) * line_bytes;
  const std::size_t tokens = std::clamp<std::size_t>(window_bytes / block_bytes, 1, 4 * std::size_t(threads));
  // Token k uses slot k mod tokens: at most `tokens` are in flight, and the last stage
  // finishes them in order, so token k - tokens has left the pipeline when token k enters.
  std::vector<Slot> slots(tokens);
  std::size_t next = 0;
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_pipeline(
        tokens,
        tbb::make_filter<void, Slot*>(tbb::filter_mode::serial_in_order, [&](tbb::flow_control& fc) -> Slot* {
          if (next == nblocks) {
            fc.stop();
            return nullptr;
          }
          Slot* s = &slots[next % tokens];
          s->block = next++;
          return s;
        }) & tbb::make_filter<Slot*, Slot*>(tbb::filter_mode::parallel, [&](Slot* s) {
          s->size = compress_block(s->block, s->data);
          return s;
        }) & tbb::make_filter<Slot*, void>(tbb::filter_mode::serial_in_order, [&](Slot* s) {
          put_block(s->block, s->data.data(), s->size);
        }));
  });
  finish(f, table_at, table);
}

} // namespace relray::io
