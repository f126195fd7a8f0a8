#include "gltf_texture.h"

#include "image_plugin.h"
#include "relray/io/exr.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <unistd.h>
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
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path tmp =
      std::filesystem::temp_directory_path() /
      ("relray-export-" + std::to_string(::getpid()) + "-" + std::to_string(counter.fetch_add(1)) + ".png");
  const RelrayImagePlugin& plugin = image_plugin();
  const char* err = plugin.write_rgb8(tmp.c_str(), "png", t.width, t.height, rgb.data(), nullptr, 0);
  std::string bytes;
  if (!err) {
    std::ifstream f(tmp, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  std::error_code ec;
  std::filesystem::remove(tmp, ec);
  if (err) throw IoError("texture " + t.name + ": " + err);
  if (bytes.empty())
    throw IoError("texture " + t.name + ": the PNG could not be read back from " + tmp.string());
  return bytes;
}

} // namespace relray::io::detail
