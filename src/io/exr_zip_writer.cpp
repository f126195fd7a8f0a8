#include "exr_zip_writer.h"

#include "file_output.h"
#include "relray/io/exr.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfVersion.h>
#include <bit>
#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <vector>

namespace relray::io {

namespace {

// A channel's values as the block needs them: its first value and its bytes per value.
struct Plane {
  const char* base;
  std::size_t bytes;
};

// OpenEXR's ZIP pre-processing (ImfZip.cpp): the bytes reordered, even positions first,
// then the odd ones, then each byte replaced by its difference to the one before, plus 128
// (mod 256), so that the smooth high bytes of neighbouring values become runs for deflate.
void reorder_and_predict(const unsigned char* raw, std::size_t n, std::vector<unsigned char>& out) {
  out.resize(n);
  unsigned char* t1 = out.data();
  unsigned char* t2 = out.data() + (n + 1) / 2;
  for (std::size_t i = 0; i + 1 < n; i += 2) {
    *t1++ = raw[i];
    *t2++ = raw[i + 1];
  }
  if (n % 2) *t1 = raw[n - 1];
  for (std::size_t i = n; i-- > 1;)
    out[i] = static_cast<unsigned char>(out[i] - out[i - 1] + 128);
}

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

  // The blocks, compressed independently (each one's bytes depend on its lines alone), a
  // window of them at a time, so that the compressed copy held in memory stays near
  // window_bytes at any image size. Each stream goes to a buffer of its bound, not
  // zero-filled (a zero-filled one cost as much as a fifth of the compression).
  // window_bytes: kZipWindowBytes but in tests.
  struct Packed {
    std::unique_ptr<unsigned char[]> data;
    std::size_t size = 0;
  };
  const std::size_t block_bytes = std::size_t(lines) * line_bytes;
  const std::size_t window = std::max<std::size_t>(1, window_bytes / block_bytes);
  std::vector<Packed> packed(std::min(window, nblocks));
  auto pack = [&](std::size_t b, Packed& pk) {
    thread_local std::vector<unsigned char> raw, predicted;
    const int y0 = int(b) * lines, n = std::min(lines, height - y0);
    raw.resize(std::size_t(n) * line_bytes);
    unsigned char* o = raw.data();
    for (int y = y0; y < y0 + n; ++y)
      for (const Plane& p : planes) {
        // Slice bases are for pixel (0, 0) of the data window's coordinates: row dw.min.y + y.
        const char* row =
            p.base + (std::ptrdiff_t(dw.min.y + y) * width + dw.min.x) * std::ptrdiff_t(p.bytes);
        std::memcpy(o, row, p.bytes * std::size_t(width));
        o += p.bytes * std::size_t(width);
      }
    reorder_and_predict(raw.data(), raw.size(), predicted);
    const std::size_t bound = util::zlib_bound(raw.size(), encoder);
    pk.data = std::make_unique_for_overwrite<unsigned char[]>(std::max(bound, raw.size()));
    pk.size = util::zlib_compress(predicted.data(), predicted.size(), level, encoder, pk.data.get(), bound);
    // Not smaller: the block is stored as it is (readers take a block whose size equals
    // its raw size as uncompressed).
    if (pk.size >= raw.size()) {
      std::memcpy(pk.data.get(), raw.data(), raw.size());
      pk.size = raw.size();
    }
  };
  // Threads only where there is enough to share: below a couple of MiB (a 320x180 frame of
  // a sequence is 1.4 MB) waking a second thread costs more CPU than it saves wall time.
  constexpr std::size_t kParallelBytes = std::size_t(2) << 20;
  std::optional<tbb::task_arena> arena;
  if (threads > 1 && std::size_t(height) * line_bytes >= kParallelBytes) arena.emplace(threads);
  std::vector<char> table;
  for (std::size_t first = 0; first < nblocks; first += window) {
    const std::size_t count = std::min(window, nblocks - first);
    const auto run = [&](std::size_t i) { pack(first + i, packed[i]); };
    if (arena)
      arena->execute([&] { tbb::parallel_for(std::size_t(0), count, run); });
    else
      for (std::size_t i = 0; i < count; ++i)
        run(i);
    for (std::size_t i = 0; i < count; ++i) {
      put_le<std::uint64_t>(table, f.position());
      std::vector<char> prefix;
      put_le<std::int32_t>(prefix, dw.min.y + int(first + i) * lines);
      put_le<std::int32_t>(prefix, std::int32_t(packed[i].size));
      f.write(prefix.data(), prefix.size());
      f.write(packed[i].data.get(), packed[i].size);
      packed[i] = Packed{};
    }
  }
  const std::uint64_t end = f.position();
  f.seek(table_at);
  f.write(table.data(), table.size());
  f.seek(end);
}

} // namespace relray::io
