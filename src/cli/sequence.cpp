#include "sequence.h"

#include "arguments.h"
#include "interrupt.h"
#include "progress.h"
#include "work_bounds.h"

#include "relray/camera/observer.h"
#include "relray/camera/projection.h"
#include "relray/io/exr.h"
#include "relray/render/renderer.h"
#include "relray/scene/message_text.h"
#include "relray/scene/scene_loader.h"
#include "relray/scene/worldline_file.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <glm/geometric.hpp>
#include <regex>
#include <stdexcept>
#include <vector>

namespace relray::cli {

namespace {

struct Frame {
  long number;
  double tau;
  std::filesystem::path file;
};

// "A:B" with 0 <= A <= B.
std::pair<long, long> parse_range(const std::string& s, long last) {
  if (s.empty()) return {0, last};
  const std::regex re(R"(^(\d{1,9}):(\d{1,9})$)");
  std::smatch m;
  if (!std::regex_match(s, m, re) || std::stol(m[1]) > std::stol(m[2]))
    throw UsageError("--frames: expected A:B with whole numbers 0 <= A <= B, got '" +
                     scene::clip_utf8(s, 40) + "'");
  return {std::stol(m[1]), std::stol(m[2])};
}

// The output pattern's one %d or %0Nd, filled with the frame number.
std::filesystem::path frame_file(const std::string& pattern, long number) {
  char buf[4096];
  std::snprintf(buf, sizeof buf, pattern.c_str(), number);
  return std::filesystem::absolute(buf);
}

std::string checked_pattern(const std::string& p) {
  const std::regex one(R"(^[^%]*%0?[1-9]?d[^%]*$)");
  if (!std::regex_match(p, one))
    throw UsageError("'" + scene::message_line(p) +
                     "': a sequence needs an output name with one frame number field, %d or " +
                     "%0Nd (N at most 9), such as out.%04d.exr");
  return p;
}

// The scene's output.exr with ".%04d" before its extension.
std::string default_pattern(const std::filesystem::path& exr) {
  std::filesystem::path p = exr;
  const std::string ext = p.extension().string();
  p.replace_extension();
  return p.string() + ".%04d" + ext;
}

// A frame file that exists and reads back with the frame's size is complete (files are
// written to a temporary name and renamed, so a partial file cannot have the final name).
bool complete(const std::filesystem::path& f, int w, int h) {
  std::error_code ec;
  if (!std::filesystem::exists(f, ec)) return false;
  try {
    const render::Image img = io::read_exr(f);
    return img.width == w && img.height == h;
  } catch (const std::exception&) {
    return false;
  }
}

} // namespace

int run_sequence(const scene::Scene& sc, const SequenceOptions& o) {
  if ((o.fps > 0.0) == o.per_row)
    throw UsageError("--worldline: give exactly one of --fps F (frames per unit of proper time) or "
                     "--per-row (one frame per worldline row)");
  if (o.fps < 0.0 || !std::isfinite(o.fps)) throw UsageError("--fps: expected a finite number > 0");
  // The camera's forward and up are its body axes; the worldline turns them (the file's
  // quaternions, or Fermi-Walker transport from the identity at the first row).
  const relativity::Worldline w = scene::load_worldline_file(o.worldline);
  const std::vector<relativity::WorldlineRow>& rows = w.rows();
  // Spectrum tables with extrapolation "error" must cover the worldline's whole range of
  // speeds; along a step the rapidity stays within its rows' (the step is a geodesic of the
  // velocity hyperboloid, on which the distance from rest is convex).
  double max_eta = 0.0;
  for (const relativity::WorldlineRow& row : rows)
    max_eta = std::max(max_eta, std::asinh(glm::length(row.u)));
  scene::check_spectral_coverage(sc, max_eta, "the worldline " + o.worldline);
  const double span = w.tau_end() - w.tau_begin();
  const long last = o.per_row ? long(rows.size()) - 1 : long(std::floor(span * o.fps * (1.0 + 1e-12)));
  const auto [first_frame, last_frame] = parse_range(o.frames, last);
  const std::string pattern = checked_pattern(o.output.empty() ? default_pattern(sc.output.exr) : o.output);

  // Every frame is checked before anything is rendered.
  std::vector<Frame> frames;
  for (long k = first_frame; k <= last_frame; ++k) {
    const double tau = o.per_row ? (k < long(rows.size()) ? rows[size_t(k)].tau : INFINITY)
                                 : w.tau_begin() + double(k) / o.fps;
    if (!(tau >= w.tau_begin() && tau <= w.tau_end() * (1.0 + 1e-15) + 1e-300))
      throw UsageError("--frames: frame " + std::to_string(k) + " (tau " + std::to_string(tau) +
                       ") is outside the worldline " + scene::printable(o.worldline) + " (tau " +
                       std::to_string(w.tau_begin()) + " to " + std::to_string(w.tau_end()) +
                       ", frames 0 to " + std::to_string(last) + ")");
    frames.push_back({k, std::min(tau, w.tau_end()), frame_file(pattern, k)});
  }
  for (const Frame& f : frames)
    io::check_writable(f.file);

  check_memory(sc, false); // one frame's film at a time
  // The spectral error bound covers every frame's D: the worldline's fastest row (above).
  // The scene camera's own velocity is not used in a sequence, so it does not widen it.
  const render::PreparedScene prepared(sc, max_eta);
  const auto projection = camera::make_projection(sc.camera);
  render::FrameOptions options{std::uint32_t(sc.render.spp), sc.render.seed, o.threads};
  options.replicas = std::uint32_t(sc.render.replicas);
  const auto t0 = std::chrono::steady_clock::now();
  size_t done = 0;
  for (const Frame& f : frames) {
    if (o.resume && complete(f.file, projection->width(), projection->height())) {
      if (!o.quiet)
        std::printf("frame %ld: %s is complete, skipped (--resume)\n", f.number, f.file.string().c_str());
      ++done;
      continue;
    }
    const relativity::WorldlineSample s = w.sample(f.tau);
    for (int i = 0; i < 3; ++i)
      if (!(std::abs(s.event.x[i]) <= 1e12))
        throw std::runtime_error(o.worldline + ": frame " + std::to_string(f.number) +
                                 ": the observer is beyond 1e12 scene units, where single-precision tracing "
                                 "has no precision left");
    const camera::Observer observer(s.event.t, s.event.x, s.velocity, s.orientation * sc.camera.forward,
                                    s.orientation * sc.camera.up);
    // A frame stopped by Ctrl-C or SIGTERM is not written: every frame file that exists is
    // complete, so --resume continues the sequence where it stopped.
    render::FrameControl control;
    options.control = &control;
    watch_interrupts(&control);
    render::RenderResult r = [&] {
      const ProgressBar bar(control, std::uint64_t(projection->width()) * std::uint64_t(projection->height()),
                            progress_wanted(o.quiet), "frame " + std::to_string(f.number) + " ");
      return render::render_observer(prepared, observer, *projection, sc.output.aovs, options,
                                     o.reproducible);
    }();
    watch_interrupts(nullptr);
    if (const int sig = interrupt_signal(); sig != 0) {
      std::fprintf(
          stderr,
          "relray: interrupted (%s): %zu of %zu frames were written, frame %ld was not (render again "
          "with --resume to continue)\n",
          signal_name(sig).c_str(), done, frames.size(), f.number);
      return 128 + sig;
    }
    auto& a = r.image.attributes;
    a.push_back(render::Attribute::integer("relray:frame", f.number));
    a.push_back(render::Attribute::real("relray:tau", s.tau));
    a.push_back(render::Attribute::str("relray:worldline_file", o.worldline));
    a.push_back(render::Attribute::str("relray:orientation_source",
                                       w.orientation_from_rows()
                                           ? "worldline file quaternions (slerp between rows)"
                                           : "Fermi-Walker transport from the camera's forward/up at the "
                                             "first row"));
    io::write_exr(r.image, f.file, io::write_options(sc.output, r.stats.threads));
    ++done;
    if (o.quiet) continue;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double left = elapsed / double(done) * double(frames.size() - done);
    std::printf("frame %ld (%zu/%zu), tau %.6g, beta %.9g: %.3f s, about %.0f s left -> %s\n", f.number, done,
                frames.size(), s.tau, s.velocity.beta(), r.stats.seconds, left,
                scene::printable(f.file.string()).c_str());
    std::fflush(stdout);
  }
  return 0;
}

} // namespace relray::cli
