// `relray render SCENE --worldline FILE --frames A:B (--fps F | --per-row)`: a frame
// sequence along a camera worldline in one process, the scene prepared once
// (docs/worldlines.md, "Rendering a sequence").
#pragma once

#include "display_command.h"

#include "relray/scene/scene.h"

#include <string>

namespace relray::cli {

struct SequenceOptions {
  std::string worldline;    // the worldline CSV (relative to the current folder)
  std::string frames;       // "A:B", inclusive; empty: every frame the worldline has
  double fps = 0.0;         // frames per unit of proper time (frame k at tau_0 + k / fps)
  bool per_row = false;     // frame k at row k's tau
  bool resume = false;      // keep frames whose file is complete and this frame of this job
  std::string output;       // file name pattern with one %d or %0Nd; empty: from output.exr
  DisplayArgs display;      // display.output: a display image pattern (--display), or empty
  long long key_frame = -1; // the automatic exposure's frame; negative: the worldline's middle
  int threads = 0;
  bool reproducible = false;
  bool quiet = false; // no progress bar or per-frame lines (-q, the benchmark)
};

// Renders the frames; throws std::runtime_error with a one-line message for bad options,
// a bad worldline file or a frame outside the worldline, before rendering anything.
int run_sequence(const scene::Scene& scene, const SequenceOptions& options);

} // namespace relray::cli
