// A single-part scanline EXR with ZIP or ZIPS line blocks, each compressed by
// util::zlib_compress (libdeflate by default), in parallel (private to src/io).
//
// OpenEXR 3.1 compresses with zlib, fixed inside the library; the file format leaves the
// encoder free: a ZIP block is a zlib stream of the block's bytes after OpenEXR's reorder
// (even bytes, then odd) and delta predictor. So relray writes the blocks itself, with
// Imf writing the header (Imf::Header::writeTo: the same attributes, in the same bytes, as
// Imf::OutputFile), and every OpenEXR reader reads them as its own (openexr.com, "OpenEXR
// File Layout": magic, version, header, line offset table, then per block its first line,
// its size and its data; a block whose compressed size is not below its raw size is stored
// raw, as ImfOutputFile.cpp does).
#pragma once

#include "relray/util/atomic_file.h"
#include "relray/util/deflate.h"

#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <cstddef>

namespace relray::io {

// Writes `header` (compression ZIP_COMPRESSION or ZIPS_COMPRESSION, its zlib level
// header.zipCompressionLevel()) and the pixels of `fb` (one planar FLOAT or HALF slice per
// channel of the header: x stride the value's size, y stride the width's) to `f`, blocks
// compressed on up to `threads` threads (0 or 1, or an image below 2 MiB: this one); the
// bytes do not depend on it.
// With DeflateEncoder::Zlib the file is the one Imf::OutputFile writes, byte for byte
// (tests/io/exr_zip_writer_test.cpp).
// On several threads at most window_bytes / (a block's bytes) blocks, between 1 and 4 per
// thread, are in flight at once (each with its own buffers), so memory stays a few blocks'
// at any image size; tests make it small to exercise the pipeline.
inline constexpr std::size_t kZipWindowBytes = std::size_t(32) << 20;
void write_zip_exr(util::OutputFile& f, const Imf::Header& header, const Imf::FrameBuffer& fb, int threads,
                   util::DeflateEncoder encoder, std::size_t window_bytes = kZipWindowBytes);

} // namespace relray::io
