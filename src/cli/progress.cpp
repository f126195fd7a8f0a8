#include "progress.h"

#include "duration_text.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <unistd.h>

namespace relray::cli {

bool progress_wanted(bool quiet) { return !quiet && ::isatty(STDERR_FILENO) == 1; }

std::string progress_line(std::uint64_t done, std::uint64_t total, double elapsed, int width) {
  const double f = total > 0 ? double(std::min(done, total)) / double(total) : 1.0;
  const int filled = int(std::floor(f * width));
  std::string bar = "[" + std::string(size_t(filled), '#') + std::string(size_t(width - filled), '-') + "]";
  char pct[16];
  std::snprintf(pct, sizeof pct, " %5.1f %%", 100.0 * f);
  // The rate so far predicts the rest: tiles cost about the same on average.
  const std::string left =
      done == 0 ? "time left unknown"
                : "about " + duration_text(elapsed / double(done) * double(total - done)) + " left";
  return bar + pct + "  " + duration_text(elapsed) + " elapsed, " + left;
}

ProgressBar::ProgressBar(const render::FrameControl& control, std::uint64_t total, bool enabled,
                         std::string label)
    : control_(control), total_(total), label_(std::move(label)), enabled_(enabled) {
  if (enabled_) thread_ = std::thread([this] { run(); });
}

ProgressBar::~ProgressBar() {
  if (!enabled_) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void ProgressBar::run() {
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t last = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string line = label_ + progress_line(control_.pixels_done.load(), total_, elapsed);
    // Pad over a longer previous line; \r returns to the start (no terminal escapes, so a
    // dumb terminal shows it too).
    std::fprintf(stderr, "\r%s%s", line.c_str(),
                 std::string(last > line.size() ? last - line.size() : 0, ' ').c_str());
    std::fflush(stderr);
    last = line.size();
    if (wake_.wait_for(lock, std::chrono::milliseconds(250), [this] { return done_; })) break;
  }
  std::fprintf(stderr, "\r%s\r", std::string(last, ' ').c_str());
  std::fflush(stderr);
}

} // namespace relray::cli
