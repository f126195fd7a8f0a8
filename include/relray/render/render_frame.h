// One frame: the tile loop over a film, for one observer and one projection, on a scene
// prepared once (docs/architecture.md). Per sample: film point -> camera direction
// (projection) -> S' direction (observer orientation) -> inverse aberration -> world ray
// and Doppler factor D -> Integrator::Li -> the film's estimate. Tiles run on TBB; every
// random number is a function of (seed, pixel, sample), so the bytes do not depend on the
// thread count, and a frame depends only on its own inputs (frames can be split across
// processes in any way).
#pragma once

#include "relray/camera/observer.h"
#include "relray/camera/projection.h"
#include "relray/render/film.h"
#include "relray/render/integrator.h"
#include "relray/render/prepared_scene.h"

#include <atomic>
#include <cstdint>
#include <vector>

namespace relray::render {

// Lets a caller watch a frame and stop it early (the CLI's progress bar and Ctrl-C).
// Both members are lock-free atomics, so a signal handler may set `stop`.
struct FrameControl {
  // Once set, the render stops at the next batch of samples (at most 128 samples per
  // thread later, at any spp): the pixel under way keeps the samples it has, pixels not
  // started are committed empty (like pixels without a ray: 0, alpha 0, ids 0).
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> pixels_done{0}; // pixels whose samples are all in the film
};

struct FrameOptions {
  std::uint32_t spp = 1; // >= 1
  std::uint64_t seed = 1;
  int threads = 0;                 // 0: all hardware threads
  FrameControl* control = nullptr; // optional
  // Observer-frame wavelengths (nm) of a spectral image beside the RGB one (empty: none;
  // render_observer gives the film a SpectralFilm for them).
  std::vector<double> spectral_nm{};
  // Independent replicas the spp samples are split into, for the noise estimate
  // (render.replicas; sampler.h, replica_count: the number actually used).
  std::uint32_t replicas = 4;
};

// The work one thread of the tile loop counted (integer sums: the frame's totals do not
// depend on how the tiles were split between threads).
struct FrameCounters {
  IntegratorCounters in;
  std::uint64_t nonfinite = 0, clamped = 0, aberrations = 0, dopplers = 0;
  std::uint64_t cryptomatte = 0; // samples whose primary hit went to the Cryptomatte AOVs
  std::uint64_t pixels = 0;      // pixels rendered with all their samples
  FrameCounters& operator+=(const FrameCounters& o) {
    in += o.in;
    nonfinite += o.nonfinite;
    clamped += o.clamped;
    aberrations += o.aberrations;
    dopplers += o.dopplers;
    cryptomatte += o.cryptomatte;
    pixels += o.pixels;
    return *this;
  }
};

struct RenderStats {
  std::uint64_t primary_rays = 0;
  std::uint64_t shadow_rays = 0;
  std::uint64_t aov_rays = 0;          // pixel-centre rays for AOVs
  std::uint64_t nonfinite_samples = 0; // samples whose value was NaN (dropped, reported)
  std::uint64_t clamped_samples = 0;   // samples that overflowed double (clamped to float max, reported)
  std::uint64_t clamped_values = 0;    // pixel values beyond float32 range (clamped, reported)
  // Work the render plan may skip, counted so that tests can check it was skipped.
  std::uint64_t aberrations = 0;          // inverse aberrations of a direction
  std::uint64_t doppler_evaluations = 0;  // D computed without aberration
  std::uint64_t spectral_evaluations = 0; // observations of a radiance term
  std::uint64_t cryptomatte_samples = 0;  // samples whose primary hit the Cryptomatte AOVs counted
  double seconds = 0.0;                   // wall time of the tile loop
  // Pixels rendered with all their samples: every pixel, unless FrameControl::stop ended
  // the frame early (then the image is partial).
  std::uint64_t pixels_rendered = 0;
  std::uint64_t pixels_total = 0;
  bool partial() const { return pixels_rendered < pixels_total; }
  // Of a partial frame only: each pixel's samples (row-major), spp for a finished pixel,
  // fewer for one stopped during its samples, 0 for one not started. Empty otherwise.
  std::vector<std::uint32_t> samples_reached;
  // Estimated Monte Carlo error (Film::relative_noise); negative when there is none.
  double relative_noise = -1.0;
  int threads = 0;
  std::uint64_t rays() const { return primary_rays + shadow_rays + aov_rays; }
  // Adds a frame's counters to the counts above (every one but pixels_total).
  void add(const FrameCounters& c) {
    primary_rays += c.in.primary;
    shadow_rays += c.in.shadow;
    aov_rays += c.in.aov;
    spectral_evaluations += c.in.spectral;
    nonfinite_samples += c.nonfinite;
    clamped_samples += c.clamped;
    aberrations += c.aberrations;
    doppler_evaluations += c.dopplers;
    cryptomatte_samples += c.cryptomatte;
    pixels_rendered += c.pixels;
  }
};

// Renders into `film` (whose size must be the projection's). Fills every counter but
// relative_noise and clamped_values, which come from film.develop().
RenderStats render_frame(const PreparedScene& scene, const camera::Observer& observer,
                         const camera::Projection& projection, Film& film, const FrameOptions& options);

} // namespace relray::render
