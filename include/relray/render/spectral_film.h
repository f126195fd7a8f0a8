// The spectral image (docs/outputs.md, "Spectral EXR"): per pixel the observed spectral
// radiance at chosen observer-frame wavelengths, the footprint average over the pixel's
// samples exactly as R, G, B are (film points without a ray are black), laid out as in
// Fichet, Pacanowski and Wilkie, "An OpenEXR Layout for Spectral Images", JCGT 10(3),
// 2021: one channel "S0.<wavelength>nm" per wavelength (unpolarised emission: Stokes
// component 0 only), values in W m^-2 sr^-1 nm^-1, with R, G, B, A beside them. Its
// R, G, B are the CMF integral of the stored (float) spectrum by the trapezoid rule over
// the stored wavelengths, so a reader of the file reproduces them from it.
#pragma once

#include "relray/render/image.h"
#include "relray/spectral/cmf.h"

#include <atomic>
#include <cmath>
#include <cstdint>
#include <glm/mat3x3.hpp>
#include <limits>
#include <string>
#include <vector>

namespace relray::render {

// A double pixel value as float32: beyond +-3.4e38 it is clamped to the float maximum and
// counted; a NaN (which the films should never hand over) is written as 0 and counted, so
// that none reaches a file. Inline: every commit converts each channel (one comparison
// when the value fits).
inline float to_float32(double v, std::uint64_t& clamped) {
  constexpr double fmax = double(std::numeric_limits<float>::max());
  if (!(std::abs(v) <= fmax)) {
    ++clamped;
    if (std::isnan(v)) return 0.0f;
    return v > 0.0 ? std::numeric_limits<float>::max() : -std::numeric_limits<float>::max();
  }
  return float(v);
}

// The layout's channel name of an emissive, unpolarised value at `nm`: "S0." and the
// wavelength printed with six decimals and a decimal comma, then "nm" (as the layout's
// reference code writes it): 550 nm is "S0.550,000000nm".
std::string spectral_channel_name(double wavelength_nm);

// The trapezoid weights (nm) over increasing wavelengths: (l[i+1] - l[i-1]) / 2 inside,
// half an interval at either end; {1} for a single wavelength (then XYZ is the value
// times the CMF, per nm).
std::vector<double> trapezoid_weights_nm(const std::vector<double>& wavelengths_nm);

class SpectralFilm {
public:
  // `wavelengths_nm` increasing, each > 0. `xyz_to_rgb` is the main film's output matrix.
  SpectralFilm(int width, int height, std::vector<double> wavelengths_nm,
               const spectral::ColorMatchingFunctions& cmf, const glm::dmat3& xyz_to_rgb);
  SpectralFilm(const SpectralFilm&) = delete;
  SpectralFilm& operator=(const SpectralFilm&) = delete;

  const std::vector<double>& wavelengths_nm() const { return nm_; }
  size_t size() const { return nm_.size(); }

  // Adds one sample's observed spectral radiance (W sr^-1 m^-3, as render::query_ray gives
  // it) into a pixel's running sum (size() values). A sample with values beyond double is
  // scaled as a whole (inf taken as DBL_MAX) so that its largest value is 3.4e38, and NaN
  // values are left out as 0, each non-finite value counted in clamped().
  void add_sample(std::vector<double>& sum, const std::vector<double>& radiance) const;
  // Writes pixel p: the mean sum / n (0 for n = 0) per nm, its RGB and the coverage. A
  // spectrum, or its RGB, beyond float32 is scaled as a whole to fit (its shape and colour
  // kept). Returns the values written other than as computed here.
  std::uint64_t commit(size_t p, const std::vector<double>& sum, std::uint32_t n, float alpha);

  // The image, channels R, G, B, A, then one per wavelength in increasing order, with the
  // layout's attributes (spectralLayoutVersion, emissiveUnits) and relray's statement of
  // units and quadrature. The film is spent afterwards.
  Image develop() &&;
  // Non-finite sample values (clamped or left out), over all add_sample calls.
  std::uint64_t clamped() const { return clamped_.load(); }

private:
  static constexpr double kFloatMax = double(std::numeric_limits<float>::max());
  std::vector<double> nm_;
  std::vector<glm::dvec3> cmf_weight_; // 683 lm/W * trapezoid weight * cmf(nm)
  glm::dmat3 xyz_to_rgb_;
  Image image_;
  mutable std::atomic<std::uint64_t> clamped_{0};
};

} // namespace relray::render
