#include "relray/render/render_frame.h"

#include "relray/render/render_plan.h"
#include "relray/render/sampler.h"

#include "frame_context.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace relray::render {

namespace {

constexpr int kTile = 16;

} // namespace

RenderStats render_frame(const PreparedScene& scene, const camera::Observer& observer,
                         const camera::Projection& projection, Film& film, const FrameOptions& opt) {
  if (film.width() != projection.width() || film.height() != projection.height())
    throw std::invalid_argument("render_frame: the film's size differs from the projection's");
  if (opt.spp < 1) throw std::invalid_argument("render_frame: spp must be >= 1");
  if (replica_count(opt.spp, opt.replicas) > 1 && !film.noise_estimate())
    throw std::invalid_argument("render_frame: replicas > 1 on a film made without the noise estimate");
  const FrameDecisions decided = decide(scene, observer); // as make_plan reports them
  const FrameContext ctx{.scene = scene,
                         .observer = observer,
                         .projection = projection,
                         .film = film,
                         .integrator = Integrator(scene),
                         .aberrate = decided.aberrate,
                         .doppler_factor = decided.doppler_factor,
                         .control = opt.control};

  // Copied per task (it keeps the pixel's scrambles): the points depend only on the pixel.
  const PixelSampler sampler(opt.spp, opt.replicas, opt.seed, film.width());
  const int W = film.width(), H = film.height();
  const int tiles_x = (W + kTile - 1) / kTile, tiles_y = (H + kTile - 1) / kTile;
  // More threads than cores only oversubscribe; TBB would refuse the extra workers anyway.
  const int cores = tbb::this_task_arena::max_concurrency();
  const int threads = opt.threads > 0 ? std::min(opt.threads, cores) : cores;
  FrameCounters total; // each task's counts, added once at its end
  std::mutex total_mutex;
  FrameControl* control = opt.control;
  // Where each tile got, kept only for a frame that can be stopped (RenderStats::samples_reached).
  std::vector<TileReach> reaches(control ? size_t(tiles_x) * size_t(tiles_y) : 0);

  const auto t0 = std::chrono::steady_clock::now();
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y), [&](const tbb::blocked_range<int>& r) {
      FrameCounters c;
      PixelSampler pixel_sampler = sampler;
      thread_local FrameContext::Batch batch; // reused across tiles and frames
      for (int tile = r.begin(); tile != r.end(); ++tile) {
        const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
        const int x1 = std::min(x0 + kTile, W), y1 = std::min(y0 + kTile, H);
        TileReach reach;
        if (ctx.stopped()) {
          // Stopped: the tile is committed empty, so that its pixels are defined (0).
          ctx.commit_empty(x0, y0, x1, 0, std::uint32_t(x1 - x0) * std::uint32_t(y1 - y0));
        } else if (film.spectral()) {
          const std::uint32_t tw = std::uint32_t(x1 - x0), npix = tw * std::uint32_t(y1 - y0);
          reach.full_pixels = npix;
          for (std::uint32_t i = 0; i < npix; ++i) {
            if (ctx.stopped()) {
              reach.full_pixels = i;
              ctx.commit_empty(x0, y0, x1, i, npix);
              break;
            }
            const std::uint32_t got = ctx.pixel(x0 + int(i % tw), y0 + int(i / tw), pixel_sampler, c);
            if (got < opt.spp) { // stopped during the pixel
              reach = {i, got};
              ctx.commit_empty(x0, y0, x1, i + 1, npix);
              break;
            }
          }
        } else {
          reach = ctx.tile(x0, y0, x1, y1, pixel_sampler, c, batch);
        }
        if (!reaches.empty()) reaches[size_t(tile)] = reach;
        c.pixels += reach.full_pixels;
        if (control) control->pixels_done.fetch_add(reach.full_pixels, std::memory_order_relaxed);
      }
      const std::lock_guard lock(total_mutex);
      total += c;
    });
  });
  const auto t1 = std::chrono::steady_clock::now();

  RenderStats st;
  st.add(total);
  st.seconds = std::chrono::duration<double>(t1 - t0).count();
  st.threads = threads;
  st.pixels_total = std::uint64_t(W) * std::uint64_t(H);
  if (st.partial()) {
    st.samples_reached.assign(size_t(st.pixels_total), 0);
    for (int t = 0; t < tiles_x * tiles_y; ++t) {
      const TileReach& rch = reaches[size_t(t)];
      const int x0 = (t % tiles_x) * kTile, y0 = (t / tiles_x) * kTile, tw = std::min(x0 + kTile, W) - x0;
      const std::uint32_t npix = std::uint32_t(tw) * std::uint32_t(std::min(y0 + kTile, H) - y0);
      auto at = [&](std::uint32_t i) {
        return size_t(y0 + int(i / std::uint32_t(tw))) * size_t(W) + size_t(x0) + i % std::uint32_t(tw);
      };
      for (std::uint32_t i = 0; i < rch.full_pixels; ++i)
        st.samples_reached[at(i)] = opt.spp;
      if (rch.full_pixels < npix) st.samples_reached[at(rch.full_pixels)] = rch.partial_samples;
    }
  }
  return st;
}

} // namespace relray::render
