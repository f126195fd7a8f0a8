// Rendering to a target error (issue 9 item 3, docs/outputs.md "Rendering to a target"):
// whole renders ("passes") at spp, 2 spp, 4 spp, ... of one prepared scene and observer,
// each deterministic on its own (the same seed, so pass k gives the same bytes on any
// thread count and in any run), until the film's noise estimate (Film::relative_noise)
// is at or below the target, the next pass would pass the time limit, or spp would pass
// max_spp. The result is the last pass; earlier passes are discarded (at most as much work
// again as the last pass).
#pragma once

#include "relray/render/renderer.h"

#include <cstdint>
#include <vector>

namespace relray::render {

struct TargetOptions {
  double target_noise = 0.0;        // relative (relray:relative_noise); 0: no target
  double time_limit_s = 0.0;        // wall-clock budget for all passes; 0: none
  std::uint32_t max_spp = 1u << 20; // the ladder stops here
};

struct PassReport {
  std::uint32_t spp = 0;
  double relative_noise = -1.0;
  double seconds = 0.0;
};

struct TargetResult {
  RenderResult result; // the last pass
  std::vector<PassReport> passes;
  bool reached = false; // the noise estimate reached the target
  std::string stop_reason;
};

// The first pass uses options.spp (at least 2, so that the estimate exists). A pass is
// started only if the time used so far plus twice the last pass's time (the next pass
// has twice the samples) fits in the limit; the first pass always runs.
TargetResult render_to_target(const PreparedScene& scene, const camera::Observer& observer,
                              const camera::Projection& projection, const std::vector<scene::Aov>& aovs,
                              const FrameOptions& options, bool reproducible, const TargetOptions& target);

} // namespace relray::render
