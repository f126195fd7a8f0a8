// The integrator: one relativistic primary ray per sample, traced in the world frame.
//
// Per sample (docs/architecture.md): film point -> observer direction d' (camera, S')
// -> inverse aberration -> world direction d and Doppler factor D -> Embree trace in S
// -> Lambert shading with shadow rays / emission / background -> observed XYZ of the
// world-frame spectrum at D (D^-5 transform under the effect switches) -> linear
// Rec.709 -> box-filtered pixel mean. Tiles run in parallel on TBB; every random number
// is a function of (seed, pixel, sample), so the bytes do not depend on the thread count.
#pragma once

#include "relray/render/image.h"
#include "relray/render/render_plan.h"
#include "relray/scene/scene.h"

#include <cstdint>

namespace relray::render {

struct RenderSettings {
  int threads = 0; // 0: all hardware threads
  // Leave wall time and thread count out of the metadata, so that files are
  // byte-identical across runs and machines.
  bool reproducible = false;
};

struct RenderStats {
  std::uint64_t primary_rays = 0;
  std::uint64_t shadow_rays = 0;
  std::uint64_t aov_rays = 0;          // pixel-centre rays for AOVs
  std::uint64_t nonfinite_samples = 0; // samples whose value was NaN or inf (dropped, reported)
  std::uint64_t clamped_values = 0;    // pixel values beyond float32 range (clamped, reported)
  double seconds = 0.0;                // wall time of the render loop
  // Estimated Monte Carlo error: rms over pixels of the standard error of pixel luminance,
  // divided by the mean pixel luminance. Negative when spp < 2 (no estimate possible).
  double relative_noise = -1.0;
  int threads = 0;
  std::uint64_t rays() const { return primary_rays + shadow_rays + aov_rays; }
};

struct RenderResult {
  Image image;
  RenderStats stats;
  RenderPlan plan;
};

// Throws std::runtime_error (with a message meant for the user) for anything the scene
// loader could not have known, such as a light without visible power.
RenderResult render(const scene::Scene& scene, const RenderSettings& settings);

} // namespace relray::render
