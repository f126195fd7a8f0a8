// The frames of a `render --worldline` sequence, listed lazily (issue 27 item 3), and what
// a frame file must say to be kept by `--resume` (item 2). docs/worldlines.md, "Rendering
// a sequence".
#pragma once

#include "relray/relativity/worldline.h"
#include "relray/render/image.h"
#include "relray/scene/scene.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace relray::cli {

// The most frames a worldline may give at the chosen --fps (or --per-row): a bound on
// the work a sequence is asked to do, checked before anything is listed or allocated. A
// worldline file holds at most 894771 rows, so --per-row is always within it.
inline constexpr std::int64_t kMaxSequenceFrames = 1'000'000;

// Frames `first` to `last` of a worldline, inclusive; frame k's tau and file name are
// computed when asked for, never stored for all frames.
class FrameList {
public:
  // Checks the count (kMaxSequenceFrames, in integers after a floating-point bound that
  // cannot overflow), --frames and the output pattern, and that the first and last frames'
  // tau lie on the worldline (tau grows with k, so every frame between does too). Throws
  // UsageError with a one-line message naming the option, the worldline, its span and the
  // fps.
  FrameList(const relativity::Worldline& w, const std::string& worldline_name, double fps, bool per_row,
            const std::string& frames, const std::string& pattern);
  std::int64_t first() const { return first_; }
  std::int64_t last() const { return last_; }
  std::int64_t count() const { return last_ - first_ + 1; }
  // The worldline's last frame at this fps (frames 0 to it exist).
  std::int64_t worldline_last() const { return worldline_last_; }
  double tau(std::int64_t k) const;
  std::filesystem::path file(std::int64_t k) const;
  // Frame k's name as the pattern gives it (relative stays relative), for messages.
  std::string name(std::int64_t k) const;
  // Every output name writable, before the first frame renders: the first and last names
  // when the frame number is only in the file name (one folder for all), else each.
  void check_writable() const;

private:
  const relativity::Worldline& w_;
  double fps_;
  bool per_row_;
  std::string pattern_;
  std::int64_t first_ = 0, last_ = 0, worldline_last_ = 0;
};

// What a frame file's metadata must say for `--resume` to keep it: this relray, this
// scene (file hash, compact JSON after overrides, the overrides), this worldline (hash),
// this frame number and tau, and the settings that change pixels (spp and seed; the
// others are in the compact JSON). Each entry is an attribute name and its value as text.
struct FrameIdentity {
  std::vector<std::pair<std::string, std::string>> common; // the same for every frame
  static FrameIdentity of(const scene::Scene& scene, const std::string& worldline_sha256);
  // The attributes to write into frame k's EXR besides render's own metadata.
  std::vector<render::Attribute> frame_attributes(std::int64_t k, double tau) const;
};

// Empty when `file` is complete (it reads back whole, at width x height, not marked
// relray:partial) and its metadata says it is frame k at `tau` of this job; otherwise
// why not, in a few words ("relray:seed is '7', this job's is '1'").
// `kept`: where the image read back goes (for its display image).
std::string resume_mismatch(const std::filesystem::path& file, int width, int height,
                            const FrameIdentity& identity, std::int64_t k, double tau,
                            render::Image* kept = nullptr);

// The attribute's value as text, as FrameIdentity compares it (exact: doubles with 17
// digits).
std::string attribute_text(const render::Attribute& a);

} // namespace relray::cli
