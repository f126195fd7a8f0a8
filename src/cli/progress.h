// The progress bar of a render on a terminal: fraction of pixels done, elapsed time and
// the time left at the rate so far, redrawn on one stderr line a few times a second and
// erased when the frame ends. Nothing is drawn when stderr is not a terminal (logs, pipes,
// the test suite) or with -q.
#pragma once

#include "relray/render/render_frame.h"

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

namespace relray::cli {

// True when a progress bar should be drawn: stderr is a terminal and not `quiet`.
bool progress_wanted(bool quiet);

// "[#########-----------]  45.0 %  12.3 s elapsed, about 15 s left"; `done` of `total`
// after `elapsed` seconds (the time left is unknown before the first pixel is done).
std::string progress_line(std::uint64_t done, std::uint64_t total, double elapsed, int width = 30);

class ProgressBar {
public:
  // Draws for `control` while the object lives, if `enabled`; `label` starts the line.
  ProgressBar(const render::FrameControl& control, std::uint64_t total, bool enabled, std::string label = "");
  ~ProgressBar(); // erases the line
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

private:
  void run();
  const render::FrameControl& control_;
  std::uint64_t total_;
  std::string label_;
  bool enabled_;
  bool done_ = false;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::thread thread_;
};

} // namespace relray::cli
