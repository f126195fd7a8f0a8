// `relray trace SCENE --rays rays.csv -o values.csv [--wavelengths 450,550,650]`: ray
// lists answered exactly, the oracle for other renderers' unit tests (docs/trace.md).
// Streams: reads a batch of rows, answers it on all threads, writes it, in bounded memory
// at any ray count.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace relray::cli {

struct TraceArgs {
  std::string scene, rays, output, wavelengths;
  std::vector<std::string> sets;
  int threads = 0;       // 0: all cores
  int batch_rows = 8192; // rows read, answered and written at a time (hidden --batch-rows, for tests)
  bool quiet = false;
};

CLI::App* add_trace_subcommand(CLI::App& app, TraceArgs& args);
// Throws std::runtime_error (one line) for bad input; writes nothing then.
int run_trace(const TraceArgs& args);

} // namespace relray::cli
