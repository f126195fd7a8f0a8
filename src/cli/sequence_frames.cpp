#include "sequence_frames.h"

#include "arguments.h"

#include "relray/io/exr.h"
#include "relray/render/metadata.h"
#include "relray/util/compressed_text.h"
#include "relray/util/decimal.h"
#include "relray/util/message_text.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <regex>
#include <stdexcept>

namespace relray::cli {

namespace {

using util::g17;

// The shortest text that reads back as the same double (to_chars), as numbers are quoted.
std::string shortest(double v) {
  char b[40];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

// A frame count as a whole number while it is one a reader can take in, else "about 1e+300".
std::string count_text(double n) {
  if (n < 9.0e18) return std::to_string(static_cast<unsigned long long>(n));
  char b[40];
  std::snprintf(b, sizeof b, "about %.3g", n);
  return b;
}

std::string clipped(const std::string& s) { return util::clip_utf8(util::message_line(s), 60); }

} // namespace

FrameList::FrameList(const relativity::Worldline& w, const std::string& name, double fps, bool per_row,
                     const std::string& frames, const std::string& pattern)
    : w_(w), fps_(fps), per_row_(per_row), pattern_(pattern) {
  const double span = w.tau_end() - w.tau_begin();
  if (per_row) {
    worldline_last_ = std::int64_t(w.rows().size()) - 1;
  } else {
    // Frames 0 to floor(span fps): the product is bounded in floating point first (it may
    // be 1e300, or overflow to inf), and only a product below the limit becomes an integer.
    const double product = span * fps * (1.0 + 1e-12);
    if (!(product < double(kMaxSequenceFrames)))
      throw UsageError("--fps " + shortest(fps) + ": the worldline " + util::printable(name) + " spans " +
                       shortest(span) + " of proper time (tau " + shortest(w.tau_begin()) + " to " +
                       shortest(w.tau_end()) + "), which at " + shortest(fps) +
                       " frames per unit of proper time makes " + count_text(std::floor(product) + 1.0) +
                       " frames, more than the " + std::to_string(kMaxSequenceFrames) +
                       " a sequence may have (docs/worldlines.md); lower --fps or shorten the worldline");
    worldline_last_ = std::int64_t(std::floor(product));
  }
  first_ = 0;
  last_ = worldline_last_;
  if (!frames.empty()) {
    // "A:B" with 0 <= A <= B, at most 9 digits each (the widest %09d field).
    const std::regex re(R"(^(\d{1,9}):(\d{1,9})$)");
    std::smatch m;
    if (!std::regex_match(frames, m, re) || std::stoll(m[1]) > std::stoll(m[2]))
      throw UsageError("--frames: expected A:B with whole numbers 0 <= A <= B, got '" +
                       util::clip_utf8(frames, 40) + "'");
    first_ = std::stoll(m[1]);
    last_ = std::stoll(m[2]);
  }
  // tau grows with k: the first and the last frame bound every frame's.
  for (const std::int64_t k : {first_, last_}) {
    const double t = per_row ? (k <= worldline_last_ ? w.rows()[size_t(k)].tau : INFINITY)
                             : w.tau_begin() + double(k) / fps;
    if (!(k <= worldline_last_ && t >= w.tau_begin() && t <= w.tau_end() * (1.0 + 1e-15) + 1e-300))
      throw UsageError("--frames: frame " + std::to_string(k) + " (tau " + std::to_string(t) +
                       ") is outside the worldline " + util::printable(name) + " (tau " +
                       std::to_string(w.tau_begin()) + " to " + std::to_string(w.tau_end()) +
                       ", frames 0 to " + std::to_string(worldline_last_) + ")");
  }
}

double FrameList::tau(std::int64_t k) const {
  if (per_row_) return w_.rows()[size_t(k)].tau;
  return std::min(w_.tau_begin() + double(k) / fps_, w_.tau_end());
}

std::filesystem::path FrameList::file(std::int64_t k) const { return std::filesystem::absolute(name(k)); }

std::string FrameList::name(std::int64_t k) const {
  char buf[4096];
  // The pattern has one %d or %0Nd (checked) and k < 10^9 fits an int.
  std::snprintf(buf, sizeof buf, pattern_.c_str(), int(k));
  return buf;
}

void FrameList::check_writable() const {
  const size_t field = pattern_.find('%');
  if (pattern_.find('/', field) == std::string::npos) {
    // One folder for every frame: the shortest and the longest name tell all.
    io::check_writable(file(first_));
    io::check_writable(file(last_));
    return;
  }
  for (std::int64_t k = first_; k <= last_; ++k) // a folder per frame (at most kMaxSequenceFrames)
    io::check_writable(file(k));
}

std::string attribute_text(const render::Attribute& a) {
  switch (a.type) {
  case render::Attribute::Type::String:
    return a.s;
  case render::Attribute::Type::Int:
    return std::to_string(a.i);
  case render::Attribute::Type::Double:
  case render::Attribute::Type::Float:
    return g17(a.d);
  default:
    return std::string();
  }
}

FrameIdentity FrameIdentity::of(const scene::Scene& sc, const std::string& worldline_sha256) {
  FrameIdentity id;
  // The plain settings first, so that a mismatch is named by the setting that differs.
  id.common.emplace_back("relray:version", RELRAY_VERSION);
  id.common.emplace_back("relray:scene_sha256", sc.file_sha256);
  id.common.emplace_back("relray:worldline_sha256", worldline_sha256);
  id.common.emplace_back("relray:spp", std::to_string(sc.render.spp));
  id.common.emplace_back("relray:seed", std::to_string(sc.render.seed));
  std::string ov;
  for (const std::string& o : sc.overrides)
    ov += (ov.empty() ? "" : "\n") + o;
  id.common.emplace_back("relray:overrides", ov);
  // The compact scene after the overrides holds every other setting that changes pixels
  // (resolution, camera, spectral options, effects, AOVs, replicas), as metadata.cpp writes it.
  if (sc.source_json.size() <= render::kMaxHeaderSceneJson)
    id.common.emplace_back("relray:scene_json", sc.source_json);
  else
    id.common.emplace_back("relray:scene_json_z", util::deflate_base64(sc.source_json));
  return id;
}

std::vector<render::Attribute> FrameIdentity::frame_attributes(std::int64_t k, double tau) const {
  std::vector<render::Attribute> a;
  a.push_back(render::Attribute::integer("relray:frame", k));
  a.push_back(render::Attribute::real("relray:tau", tau));
  for (const auto& [name, value] : common)
    if (name == "relray:worldline_sha256") a.push_back(render::Attribute::str(name, value));
  return a;
}

std::string resume_mismatch(const std::filesystem::path& file, int width, int height, const FrameIdentity& id,
                            std::int64_t k, double tau, render::Image* kept) {
  render::Image img;
  try {
    img = io::read_exr(file);
  } catch (const std::exception& e) {
    return "it does not read back complete (" + clipped(e.what()) + ")";
  }
  if (img.width != width || img.height != height)
    return "it is " + std::to_string(img.width) + "x" + std::to_string(img.height) +
           ", this job's frames are " + std::to_string(width) + "x" + std::to_string(height);
  const auto find = [&](const std::string& name) -> const render::Attribute* {
    for (const render::Attribute& a : img.attributes)
      if (a.name == name) return &a;
    return nullptr;
  };
  if (find("relray:partial")) return "it is marked relray:partial (a render stopped early)";
  std::vector<std::pair<std::string, std::string>> want = {{"relray:frame", std::to_string(k)},
                                                           {"relray:tau", g17(tau)}};
  want.insert(want.end(), id.common.begin(), id.common.end());
  for (const auto& [name, value] : want) {
    const render::Attribute* a = find(name);
    if (!a) return "it has no " + name;
    const std::string have = attribute_text(*a);
    if (have == value) continue;
    if (value.size() > 60 || have.size() > 60) return name + " differs from this job's";
    return name + " is '" + clipped(have) + "', this job's is '" + clipped(value) + "'";
  }
  if (kept) *kept = std::move(img);
  return std::string();
}

} // namespace relray::cli
