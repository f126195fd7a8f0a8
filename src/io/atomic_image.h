// Writing an image file so that it is never seen half-written (private to src/io): the
// pixels go to a temporary file in the same folder, which is renamed over the final name
// only once it is complete. A failed write removes the temporary file and keeps any old
// file. Used by the EXR and the display writers.
#pragma once

#include "relray/io/exr.h"

#include <OpenImageIO/imageio.h>
#include <filesystem>
#include <string>

namespace relray::io {

// A name beside `path` that no other writer uses: ".<name>.tmp<pid>-<n><ext>" (the real
// extension, by which OpenImageIO picks the format, kept), with <name> shortened when the
// whole would pass the folder's file name limit (255 bytes).
std::filesystem::path temp_path_for(const std::filesystem::path& path);

// Throws IoError when the file name of `path` is longer than its folder allows.
void check_file_name_length(const std::filesystem::path& path);

// Creates missing parent folders (and removes them again if the write fails), writes `data` (interleaved, of `type`) with `spec` in
// the format named `format` (an OpenImageIO format name, or "" to choose by extension)
// and renames it into place. Throws IoError naming `path`.
void write_image_atomically(const std::filesystem::path& path, const OIIO::ImageSpec& spec,
                            OIIO::TypeDesc type, const void* data, const std::string& format);

} // namespace relray::io
