// Internal to the io module: the checks of an EXR file's layout that OpenEXR's C++ reader
// (Imf::InputFile, which read_exr decodes with) does not make, run with OpenEXR's core
// library before that reader opens the file (issue 24).
//
// Imf::InputFile allocates the offset table the header implies before reading a pixel, so
// a header claiming millions of chunks in a few KB costs gigabytes; and it reads an
// uncompressed chunk (scanline block or tile) whose stored size is short of its pixels
// without complaint, copying whatever the buffer held before (a tiled file with a 16-byte
// tile read as Y = 1.7e34). Both are refused here.
#pragma once

#include <cstdint>
#include <filesystem>

namespace relray::io::detail {

// Throws IoError (its message without the file's name, which read_exr adds) unless
// `path` (a regular file of `file_size` bytes) is an OpenEXR file whose first part (the
// one read_exr reads) is flat (not deep) with a data window of 1 to 8192^2 pixels, whose
// parts' chunk tables fit in the file (8 bytes of offset and a chunk header per chunk),
// and whose every chunk of the first part's full-resolution level lies inside the file
// with its header's coordinates, an uncompressed chunk holding exactly its pixels' bytes.
void check_exr_layout(const std::filesystem::path& path, std::uint64_t file_size);

} // namespace relray::io::detail
