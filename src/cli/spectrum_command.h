// `relray spectrum SPEC [--doppler D] [--reflectance] [-o plot.png]`: a spectrum as a scene
// file writes one, observed at rest and at a Doppler factor D (docs/spectrum.md).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace relray::cli {

struct SpectrumArgs {
  std::string spec;    // JSON text, or the name of a .json file holding it
  std::string doppler; // text, checked by the option (e^-700 <= D <= e^700): exit 2 otherwise
  bool reflectance = false;
  std::string plot;
};

CLI::App* add_spectrum_subcommand(CLI::App& app, SpectrumArgs& args);
// Throws std::runtime_error (or SceneError) with a one-line message naming the argument
// or file and JSON path; writes nothing then.
int run_spectrum(const SpectrumArgs& args);

} // namespace relray::cli
