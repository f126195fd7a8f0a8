#include "exr_layout.h"

#include "relray/io/exr.h"
#include "relray/scene/limits.h"
#include "relray/util/memory_limit.h"
#include "relray/util/message_text.h"

#include <OpenEXR/openexr.h>

#include <string>

namespace relray::io::detail {

namespace {

// The core library reports errors through a callback, on the thread that made the call;
// the first message (the most specific one) is kept for the refusal. (Its user-data pointer is not used: the
// default file stream is the library's own.)
thread_local std::string* g_core_message = nullptr;

void on_core_error(exr_const_context_t, exr_result_t code, const char* msg) {
  if (g_core_message && g_core_message->empty())
    *g_core_message = msg ? msg : exr_get_default_error_message(code);
}

class CoreFile {
public:
  explicit CoreFile(const std::filesystem::path& path) {
    g_core_message = &message_;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = &on_core_error;
    // A damaged header or chunk table is an error, not something to guess around: by
    // default the core library skips an attribute it cannot read and scans the file for
    // chunks, where Imf::InputFile, reading afterwards, would read the same bytes its
    // own way (a string attribute claiming 1.9 GB in an 8 KB file: allocated by Imf).
    init.flags = EXR_CONTEXT_FLAG_STRICT_HEADER | EXR_CONTEXT_FLAG_DISABLE_CHUNK_RECONSTRUCTION;
    if (exr_start_read(&ctxt_, path.c_str(), &init) != EXR_ERR_SUCCESS) {
      ctxt_ = nullptr;
      fail("not an OpenEXR file relray can read");
    }
  }
  CoreFile(const CoreFile&) = delete;
  CoreFile& operator=(const CoreFile&) = delete;
  ~CoreFile() {
    if (ctxt_) exr_finish(&ctxt_);
    g_core_message = nullptr;
  }

  exr_const_context_t get() const { return ctxt_; }

  // `what`, with what the core library said: escaped and clipped, as it may quote the
  // file's bytes (an attribute name that is no text).
  [[noreturn]] void fail(const std::string& what) const {
    const std::string m = util::message_line(message_, 60, 240);
    throw IoError(what + (m.empty() ? "" : " (OpenEXR: " + m + ")"));
  }
  void check(exr_result_t rv, const std::string& what) const {
    if (rv != EXR_ERR_SUCCESS) fail(what);
  }

private:
  exr_context_t ctxt_ = nullptr;
  std::string message_;
};

// Small files in bytes or KiB (format_bytes starts at MiB: "0.0 MiB" says nothing).
std::string size_text(std::uint64_t bytes) {
  if (bytes < 10 * 1024) return std::to_string(bytes) + " bytes";
  if (bytes < (1u << 20)) return std::to_string(bytes / 1024) + " KiB";
  return util::format_bytes(bytes);
}

// Decompresses each compressed chunk (into the pipeline's own buffers; nothing is
// unpacked into an image) to see that it gives exactly its pixels' bytes: Imf 3.1 copies
// a short ZIP or RLE stream's missing bytes from whatever its buffer held (a row of RLE
// read as 3.5e20). A second decompression of the file, the price of never reading garbage.
class ChunkCheck {
public:
  explicit ChunkCheck(const CoreFile& f) : f_(f) {}
  ChunkCheck(const ChunkCheck&) = delete;
  ChunkCheck& operator=(const ChunkCheck&) = delete;
  ~ChunkCheck() {
    if (started_) exr_decoding_destroy(f_.get(), &dec_);
  }

