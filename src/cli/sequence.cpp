#include "sequence.h"

#include "arguments.h"
#include "duration_text.h"
#include "interrupt.h"
#include "progress.h"
#include "sequence_display.h"
#include "sequence_frames.h"
#include "work_bounds.h"

#include "relray/camera/observer.h"
#include "relray/camera/projection.h"
#include "relray/io/exr.h"
#include "relray/render/renderer.h"
#include "relray/scene/formats/worldline_file.h"
#include "relray/scene/scene_loader.h"
#include "relray/util/message_text.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <glm/geometric.hpp>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <optional>
#include <regex>
#include <stdexcept>
#include <vector>

namespace relray::cli {

namespace {

std::string checked_pattern(const std::string& p) {
  const std::regex one(R"(^[^%]*%0?[1-9]?d[^%]*$)");
  if (!std::regex_match(p, one))
    throw UsageError("'" + util::message_line(p) +
                     "': a sequence needs an output name with one frame number field, %d or " +
                     "%0Nd (N at most 9), such as out.%04d.exr");
  return p;
}

// Without -o: the scene's output.exr with ".<worldline name>.%04d" before its extension
// (out/fig8.fig8_worldline.0000.exr), so that a quick sequence does not overwrite frames
// rendered with -o out/fig8.%04d.exr (the README's) or those of another worldline.
std::string default_pattern(const std::filesystem::path& exr, const std::string& worldline) {
  std::filesystem::path p = exr;
  const std::string ext = p.extension().string();
  p.replace_extension();
  std::string stem = std::filesystem::path(worldline).stem().string();
  for (char& c : stem) // the stem becomes part of a printf pattern and of a file name
    if (c == '%' || c == '/') c = '_';
  return p.string() + "." + stem + ".%04d" + ext;
}

} // namespace

namespace {

// Every frame allocates and frees the same large buffers (the film, the image, the EXR
// writer's): glibc would map each above 128 KiB afresh and unmap it on free, or trim the
// heap after it, so every frame faulted its ~2 MB in again (measured: 570 page faults and
// 4 ms of system time per 320x180 frame, and 10 % more user time). Keeping freed memory in
// the heap lets the next frame reuse it; the peak stays one frame's.
void keep_frame_buffers() {
#ifdef __GLIBC__
  mallopt(M_MMAP_THRESHOLD, 32 << 20); // glibc's largest on 64-bit; larger frames stay mapped
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
#endif
}

} // namespace

int run_sequence(const scene::Scene& sc, const SequenceOptions& o) {
  keep_frame_buffers();
  if ((o.fps > 0.0) == o.per_row)
    throw UsageError("--worldline: give exactly one of --fps F (frames per unit of proper time) or "
                     "--per-row (one frame per worldline row)");
  if (o.fps < 0.0 || !std::isfinite(o.fps)) throw UsageError("--fps: expected a finite number > 0");
  // The camera's forward and up are its body axes; the worldline turns them (the file's
  // quaternions, or Fermi-Walker transport from the identity at the first row).
  std::string worldline_sha256;
  const relativity::Worldline w = scene::load_worldline_file(o.worldline, worldline_sha256);
  const std::vector<relativity::WorldlineRow>& rows = w.rows();
  // Spectrum tables with extrapolation "error" must cover the worldline's whole range of
  // speeds; along a step the rapidity stays within its rows' (the step is a geodesic of the
  // velocity hyperboloid, on which the distance from rest is convex).
  double max_eta = 0.0;
  for (const relativity::WorldlineRow& row : rows)
    max_eta = std::max(max_eta, std::asinh(glm::length(row.u)));
  scene::check_spectral_coverage(sc, max_eta, "the worldline " + o.worldline);
  const std::string pattern =
      checked_pattern(o.output.empty() ? default_pattern(sc.output.exr, o.worldline) : o.output);
  // Every frame is checked before anything is rendered; the frames are not listed.
  const FrameList frames(w, o.worldline, o.fps, o.per_row, o.frames, pattern);
  frames.check_writable();
  const FrameIdentity identity = FrameIdentity::of(sc, worldline_sha256);

  std::optional<SequenceDisplay> display;
  if (!o.display.output.empty()) display.emplace(o.display, frames.first(), frames.last());
  check_memory(sc, display.has_value()); // one frame's film at a time
  const auto projection = camera::make_projection(sc.camera);
  const int width = projection->width(), height = projection->height();

  // The automatic display exposure comes from one key frame of the whole sequence (the
  // worldline's middle frame unless --key-frame), so that every job of a split sequence
  // chooses the same: read back when its file is this job's, else rendered here.
  std::int64_t key = -1;
  render::Image key_image;
  bool render_key = false;
  if (display && !display->exposure_given()) {
    key = o.key_frame >= 0 ? std::int64_t(o.key_frame) : frames.worldline_last() / 2;
    if (key > frames.worldline_last())
      throw UsageError("--key-frame " + std::to_string(key) + ": the worldline " +
                       util::printable(o.worldline) + " has frames 0 to " +
                       std::to_string(frames.worldline_last()) + " at this --fps");
    std::error_code ec;
    const std::filesystem::path f = frames.file(key);
    render_key = !(std::filesystem::exists(f, ec) &&
                   resume_mismatch(f, width, height, identity, key, frames.tau(key), &key_image).empty());
  }

  // The spectral error bound covers every frame's D: the worldline's fastest row (above),
  // so that every job of a split sequence chooses the same node counts. The scene camera's
  // own velocity is not used in a sequence, so it does not widen it. The Planck tables are
  // built only for the frames this process renders (the key frame included): the rows
  // around their tau range bound their rapidity.
  double tau_a = frames.tau(frames.first()), tau_b = frames.tau(frames.last());
  if (render_key) {
    tau_a = std::min(tau_a, frames.tau(key));
    tau_b = std::max(tau_b, frames.tau(key));
  }
  size_t row_a = 0, row_b = rows.size() - 1;
  while (row_a + 1 < rows.size() && rows[row_a + 1].tau <= tau_a)
    ++row_a;
  while (row_b > 0 && rows[row_b - 1].tau >= tau_b)
    --row_b;
  double job_eta = 0.0;
  for (size_t i = row_a; i <= std::max(row_a, row_b); ++i)
    job_eta = std::max(job_eta, std::asinh(glm::length(rows[i].u)));
  const render::PreparedScene prepared(sc, max_eta, job_eta);
  render::FrameOptions options{std::uint32_t(sc.render.spp), sc.render.seed, o.threads};
  options.replicas = std::uint32_t(sc.render.replicas);

  // Frame k's observer, rendered, with the sequence's metadata; empty when Ctrl-C or
  // SIGTERM stopped it (then nothing of it is written).
  const auto render_frame = [&](std::int64_t k, double tau,
                                relativity::WorldlineSample& s) -> std::optional<render::RenderResult> {
    s = w.sample(tau);
    for (int i = 0; i < 3; ++i)
      if (!(std::abs(s.event.x[i]) <= 1e12))
        throw std::runtime_error(o.worldline + ": frame " + std::to_string(k) +
                                 ": the observer is beyond 1e12 scene units, where single-precision tracing "
                                 "has no precision left");
    const camera::Observer observer(s.event.t, s.event.x, s.velocity, s.orientation * sc.camera.forward,
                                    s.orientation * sc.camera.up);
    render::FrameControl control;
    options.control = &control;
    watch_interrupts(&control);
    render::RenderResult r = [&] {
      const ProgressBar bar(control, std::uint64_t(width) * std::uint64_t(height), progress_wanted(o.quiet),
                            "frame " + std::to_string(k) + " ");
      return render::render_observer(prepared, observer, *projection, sc.output.aovs, options,
                                     o.reproducible);
    }();
    watch_interrupts(nullptr);
    if (interrupt_signal() != 0) return std::nullopt;
    auto& a = r.image.attributes;
    for (render::Attribute& f : identity.frame_attributes(k, tau))
      a.push_back(std::move(f));
    a.push_back(render::Attribute::str("relray:worldline_file", o.worldline));
    a.push_back(render::Attribute::str("relray:orientation_source",
                                       w.orientation_from_rows()
                                           ? "worldline file quaternions (slerp between rows)"
                                           : "Fermi-Walker transport from the camera's forward/up at the "
                                             "first row"));
    return r;
  };

  const std::int64_t total = frames.count();
  std::int64_t done = 0, rendered = 0;
  const auto interrupted = [&](std::int64_t k) {
    const int sig = interrupt_signal();
    std::fprintf(
        stderr,
        "relray: interrupted (%s): %lld of %lld frames were written, frame %lld was not (render again "
        "with --resume to continue)\n",
        signal_name(sig).c_str(), (long long)done, (long long)total, (long long)k);
    return 128 + sig;
  };
  std::optional<render::RenderResult> key_result; // the key frame, when this job renders it
  if (display && !display->exposure_given()) {
    if (render_key) {
      relativity::WorldlineSample s;
      key_result = render_frame(key, frames.tau(key), s);
      if (!key_result) return interrupted(key);
      key_image = key_result->image;
    }
    display->set_auto(key_image, key);
  }
  if (display) {
    const std::string line = display->record(o.worldline, worldline_sha256, sc.file_sha256);
    if (!o.quiet) std::printf("%s\n", line.c_str());
  }

  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t k = frames.first(); k <= frames.last(); ++k) {
    const double tau = frames.tau(k);
    const std::filesystem::path file = frames.file(k);
    std::error_code ec;
    if (o.resume && std::filesystem::exists(file, ec)) {
      render::Image kept;
      const std::string why =
          resume_mismatch(file, width, height, identity, k, tau, display ? &kept : nullptr);
      if (why.empty()) {
        // The display image from the kept frame: the same bytes as when it was rendered.
        if (display) display->write(kept, k);
        if (!o.quiet)
          std::printf("frame %lld: %s is complete, skipped (--resume)\n", (long long)k,
                      util::printable(frames.name(k)).c_str());
        ++done;
        continue;
      }
      // Said even with -q: a file that is there is replaced.
      std::printf("frame %lld: %s is not this frame of this job: %s; rendering it again (--resume)\n",
                  (long long)k, util::printable(frames.name(k)).c_str(), why.c_str());
      std::fflush(stdout);
    }
    relativity::WorldlineSample s;
    std::optional<render::RenderResult> r;
    if (key_result && k == key) {
      r = std::move(key_result);
      key_result.reset();
      s = w.sample(tau);
    } else {
      r = render_frame(k, tau, s);
    }
    // A frame stopped by Ctrl-C or SIGTERM is not written: every frame file that exists is
    // complete, so --resume continues the sequence where it stopped.
    if (!r) return interrupted(k);
    io::write_exr(r->image, file, io::write_options(sc.output, r->stats.threads));
    if (display) display->write(r->image, k);
    ++done;
    ++rendered;
    if (o.quiet) continue;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double left = elapsed / double(rendered) * double(total - done);
    std::printf("frame %lld (%lld/%lld), tau %.6g, beta %.9g: %s, about %s left -> %s%s\n", (long long)k,
                (long long)done, (long long)total, tau, s.velocity.beta(),
                duration_text(r->stats.seconds).c_str(), duration_text(left).c_str(),
                util::printable(frames.name(k)).c_str(),
                display ? (" + " + util::printable(display->name(k))).c_str() : "");
    std::fflush(stdout);
  }
  // The one line -q keeps: what was written and kept, the time, and where (the pattern as
  // given with -o, or as derived from output.exr).
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("sequence: %lld frames, %lld rendered, %lld kept (--resume), %s -> %s%s\n", (long long)total,
              (long long)rendered, (long long)(done - rendered), duration_text(elapsed).c_str(),
              util::printable(pattern).c_str(),
              display ? (" + " + util::printable(o.display.output)).c_str() : "");
  return 0;
}

} // namespace relray::cli
