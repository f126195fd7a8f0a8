// The sampler's own cost, for tools/sampler-instructions.sh: takes every film point of a
// film at a given spp and replica count through PixelSampler, as the render loops do
// (start_pixel, then film_point and replica_end for each sample in order), and prints the
// sample count and the replica count used. Run under callgrind with --toggle-collect on take_all, whose
// inclusive instruction count over the sample count is the cost per sample (start_pixel and the per-replica
// set-up included). Compiled by the script against a source tree's include/relray/render/sampler.h and
// src/render/sampler.cpp (this one's or main's), so the same driver measures both.
#include "relray/render/sampler.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace {
using relray::render::PixelSampler;
constexpr std::uint32_t kBatch = 128; // as render/frame_context.h's batches

// Every sample's point summed (and its replica ends counted), so that nothing is
// optimised away, taken as the render loops take them (render/frame_context.h): at 1 spp
// start_pixel and film_point(0) per pixel (tile_one_sample); above, with
// PixelSampler::film_points (this tree's sampler), up to kBatch points of a pixel at a
// time into arrays and the replica ends by a counter (tile); without it (main's sampler),
// film_point and replica_end per sample (main's tile).
//
// With `null`, the same loops and sums without the sampler's calls (the arrays keep what
// they hold, an empty asm statement stands for each call), so that take_all's count with
// and without the sampler gives the sampler's own cost.
// (A template, so that the branch for the other tree's sampler is discarded.)
template <class Sampler> [[gnu::noinline]] double take_all(Sampler& ps, int width, int height, bool null) {
  double sum = 0.0;
  std::uint32_t ends = 0;
  const std::uint32_t spp = ps.spp(), n = ps.replica_size();
  double fx[kBatch] = {}, fy[kBatch] = {};
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      if (null)
        asm volatile("" ::: "memory");
      else
        ps.start_pixel(x, y);
      if (spp == 1) {
        glm::dvec2 p{fx[0], fy[0]};
        if (null)
          asm volatile("" : "+x"(p.x), "+x"(p.y));
        else
          p = ps.film_point(0);
        sum += p.x + p.y;
      } else if constexpr (requires { ps.film_points(0, 1, fx, fy); }) {
        std::uint32_t in_replica = 0;
        for (std::uint32_t s = 0; s < spp; s += kBatch) {
          const std::uint32_t count = std::min(kBatch, spp - s);
          if (null)
            asm volatile("" ::: "memory");
          else
            ps.film_points(s, count, fx, fy);
          for (std::uint32_t i = 0; i < count; ++i) {
            sum += fx[i] + fy[i];
            if (++in_replica == n) {
              in_replica = 0;
              ++ends;
            }
          }
        }
      } else {
        for (std::uint32_t s = 0; s < spp; ++s) {
          glm::dvec2 p{fx[0], fy[0]};
          bool end = false;
          if (null) {
            asm volatile("" : "+x"(p.x), "+x"(p.y), "+r"(end));
          } else {
            p = ps.film_point(s);
            end = ps.replica_end(s);
          }
          sum += p.x + p.y;
          ends += end;
        }
      }
    }
  return sum + double(ends);
}
} // namespace

int main(int argc, char** argv) {
  if (argc != 4 && argc != 5) {
    std::fprintf(stderr, "usage: %s SPP REPLICAS SAMPLES [null]\n", argv[0]);
    return 2;
  }
  const std::uint32_t spp = std::uint32_t(std::strtoul(argv[1], nullptr, 10));
  const std::uint32_t replicas = std::uint32_t(std::strtoul(argv[2], nullptr, 10));
  const unsigned long wanted = std::strtoul(argv[3], nullptr, 10);
  // A film 64 pixels wide with about `wanted` samples (at least 64 pixels).
  const int width = 64;
  const int height = int(std::max<unsigned long>(1, wanted / spp / width));
  PixelSampler ps(spp, replicas, 1, width);
  const double sum = take_all(ps, width, height, argc == 5);
  std::printf("%llu %u %.17g\n", (unsigned long long)(std::uint64_t(width) * std::uint64_t(height) * spp),
              ps.replicas(), sum);
  return 0;
}
