// `render --worldline ... --display frames.%04d.png`: a display image per frame, every one
// at the same exposure (issue 27 item 4; docs/worldlines.md, "Display images of a
// sequence"), through the OCIO path of `relray display` (display_command.h).
#pragma once

#include "display_command.h"

#include "relray/render/image.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace relray::cli {

class SequenceDisplay {
public:
  // Checks the pattern (one frame number field, a display extension), the first and last
  // names and the view, before anything is rendered. Throws UsageError / IoError.
  SequenceDisplay(const DisplayArgs& args, std::int64_t first, std::int64_t last);
  std::filesystem::path file(std::int64_t k) const;
  std::string name(std::int64_t k) const; // as the pattern gives it, for messages
  // The sidecar that records the exposure: the pattern with its frame field replaced by
  // "display" and its extension by ".json" (out/f.%04d.png -> out/f.display.json).
  const std::filesystem::path& sidecar() const { return sidecar_; }
  // Whether --exposure was given; else the exposure is chosen from a key frame (set_auto).
  bool exposure_given() const { return given_; }
  // The automatic exposure from the key frame's image, as `relray display` chooses it.
  void set_auto(const render::Image& key_frame, std::int64_t key);
  // Writes the sidecar (atomically; every job of a split sequence writes the same text)
  // and returns the one line to print.
  std::string record(const std::string& worldline, const std::string& worldline_sha256,
                     const std::string& scene_sha256) const;
  // Frame k's display image from its rendered (or kept) EXR image.
  void write(const render::Image& image, std::int64_t k) const;
  double exposure_ev() const { return *settings_.exposure_ev; }

private:
  std::string pattern_;
  io::DisplayTransform transform_;
  io::DisplaySettings settings_;
  bool given_ = false;
  std::string source_; // how the exposure was chosen, recorded in each image
  std::int64_t key_ = -1;
  double percentile_luminance_ = 0.0;
  std::filesystem::path sidecar_;
  std::string sidecar_name_; // as derived from the pattern given, for the summary line
};

} // namespace relray::cli
