#include "gltf_texture.h"

#include "image_plugin.h"
#include "relray/io/exr.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace relray::io::detail {

namespace {

unsigned char srgb8(float linear) {
  const double c = std::clamp(double(linear), 0.0, 1.0);
  const double e = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
  return static_cast<unsigned char>(std::lround(std::clamp(e, 0.0, 1.0) * 255.0));
}

} // namespace

std::string png_bytes(const scene::TextureDesc& t) {
  std::vector<unsigned char> rgb(t.rgb.size());
  std::transform(t.rgb.begin(), t.rgb.end(), rgb.begin(), srgb8);
  try {
    return encode_image("png", t.width, t.height, rgb.data());
  } catch (const IoError& e) {
    throw IoError("texture " + t.name + ": " + e.what());
  }
}

} // namespace relray::io::detail
