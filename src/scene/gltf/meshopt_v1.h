// Internal to the scene module: the two parts of KHR_meshopt_compression that Debian
// bookworm's meshoptimizer (0.18) predates, written from the extension's README: version-1
// attribute bitstreams (Appendix A, "Mode 0: attributes": control modes per byte and
// channel modes per 4 bytes) and the COLOR filter (Appendix B, "Filter 4: color").
// Version-0 streams, triangles, indices and the other filters go to meshoptimizer.
#pragma once

#include <cstddef>
#include <string>

namespace relray::scene::detail::gltf {

// Decodes `size` bytes at `in` (header 0xa1) into `count` elements of `stride` bytes
// (stride a multiple of 4, at most 256) at `out`. Every read is checked against the
// stream; returns "" on success, else why the stream is invalid.
std::string decode_meshopt_attributes_v1(unsigned char* out, std::size_t count, std::size_t stride,
                                         const unsigned char* in, std::size_t size);

// The COLOR filter in place on `count` elements of `stride` bytes (4: 8-bit, 8: 16-bit
// components): YCoCg with the bit depth K carried by the alpha component, to RGBA
// normalised integers.
void decode_meshopt_filter_color(unsigned char* data, std::size_t count, std::size_t stride);

} // namespace relray::scene::detail::gltf
