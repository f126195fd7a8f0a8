// Display images through OpenColorIO: scene-linear Rec.709 -> exposure -> a view of the
// sRGB display of data/config.ocio -> 8-bit PNG, JPEG or TIFF. The EXR stays scene-linear;
// this only makes pictures from it. See docs/display.md.
#pragma once

#include "relray/io/exr.h"
#include "relray/render/image.h"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace relray::io {

inline constexpr double kDefaultAutoPercentile = 99.0;

// One view of the sRGB display of an OCIO config, ready to apply on the CPU.
class DisplayTransform {
public:
  // relray's own config, data/config.ocio, found like the CIE tables (RELRAY_DATA_DIR, the
  // install prefix, the source tree). The OCIO environment variable is not consulted.
  explicit DisplayTransform(const std::string& view);
  // Throws IoError naming the config file; an unknown view lists the views there are.
  DisplayTransform(const std::filesystem::path& config, const std::string& view);
  ~DisplayTransform();
  DisplayTransform(DisplayTransform&&) noexcept;
  DisplayTransform& operator=(DisplayTransform&&) noexcept;

  const std::string& view() const;
  const std::filesystem::path& config() const;
  // The lowest scene-linear grey value the view shows as display 1 (its white point):
  // 1 for the standard and raw views, 0.18 * 2^6.5 for the filmic view.
  double white() const;
  // Interleaved RGB, scene-linear Rec.709 in, display-encoded out (in place).
  void apply(float* rgb, std::size_t pixels) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The views of the sRGB display in relray's config, in the config's order.
std::vector<std::string> display_views();

// Luminance Y of scene-linear Rec.709 (the Y row of relray's Rec.709 -> XYZ matrix).
double luminance(double r, double g, double b);

// The P-th percentile (0 < P <= 100) of the luminance of the finite pixels of R, G, B,
// nearest-rank: the value at rank ceil(P/100 * N) of the N values sorted ascending.
// Returns 0 for an image with no finite pixel.
double luminance_percentile(const render::Image& image, double percentile);

// The exposure in stops that takes luminance `y` to the scene-linear value `target`:
// log2(target / y). Returns 0 when y is not > 0 (a black image has nothing to expose).
double auto_exposure_ev(double y, double target);

struct DisplaySettings {
  std::string view = "standard";
  // None: automatic, EV = log2(1 / Y_P) with Y_P the `percentile` of luminance (so Y_P becomes
  // scene-linear 1, display white in the standard view), rounded to 1e-4 stops.
  std::optional<double> exposure_ev;
  double percentile = kDefaultAutoPercentile;
};

struct DisplayStats {
  std::string view;
  double exposure_ev = 0.0;
  bool automatic = false;
  double percentile = 0.0, percentile_luminance = 0.0; // automatic exposure only
  double white = 1.0;                                  // the view's white point
  std::size_t pixels = 0;
  std::size_t out_of_gamut = 0; // some component < 0 (before the view)
  std::size_t clipped = 0;      // some component * 2^EV > white (display > 1 without the view's clip)
  std::size_t nonfinite = 0;    // some component NaN or infinite (shown black)
  // One line, e.g. "display: view standard, exposure EV -15.5760 (auto: Y at percentile 99 =
  // 4.885e+04 -> 1; reuse with --exposure -15.5760), 12092 of 230400 pixels
  // out of gamut (negative component), 4358 clipped (> 1 after the view) -> out.png".
  std::string summary(const std::filesystem::path& output) const;
};

struct DisplayImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb; // interleaved, 8-bit display code values
  DisplayStats stats;
};

// Exposure (multiply by 2^EV), the view, and rounding to 8 bits. Needs channels R, G, B;
// throws IoError naming `source` when they are missing.
DisplayImage make_display(const render::Image& image, const DisplayTransform& view,
                          const DisplaySettings& settings, const std::string& source = "image");

// Fails early, before a render: the name must end in .png, .jpg, .jpeg, .tif or .tiff (any
// case) and its folder must be writable. Throws IoError naming the file.
void check_display_name(const std::filesystem::path& path);

// Writes 8-bit sRGB through OpenImageIO, atomically (temporary file, then rename), with the
// view and exposure and the source's relray:version, relray:scene_file and
// relray:scene_sha256 as metadata (PNG keeps them; TIFF and JPEG writers may drop them).
// `extra`: further text attributes (a sequence's frame number, beta and how its exposure
// was chosen).
void write_display(const DisplayImage& image, const std::filesystem::path& path,
                   const render::Image* source = nullptr,
                   const std::vector<std::pair<std::string, std::string>>& extra = {});

} // namespace relray::io
