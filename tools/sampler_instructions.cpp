// The sampler's own cost, for tools/sampler-instructions.sh: takes every film point of a
// film at a given spp and replica count through PixelSampler, as the render loops do
// (take_all at 1 spp, take_all_tiles above), and prints the sample count and the replica
// count used. Run under callgrind with --toggle-collect on take_all*, whose inclusive
// instruction count over the sample count is the cost per sample (start_pixel and the
// per-replica set-up included). Compiled by the script against a source tree's
// include/relray/render/sampler.h and src/render/sampler.cpp (this one's or main's), so the same driver
// measures both.
#include "relray/render/sampler.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace {
using relray::render::PixelSampler;
constexpr std::uint32_t kBatch = 128; // as render/frame_context.h's batches

// Every sample's point summed (and its replica ends counted), so that nothing is
// optimised away, taken pixel by pixel: at 1 spp start_pixel and film_point(0) per pixel
// (render/frame_context.h's tile_one_sample); above (a sampler without film_points, from
// before sampler2), film_point and replica_end per sample.
//
// With `null`, the same loops and sums without the sampler's calls (the arrays keep what
// they hold, an empty asm statement stands for each call), so that take_all's count with
// and without the sampler gives the sampler's own cost.
template <class Sampler> [[gnu::noinline]] double take_all(Sampler& ps, int width, int height, bool null) {
  double sum = 0.0;
  std::uint32_t ends = 0;
  const std::uint32_t spp = ps.spp();
  double fx[1] = {}, fy[1] = {};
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
// Above 1 spp, as render/frame_context.h's tile() takes them: tiles of kTile x kTile
// pixels (render_frame.cpp), each filled into batches of kBatch samples; at a pixel's
// start, the whole pixels of its tile row that fit in the batch by one pixel_row_points
// call (this tree's sampler), else (a pixel that the batch splits, or every pixel for a
// sampler without pixel_row_points: main's tile loop) start_pixel and film_points for what
// fits, the rest in the next batch. Each point summed and the replica ends counted as the
// tile loop counts them. With `null`, the same without the sampler's calls.
template <class Sampler> constexpr bool has_rows = requires(Sampler& ps, double* f) {
  ps.pixel_row_points(0, 0, 1u, f, f);
};
template <class Sampler>
[[gnu::noinline]] double take_all_tiles(Sampler& ps, int width, int height, bool null) {
  constexpr int kTile = 16;
  double sum = 0.0;
  std::uint32_t ends = 0;
  const std::uint32_t spp = ps.spp(), n = ps.replica_size();
  double fx[kBatch] = {}, fy[kBatch] = {};
  for (int y0 = 0; y0 < height; y0 += kTile)
    for (int x0 = 0; x0 < width; x0 += kTile) {
      const int x1 = std::min(x0 + kTile, width), y1 = std::min(y0 + kTile, height);
      const std::uint32_t npix = std::uint32_t((x1 - x0) * (y1 - y0));
      std::uint32_t next_pixel = 0, next_sample = 0;
      int px = x0, py = y0;
      while (next_pixel < npix) {
        std::uint32_t size = 0; // the batch's samples
        while (next_pixel < npix && size < kBatch) {
          const std::uint32_t room = kBatch - size;
          if (next_sample == 0 && room >= spp && has_rows<Sampler>) {
            const std::uint32_t pixels = std::min(room / spp, std::uint32_t(x1 - px));
            if (null)
              asm volatile("" ::: "memory");
            else if constexpr (has_rows<Sampler>)
              ps.pixel_row_points(px, py, pixels, fx + size, fy + size);
            for (std::uint32_t q = 0; q < pixels; ++q)
              for (std::uint32_t i = 0, in_replica = 0; i < spp; ++i) {
                if (++in_replica == n) in_replica = 0;
                ends += in_replica == 0;
              }
            size += pixels * spp;
            next_pixel += pixels;
            px += int(pixels);
            if (px == x1) {
              px = x0;
              ++py;
            }
            continue;
          }
          if (next_sample == 0) {
            if (null)
              asm volatile("" ::: "memory");
            else
              ps.start_pixel(px, py);
          }
          const std::uint32_t count = std::min(spp - next_sample, room);
          if (null)
            asm volatile("" ::: "memory");
          else
            ps.film_points(next_sample, count, fx + size, fy + size);
          std::uint32_t in_replica = next_sample % n;
          for (std::uint32_t i = 0; i < count; ++i) {
            if (++in_replica == n) in_replica = 0;
            ends += in_replica == 0;
          }
          size += count;
          next_sample += count;
          if (next_sample == spp) {
            next_sample = 0;
            ++next_pixel;
            if (++px == x1) {
              px = x0;
              ++py;
            }
          }
        }
        for (std::uint32_t i = 0; i < size; ++i)
          sum += fx[i] + fy[i];
      }
    }
  return sum + double(ends);
}
// take_all_tiles above 1 spp for a sampler with film_points (this tree's and main's
// since sampler2), else take_all.
template <class Sampler> double take(Sampler& ps, int width, int height, bool null) {
  if constexpr (requires(double* f) { ps.film_points(0, 1, f, f); })
    if (ps.spp() > 1) return take_all_tiles(ps, width, height, null);
  return take_all(ps, width, height, null);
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
  const double sum = take(ps, width, height, argc == 5);
  std::printf("%llu %u %.17g\n", (unsigned long long)(std::uint64_t(width) * std::uint64_t(height) * spp),
              ps.replicas(), sum);
  return 0;
}
