// Internal to the scene module: a glTF image (PNG or JPEG, glTF 2.0 section 3.8.2)
// decoded through Debian's stb_image, after its header has shown that the decoded image
// fits in memory.
#pragma once

#include "accessor.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace relray::scene::detail::gltf {

// A decoded image: 8- or 16-bit samples, 1-4 channels, row-major from the top row.
struct DecodedImage {
  int width = 0, height = 0, channels = 0, bits = 8;
  std::vector<unsigned char> data; // little-endian 16-bit samples when bits == 16
};

// The most texels relray decodes from one image (8192 x 8192, kMaxPixels of a render):
// its texture is 12 bytes a texel (linear float RGB), 768 MiB at this size.
inline constexpr std::uint64_t kMaxImageTexels = 8192ull * 8192ull;

// The bytes a decode of a width x height image of `channels` channels of `bits` bits
// needs at its peak: stb_image's inflated rows and its output (PNG), and the float RGB
// texture made from them.
std::uint64_t image_decode_bytes(std::uint64_t width, std::uint64_t height, int channels, int bits);

// "the image NAME (WxH, C channels of B bits)": how messages about an image name it
// (`name` its uri or glTF name, or empty for an unnamed embedded image).
std::string image_label(const std::string& name, int width, int height, int channels, int bits);

// Decodes `size` bytes at `bytes` (image JSON path `where`, called `name` in messages).
// The header is read first: an image that is not PNG or JPEG (or another format stb_image
// reads), or of more than kMaxImageTexels texels, or that needs more than the available
// memory (relray/util/memory_limit.h), is refused before anything is allocated for it;
// an allocation that fails all the same is refused as this image's, with its size.
DecodedImage decode_image(const unsigned char* bytes, std::size_t size, const std::string& where,
                          const std::string& name, const GltfFail& fail);

} // namespace relray::scene::detail::gltf
