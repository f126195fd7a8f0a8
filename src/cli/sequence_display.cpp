#include "sequence_display.h"

#include "arguments.h"

#include "relray/util/atomic_file.h"
#include "relray/util/decimal.h"
#include "relray/util/message_text.h"

#include <cstdio>
#include <regex>

namespace relray::cli {

namespace {

using util::g17;

// A JSON string literal (the names are the user's: quotes, backslashes, control bytes).
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += char(c);
    } else if (c < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      out += b;
    } else {
      out += char(c);
    }
  }
  return out + "\"";
}

} // namespace

SequenceDisplay::SequenceDisplay(const DisplayArgs& a, std::int64_t first, std::int64_t last)
    : pattern_(a.output), transform_(a.view) {
  const std::regex one(R"(^([^%]*)%0?[1-9]?d([^%]*)$)");
  std::smatch m;
  if (!std::regex_match(pattern_, m, one))
    throw UsageError("--display '" + util::message_line(pattern_) +
                     "': a sequence needs a display name with one frame number field, %d or %0Nd (N at "
                     "most 9), such as frames.%04d.png");
  io::check_display_name(file(first));
  io::check_display_name(file(last));
  settings_.view = a.view;
  settings_.percentile = a.percentile;
  if (a.exposure_opt && a.exposure_opt->count() > 0) {
    given_ = true;
    settings_.exposure_ev = a.exposure;
    char b[96];
    std::snprintf(b, sizeof b, "given: --exposure %.4f", a.exposure);
    source_ = b;
  }
  std::filesystem::path side = std::string(m[1]) + "display" + std::string(m[2]);
  side.replace_extension(".json");
  sidecar_ = std::filesystem::absolute(side);
  sidecar_name_ = side.string();
}

std::filesystem::path SequenceDisplay::file(std::int64_t k) const {
  return std::filesystem::absolute(name(k));
}

std::string SequenceDisplay::name(std::int64_t k) const {
  char buf[4096];
  std::snprintf(buf, sizeof buf, pattern_.c_str(), int(k)); // k < 10^9, one field (checked)
  return buf;
}

void SequenceDisplay::set_auto(const render::Image& key_frame, std::int64_t key) {
  // make_display's own choice (luminance percentile -> 1, rounded to 1e-4 stops), so the
  // EV is that of `relray display key.exr`.
  io::DisplaySettings automatic = settings_;
  automatic.exposure_ev.reset();
  const io::DisplayImage d = io::make_display(as_rec709(key_frame), transform_, automatic);
  settings_.exposure_ev = d.stats.exposure_ev;
  key_ = key;
  percentile_luminance_ = d.stats.percentile_luminance;
  char b[160];
  std::snprintf(b, sizeof b, "automatic on key frame %lld: Y at percentile %g = %.4g -> 1", (long long)key,
                settings_.percentile, percentile_luminance_);
  source_ = b;
}

std::string SequenceDisplay::record(const std::string& worldline, const std::string& worldline_sha256,
                                    const std::string& scene_sha256) const {
  std::string j = "{\n  \"format\": \"relray-sequence-display/1\",\n";
  j += "  \"display\": " + quoted(pattern_) + ",\n";
  j += "  \"view\": " + quoted(settings_.view) + ",\n";
  j += "  \"exposure_ev\": " + g17(exposure_ev()) + ",\n";
  j += "  \"exposure\": " + quoted(given_ ? "given" : "automatic") + ",\n";
  if (!given_) {
    j += "  \"key_frame\": " + std::to_string(key_) + ",\n";
    j += "  \"percentile\": " + g17(settings_.percentile) + ",\n";
    j += "  \"percentile_luminance\": " + g17(percentile_luminance_) + ",\n";
  }
  j += "  \"worldline\": " + quoted(worldline) + ",\n";
  j += "  \"worldline_sha256\": " + quoted(worldline_sha256) + ",\n";
  j += "  \"scene_sha256\": " + quoted(scene_sha256) + "\n}\n";
  util::write_text_file(sidecar_, j);
  char b[96];
  std::snprintf(b, sizeof b, "display: view %s, exposure EV %.4f (", settings_.view.c_str(), exposure_ev());
  return b + source_ + ") for every frame -> " + util::printable(pattern_) + ", recorded in " +
         util::printable(sidecar_name_);
}

void SequenceDisplay::write(const render::Image& rendered, std::int64_t k) const {
  const render::Image image = as_rec709(rendered);
  const io::DisplayImage d = io::make_display(image, transform_, settings_);
  // The EV also as text with 4 decimals, the label the display line prints, which the
  // video script reads to check that the frames agree.
  char ev[40];
  std::snprintf(ev, sizeof ev, "%.4f", exposure_ev());
  std::vector<std::pair<std::string, std::string>> extra = {{"relray:frame", std::to_string(k)},
                                                            {"relray:display_exposure", ev},
                                                            {"relray:display_exposure_source", source_}};
  for (const render::Attribute& a : rendered.attributes)
    if (a.name == "relray:tau" || a.name == "relray:beta_magnitude") {
      char b[40]; // 9 digits: a label's, not a round trip (the EXR holds the double)
      std::snprintf(b, sizeof b, "%.9g", a.d);
      extra.emplace_back(a.name, b);
    }
  io::write_display(d, file(k), &image, extra);
}

} // namespace relray::cli
