// Internal to src/io (gltf_export.cpp): a glTF object's decoded texture written back as a
// PNG for the exporter (docs/export.md): its linear RGB texels sRGB-encoded to 8 bits,
// through the image plugin (io/image_plugin.h). An 8-bit sRGB source image comes back
// with the same bytes (decoding and encoding round each texel to itself).
#pragma once

#include "relray/scene/mesh.h"

#include <string>

namespace relray::io::detail {

// The PNG file's bytes. Throws IoError when the plugin cannot write it.
std::string png_bytes(const scene::TextureDesc& t);

} // namespace relray::io::detail
