// OpenEXR output (and input) through the OpenEXR library: float32 (HALF where asked),
// scene-linear, with metadata.
#pragma once

#include "relray/render/image.h"
#include "relray/scene/choices.h"
#include "relray/scene/scene.h"

#include <filesystem>
#include <stdexcept>
#include <utility>
#include <vector>

namespace relray::io {

class IoError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

struct WriteOptions {
  scene::ExrCompression compression = scene::ExrCompression::Zip; // output.compression
  // Channels marked half_ok (unit vectors) as HALF (output.half_aovs); others stay FLOAT.
  bool half_aovs = false;
  // > 1: the line blocks are compressed on that many of OpenEXR's threads; the bytes are
  // the same for any count.
  int threads = 1;
  // The deflate level of ZIP and ZIPS, 1-9: 1 by default, where OpenEXR 3.1's own default
  // is zlib's 4 (docs/outputs.md, "Compression and half floats"). Not a scene option; the
  // benchmarks compare levels with it.
  int zip_level = kDefaultZipLevel;
  static constexpr int kDefaultZipLevel = 1;
  // The encoder of ZIP and ZIPS blocks. Relray: relray's own block writer
  // (src/io/exr_zip_writer.h) with libdeflate at every level; IsalLevel1: the same writer
  // with Intel ISA-L for ZIP at level 1, about 3.4 times as fast, but not relray's: in
  // relray's process its streams vary from run to run for the same pixels (about one block
  // in 3000; docs/outputs.md), so files would not be reproducible; OpenExrZlib: zlib through
  // OpenEXR's Imf::OutputFile (the file OpenEXR itself writes). The last two are for
  // comparison in tests and benchmarks; every one gives the same pixels.
  enum class ZipEncoder { Relray, IsalLevel1, OpenExrZlib };
  ZipEncoder zip_encoder = ZipEncoder::Relray;
};

// The options the scene's output section asks for.
inline WriteOptions write_options(const scene::OutputDesc& out, int threads) {
  return WriteOptions{out.compression, out.half_aovs, threads, WriteOptions::kDefaultZipLevel};
}

// Writes atomically (util/atomic_file.h): the image goes to a temporary file beside `path`, renamed
// over `path` only once it is complete, so a failed or interrupted write never leaves a
// partial file. Creates missing parent folders. Throws IoError naming the file, also for a
// lossy compression with any channel other than R, G, B, A (AOVs and ids stay lossless).
void write_exr(const render::Image& image, const std::filesystem::path& path, const WriteOptions& options);
inline void write_exr(const render::Image& image, const std::filesystem::path& path, int threads = 1) {
  write_exr(image, path,
            WriteOptions{scene::ExrCompression::Zip, false, threads, WriteOptions::kDefaultZipLevel});
}
// Several images that belong together (a render's spectral and RGB EXRs): every file is
// written to its temporary first, then all are renamed in the order given, so the last
// file's presence means the whole set was written (util/atomic_file.h).
void write_exrs(const std::vector<std::pair<const render::Image*, std::filesystem::path>>& files,
                const WriteOptions& options);

// Fails early, before a long render, if `path` cannot be written: creates missing parent
// folders and creates and removes a probe file beside it. Throws IoError naming the file.
void check_writable(const std::filesystem::path& path);

// The channel values as write_exr stores them with `options`: the half_ok channels rounded
// through HALF when options.half_aovs is set (the others are written as they are). The
// Python API returns images through this, so its arrays equal what a reader of the EXR gets.
void round_as_stored(render::Image& image, const WriteOptions& options);

// Reads every channel of an EXR as float, with its string, int and float attributes. A
// channel is marked integer when it is UINT (files before ids were FLOAT) or named
// object_id or material_id.
render::Image read_exr(const std::filesystem::path& path);

} // namespace relray::io
