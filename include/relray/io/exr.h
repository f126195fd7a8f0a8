// OpenEXR output (and input) through OpenImageIO: float32, scene-linear, with metadata.
#pragma once

#include "relray/render/image.h"

#include <filesystem>
#include <stdexcept>

namespace relray::io {

class IoError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// Writes atomically: the image goes to a temporary file beside `path`, which is renamed
// over `path` only once it is complete, so a failed or interrupted write never leaves a
// partial file. Creates missing parent folders. Throws IoError naming the file.
// `threads` > 1: the ZIP compression of the line blocks runs on that many of OpenEXR's
// threads (a 1920x1080 RGBA image takes ~0.4 s to compress on one); the bytes are the
// same for any count.
void write_exr(const render::Image& image, const std::filesystem::path& path, int threads = 1);

// Fails early, before a long render, if `path` cannot be written: creates missing parent
// folders and creates and removes a probe file beside it. Throws IoError naming the file.
void check_writable(const std::filesystem::path& path);

// Reads every channel of an EXR as float, with its string, int and float attributes.
render::Image read_exr(const std::filesystem::path& path);

} // namespace relray::io