  // The chunk `ci` as the core library found it (`rv`: inside the file, its header's
  // coordinates and size checked), called `which` in messages.
  void check(exr_result_t rv, const exr_chunk_info_t& ci, const std::string& which) {
    f_.check(rv, "its " + which + " is damaged or missing");
    if (ci.packed_size == ci.unpacked_size) return; // stored as it is (Imf reads it so too)
    if (ci.compression == EXR_COMPRESSION_NONE)
      throw IoError("its uncompressed " + which + " holds " + std::to_string(ci.packed_size) +
                    " bytes where its pixels take " + std::to_string(ci.unpacked_size));
    // OpenEXR 3.1's core library has no DWA decoder (EXR_ERR_FEATURE_NOT_IMPLEMENTED);
    // Imf's DwaCompressor checks the sizes of its sections against the chunk itself.
    if (ci.compression == EXR_COMPRESSION_DWAA || ci.compression == EXR_COMPRESSION_DWAB) return;
    f_.check(started_ ? exr_decoding_update(f_.get(), 0, &ci, &dec_)
                      : exr_decoding_initialize(f_.get(), 0, &ci, &dec_),
             "its " + which + " does not decode");
    started_ = true;
    f_.check(exr_decoding_choose_default_routines(f_.get(), 0, &dec_), "its " + which + " does not decode");
    f_.check(exr_decoding_run(f_.get(), 0, &dec_), "its " + which + " does not decompress to its pixels");
  }

private:
  const CoreFile& f_;
  exr_decode_pipeline_t dec_{}; // all zero, as EXR_DECODE_PIPELINE_INITIALIZER ({0}, which clang flags)
  bool started_ = false;
};

} // namespace

void check_exr_layout(const std::filesystem::path& path, std::uint64_t file_size) {
  const CoreFile f(path);
  int parts = 0;
  f.check(exr_get_count(f.get(), &parts), "its header does not read");
  if (parts < 1) throw IoError("it has no image part");
  exr_storage_t storage = EXR_STORAGE_SCANLINE;
  f.check(exr_get_storage(f.get(), 0, &storage), "its header does not read");
  if (storage == EXR_STORAGE_DEEP_SCANLINE || storage == EXR_STORAGE_DEEP_TILED)
    throw IoError("it holds deep data (several samples per pixel), which relray does not read");
  exr_attr_box2i_t dw{};
  f.check(exr_get_data_window(f.get(), 0, &dw), "its header has no data window");
  // Sizes relray itself renders, checked before anything is allocated for them.
  const long long w = (long long)dw.max.x - dw.min.x + 1, h = (long long)dw.max.y - dw.min.y + 1;
  if (w < 1 || h < 1 || w * h > scene::kMaxPixels)
    throw IoError("its data window is " + std::to_string(w) + "x" + std::to_string(h) +
                  " pixels; relray reads images of 1 to 8192 x 8192 pixels");

  // A bounded channel count, and the memory their floats (and an id channel's staging)
  // take, before a table or buffer is allocated.
  const exr_attr_chlist_t* channels = nullptr;
  f.check(exr_get_channels(f.get(), 0, &channels), "its header has no channel list");
  const std::uint64_t nch =
      channels ? std::uint64_t(channels->num_channels < 0 ? 0 : channels->num_channels) : 0;
  if (nch > std::uint64_t(scene::kMaxSpectralWavelengths) + 64)
    throw IoError("it has " + std::to_string(nch) + " channels; relray reads at most " +
                  std::to_string(scene::kMaxSpectralWavelengths + 64));
  const std::uint64_t need = std::uint64_t(w) * std::uint64_t(h) * nch * 8;
  if (const util::MemoryLimit m = util::available_memory(); m.bytes > 0 && need > m.bytes)
    throw IoError("reading its " + std::to_string(w) + "x" + std::to_string(h) + " pixels of " +
                  std::to_string(nch) + " channels needs " + util::format_bytes(need) + ", more than the " +
                  util::format_bytes(m.bytes) + " available (" + m.source + ")");

  // Every chunk takes 8 bytes in its part's offset table and a header in the file (8
  // bytes for a scanline block, 20 for a tile, 4 more in a multi-part file): a header
  // claiming more chunks than that fits is refused before Imf allocates the tables.
  std::uint64_t least = 0, chunks_total = 0;
  for (int p = 0; p < parts; ++p) {
    int32_t chunks = 0;
    f.check(exr_get_chunk_count(f.get(), p, &chunks),
            "part " + std::to_string(p) + " has no valid chunk count");
    exr_storage_t s = EXR_STORAGE_SCANLINE;
    f.check(exr_get_storage(f.get(), p, &s), "its header does not read");
    const bool tiled = s == EXR_STORAGE_TILED || s == EXR_STORAGE_DEEP_TILED;
    least += std::uint64_t(chunks < 0 ? 0 : chunks) * (8 + (tiled ? 20 : 8) + (parts > 1 ? 4 : 0));
    chunks_total += std::uint64_t(chunks < 0 ? 0 : chunks);
  }
  if (least > file_size)
    throw IoError("its header claims " + std::to_string(chunks_total) +
                  " chunks (scanline blocks or tiles) " + "of pixel data, which need at least " +
                  size_text(least) + " of offsets and chunk headers, in a file of " + size_text(file_size));

  // The chunks Imf::InputFile reads: the first part's, at full resolution.
  exr_chunk_info_t ci{};
  ChunkCheck chunk(f);
  if (storage == EXR_STORAGE_TILED) {
    int32_t tw = 0, th = 0, lw = 0, lh = 0;
    f.check(exr_get_tile_sizes(f.get(), 0, 0, 0, &tw, &th), "its tile description does not read");
    f.check(exr_get_level_sizes(f.get(), 0, 0, 0, &lw, &lh), "its tile description does not read");
    if (tw < 1 || th < 1) throw IoError("its tiles are " + std::to_string(tw) + "x" + std::to_string(th));
    const std::int64_t nx = (std::int64_t(lw) + tw - 1) / tw, ny = (std::int64_t(lh) + th - 1) / th;
    for (std::int64_t ty = 0; ty < ny; ++ty)
      for (std::int64_t tx = 0; tx < nx; ++tx) {
        const exr_result_t rv = exr_read_tile_chunk_info(f.get(), 0, int(tx), int(ty), 0, 0, &ci);
        chunk.check(rv, ci,
                    "tile (" + std::to_string(tx) + ", " + std::to_string(ty) + ") of " + std::to_string(tw) +
                        "x" + std::to_string(th) + " pixels");
      }
  } else {
    int32_t lines = 0;
    f.check(exr_get_scanlines_per_chunk(f.get(), 0, &lines), "its compression does not read");
    if (lines < 1) throw IoError("its scanline blocks are " + std::to_string(lines) + " lines");
    for (std::int64_t y = dw.min.y; y <= dw.max.y; y += lines) {
      const exr_result_t rv = exr_read_scanline_chunk_info(f.get(), 0, int(y), &ci);
      chunk.check(rv, ci, "block of scanlines from y = " + std::to_string(y));
    }
  }
}

} // namespace relray::io::detail
