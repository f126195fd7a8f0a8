#include "image.h"

#include "relray/util/memory_limit.h"

#include <stb_image.h>

#include <climits>
#include <cstring>
#include <memory>
#include <new>

namespace relray::scene::detail::gltf {

std::uint64_t image_decode_bytes(std::uint64_t width, std::uint64_t height, int channels, int bits) {
  const std::uint64_t texels = width * height, sample = std::uint64_t(channels) * std::uint64_t(bits / 8);
  return texels * (2 * sample + 12);
}

std::string image_label(const std::string& name, int width, int height, int channels, int bits) {
  return (name.empty() ? std::string("the image") : "the image " + name) + " (" + std::to_string(width) +
         "x" + std::to_string(height) + ", " + std::to_string(channels) + " channel" +
         (channels == 1 ? "" : "s") + " of " + std::to_string(bits) + " bits)";
}

DecodedImage decode_image(const unsigned char* bytes, std::size_t size, const std::string& where,
                          const std::string& name, const GltfFail& fail) {
  const std::string called = name.empty() ? std::string("the image") : "the image " + name;
  if (size > std::size_t(INT_MAX)) fail(where, called + " is larger than 2 GiB");
  // A PNG's size from its IHDR chunk, read here: stb_image refuses a PNG of more than
  // 2^30 bytes of texels at stbi_info already, and then says "unknown image type".
  static const unsigned char kPng[12] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13};
  if (size >= 24 && std::memcmp(bytes, kPng, 12) == 0 && std::memcmp(bytes + 12, "IHDR", 4) == 0) {
    const auto be32 = [](const unsigned char* p) {
      return std::uint64_t(p[0]) << 24 | std::uint64_t(p[1]) << 16 | std::uint64_t(p[2]) << 8 | p[3];
    };
    const std::uint64_t pw = be32(bytes + 16), ph = be32(bytes + 20);
    if (pw * ph > kMaxImageTexels)
      fail(where, called + " is a " + std::to_string(pw) + "x" + std::to_string(ph) +
                      " PNG, more than the 8192x8192 texels (67 megatexels) relray decodes");
  }
  int w = 0, h = 0, comp = 0;
  if (!stbi_info_from_memory(bytes, int(size), &w, &h, &comp))
    fail(where,
         called + " is not an image relray can decode (PNG or JPEG expected): " + stbi_failure_reason());
  const bool wide = stbi_is_16_bit_from_memory(bytes, int(size)) != 0;
  const int bits = wide ? 16 : 8;
  const std::string dims = std::to_string(w) + "x" + std::to_string(h);
  if (w < 1 || h < 1 || comp < 1 || comp > 4) fail(where, called + " has an invalid header (" + dims + ")");
  if (std::uint64_t(w) * std::uint64_t(h) > kMaxImageTexels)
    fail(where, called + " is " + dims + ", more than the 8192x8192 texels (67 megatexels) relray decodes");
  const std::uint64_t need = image_decode_bytes(std::uint64_t(w), std::uint64_t(h), comp, bits);
  const std::string label = image_label(name, w, h, comp, bits);
  const util::MemoryLimit lim = util::available_memory();
  if (lim.bytes != 0 && need > lim.bytes)
    fail(where, label + " needs about " + util::format_bytes(need) + " to decode, more than the " +
                    util::format_bytes(lim.bytes) + " available (" + lim.source + ")");
  // The check above reads the memory there is now; an allocation can still fail (other
  // processes, overcommit refused): that is this image's failure, said so, not the
  // render's ("lower camera.resolution" would send the user the wrong way).
  const std::string out_of_memory =
      "out of memory while decoding " + label + ": it needs about " + util::format_bytes(need);
  // The channels as stored (req_comp 0): grey, grey + alpha, RGB or RGBA.
  int dw = 0, dh = 0, dc = 0;
  void* pixels = wide ? static_cast<void*>(stbi_load_16_from_memory(bytes, int(size), &dw, &dh, &dc, 0))
                      : static_cast<void*>(stbi_load_from_memory(bytes, int(size), &dw, &dh, &dc, 0));
  const std::unique_ptr<void, void (*)(void*)> owner(pixels, stbi_image_free);
  if (!pixels) {
    const std::string why = stbi_failure_reason() ? stbi_failure_reason() : "unknown";
    if (why == "outofmem") fail(where, out_of_memory);
    fail(where, called + " does not decode: " + why);
  }
  if (dw != w || dh != h || dc != comp) fail(where, called + " decodes to another size than its header says");
  DecodedImage d;
  d.width = w;
  d.height = h;
  d.channels = comp;
  d.bits = bits;
  const std::size_t n = std::size_t(w) * std::size_t(h) * std::size_t(comp) * std::size_t(bits / 8);
  try {
    d.data.resize(n);
  } catch (const std::bad_alloc&) {
    fail(where, out_of_memory);
  }
  std::memcpy(d.data.data(), pixels, n); // 16-bit samples in host order: little-endian on relray's targets
  return d;
}

} // namespace relray::scene::detail::gltf
