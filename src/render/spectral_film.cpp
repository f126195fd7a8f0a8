#include "relray/render/spectral_film.h"

#include "relray/spectral/constants.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace relray::render {

std::string spectral_channel_name(double nm) {
  // Six decimals, as std::to_string prints them in the layout's reference code, then the
  // decimal point made a comma (a dot separates layers in OpenEXR channel names).
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6f", nm);
  std::string s = buf;
  std::replace(s.begin(), s.end(), '.', ',');
  return "S0." + s + "nm";
}

std::vector<double> trapezoid_weights_nm(const std::vector<double>& l) {
  const size_t n = l.size();
  if (n == 1) return {1.0};
  std::vector<double> w(n, 0.0);
  for (size_t i = 0; i + 1 < n; ++i) {
    const double h = 0.5 * (l[i + 1] - l[i]);
    w[i] += h;
    w[i + 1] += h;
  }
  return w;
}

SpectralFilm::SpectralFilm(int width, int height, std::vector<double> nm,
                           const spectral::ColorMatchingFunctions& cmf, const glm::dmat3& xyz_to_rgb)
    : nm_(std::move(nm)), xyz_to_rgb_(xyz_to_rgb) {
  if (nm_.empty()) throw std::invalid_argument("spectral film: no wavelengths");
  for (size_t i = 0; i < nm_.size(); ++i)
    if (!(nm_[i] > 0.0) || (i > 0 && !(nm_[i] > nm_[i - 1])))
      throw std::invalid_argument("spectral film: wavelengths must be positive and increasing");
  // XYZ = K_m sum_i w_i cmf(l_i) S(l_i), S per nm and w_i in nm: Y in cd/m^2 (physics.md
  // section 4, with the integral over the stored wavelengths by the trapezoid rule).
  const std::vector<double> w = trapezoid_weights_nm(nm_);
  for (size_t i = 0; i < nm_.size(); ++i)
    cmf_weight_.push_back(spectral::kLuminousEfficacy * w[i] * cmf.at_nm(nm_[i]));
  const size_t npix = size_t(width) * size_t(height);
  image_.width = width;
  image_.height = height;
  for (const char* n : {"R", "G", "B", "A"})
    image_.channels.push_back(Channel{n, std::vector<float>(npix, 0.0f)});
  for (double l : nm_)
    image_.channels.push_back(Channel{spectral_channel_name(l), std::vector<float>(npix, 0.0f)});
}

void SpectralFilm::add_sample(std::vector<double>& sum, const std::vector<double>& radiance) const {
  const size_t n = nm_.size();
  bool finite = true;
  for (size_t i = 0; i < n; ++i)
    finite = finite && std::isfinite(radiance[i]);
  if (finite) {
    for (size_t i = 0; i < n; ++i)
      sum[i] += radiance[i];
    return;
  }
  // Beyond double (D^-5 at extreme D outside the visible band) or undefined: counted, never
  // written as inf or NaN (docs/outputs.md, "Numerical trouble"). As the colour film does
  // with a sample's XYZ, the spectrum is scaled as a whole, an infinite value taken as
  // DBL_MAX, so that its largest value is the float maximum and its shape is kept; a NaN
  // value is left out as 0.
  constexpr double dmax = std::numeric_limits<double>::max();
  double peak = 0.0;
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(radiance[i])) ++clamped_;
    if (!std::isnan(radiance[i])) peak = std::max(peak, std::min(std::abs(radiance[i]), dmax));
  }
  const double factor = peak > kFloatMax ? kFloatMax / peak : 1.0;
  for (size_t i = 0; i < n; ++i)
    if (!std::isnan(radiance[i])) sum[i] += std::clamp(radiance[i], -dmax, dmax) * factor;
}

std::uint64_t SpectralFilm::commit(size_t p, const std::vector<double>& sum, std::uint32_t n, float alpha) {
  std::uint64_t clamped = 0;
  const size_t m = nm_.size();
  // The mean per nm; beyond float32 the spectrum is scaled as a whole (its shape, and so
  // its colour, kept; each value counted), as the colour film scales a pixel's colour.
  std::vector<double> mean(m);
  double peak = 0.0;
  for (size_t i = 0; i < m; ++i) {
    // W sr^-1 m^-3 -> W m^-2 sr^-1 nm^-1.
    mean[i] = n > 0 ? sum[i] / double(n) * spectral::kNanometre : 0.0;
    // (A sum of values near DBL_MAX that overflowed: taken at DBL_MAX, as a sample's inf.)
    if (!std::isfinite(mean[i])) {
      mean[i] = std::isnan(mean[i]) ? 0.0 : std::copysign(std::numeric_limits<double>::max(), mean[i]);
      ++clamped;
    }
    peak = std::max(peak, std::abs(mean[i]));
  }
  if (peak > kFloatMax) {
    const double factor = kFloatMax / peak;
    for (double& v : mean)
      v = std::abs(v) == peak ? std::copysign(kFloatMax, v) : std::clamp(v * factor, -kFloatMax, kFloatMax);
    clamped += m;
  }
  glm::dvec3 xyz(0.0);
  for (size_t i = 0; i < m; ++i) {
    const float f = float(mean[i]);
    image_.channels[4 + i].data[p] = f;
    // From the stored float, so that the file's RGB is the integral of the file's spectrum.
    xyz += cmf_weight_[i] * double(f);
  }
  glm::dvec3 rgb = xyz_to_rgb_ * xyz;
  // The integral of float-sized values can pass float32 again: scaled as a whole too.
  const double top = std::max({std::abs(rgb.x), std::abs(rgb.y), std::abs(rgb.z)});
  if (top > kFloatMax) {
    rgb *= kFloatMax / top;
    clamped += 3;
  }
  for (int k = 0; k < 3; ++k)
    image_.channels[size_t(k)].data[p] = float(std::clamp(rgb[k], -kFloatMax, kFloatMax));
  image_.channels[3].data[p] = alpha;
  return clamped;
}

Image SpectralFilm::develop() && {
  Image img = std::move(image_);
  // The layout's attributes (its version, and the unit of emissive values: the layout's
  // "W.m^-2.sr^-1", whose values are per nm of wavelength, as its reference code and
  // pbrt-v4 write them).
  img.attributes.push_back(Attribute::str("spectralLayoutVersion", "1.0"));
  img.attributes.push_back(Attribute::str("emissiveUnits", "W.m^-2.sr^-1"));
  std::string list;
  for (double l : nm_) {
    char b[32];
    std::snprintf(b, sizeof b, "%.17g", l);
    list += (list.empty() ? "" : " ") + std::string(b);
  }
  img.attributes.push_back(Attribute::str(
      "relray:spectral",
      "S0.* channels: observed spectral radiance in W m^-2 sr^-1 nm^-1 at observer-frame wavelengths, the "
      "footprint average over the pixel's samples (no-ray samples black); smooth spectra only (lines have "
      "no density); R, G, B = the output matrix times XYZ = 683 lm/W * sum_i w_i cmf(l_i) S(l_i), trapezoid "
      "weights w_i in nm over the stored wavelengths, from the stored float values; A = coverage"));
  img.attributes.push_back(Attribute::str("relray:spectral_wavelengths_nm", list));
  return img;
}

} // namespace relray::render
