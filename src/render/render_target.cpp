#include "relray/render/render_target.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>

namespace relray::render {

TargetResult render_to_target(const PreparedScene& scene, const camera::Observer& observer,
                              const camera::Projection& projection, const std::vector<scene::Aov>& aovs,
                              const FrameOptions& options, bool reproducible, const TargetOptions& target) {
  if (!(target.target_noise >= 0.0) || !(target.time_limit_s >= 0.0))
    throw std::invalid_argument("render_to_target: target and time limit must be >= 0");
  if (target.target_noise > 0.0 && options.replicas < 2)
    throw std::invalid_argument(
        "--target-noise needs render.replicas >= 2: one replica has no noise estimate");
  TargetResult out;
  FrameOptions pass = options;
  pass.spp = std::max<std::uint32_t>(2, options.spp);
  const std::uint32_t max_spp = std::max(pass.spp, target.max_spp);
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    if (pass.control) pass.control->pixels_done = 0; // progress counts each pass afresh
    RenderResult r = render_observer(scene, observer, projection, aovs, pass, reproducible);
    if (pass.control && pass.control->stop.load()) {
      // Ctrl-C or SIGTERM: keep the last complete pass (docs/outputs.md); only a first pass
      // cut short leaves its unfinished tiles empty.
      if (out.passes.empty()) {
        out.passes.push_back({pass.spp, r.stats.relative_noise, r.stats.seconds});
        out.result = std::move(r);
        out.stop_reason = "interrupted during the first pass";
      } else {
        out.stop_reason =
            "interrupted: the last complete pass (" + std::to_string(out.passes.back().spp) + " spp) is kept";
      }
      break;
    }
    out.passes.push_back({pass.spp, r.stats.relative_noise, r.stats.seconds});
    out.result = std::move(r);
    const double noise = out.result.stats.relative_noise;
    if (target.target_noise > 0.0 && noise >= 0.0 && noise <= target.target_noise) {
      out.reached = true;
      out.stop_reason = "target reached";
      break;
    }
    if (target.target_noise > 0.0 && noise < 0.0) {
      out.stop_reason = "no noise estimate (black image)";
      break;
    }
    if (std::uint64_t(pass.spp) * 2 > max_spp) {
      out.stop_reason = "spp limit " + std::to_string(max_spp) + " reached";
      break;
    }
    const double used = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (target.time_limit_s > 0.0 && used + 2.0 * out.passes.back().seconds > target.time_limit_s) {
      out.stop_reason = "time limit: the next pass would not fit";
      break;
    }
    if (target.target_noise <= 0.0 && target.time_limit_s <= 0.0) {
      out.stop_reason = "no target";
      break;
    }
    pass.spp *= 2;
  }
  return out;
}

} // namespace relray::render
