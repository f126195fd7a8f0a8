// RGB reflectance upsampling: a smooth reflectance spectrum for a linear Rec.709 colour, in
// the style of W. Jakob and J. Hanika, "A Low-Dimensional Function Space for Efficient
// Spectral Upsampling", Computer Graphics Forum 38(2), 2019 (docs/physics.md section 3,
// "RGB reflectances").
//
// Model (their eq. 3-4): rho(lambda) = S(c0 lambda^2 + c1 lambda + c2), lambda in nm, with
// the sigmoid S(x) = 1/2 + x / (2 sqrt(1 + x^2)). S maps every real x into [0, 1], so the
// reflectance is bounded at every wavelength (100 nm and 5000 nm as much as 550 nm), and
// tends to 0 or 1 (the sign of the leading coefficient) as lambda'/D leaves the visible.
//
// The fit: the coefficients for which the reflectance under CIE D65 (data/cie_d65_5nm.csv,
// linear between its rows, clamped beyond 780 nm), observed with the CIE 1931 2-degree
// colour-matching functions (360-830 nm, 1 nm trapezoid), normalised so that rho = 1 has
// Y = 1, has the XYZ of the target colour (spectral/colour.h: rec709_to_xyz). Solved by
// Levenberg-Marquardt on the XYZ residual in a normalised wavelength t = (lambda - 360) / 470,
// by continuation from grey 0.5 (all coefficients 0) to the target, as Jakob and Hanika do.
// Colours with a component 0 or 1 lie on the boundary of what a reflectance can reach
// (white needs rho = 1 everywhere): their coefficients grow without bound, and the fit stops
// where the residual no longer falls. Equal components (greys, including black and white)
// give the flat spectrum exactly: c0 = c1 = 0 and c2 = S^-1(v), +-inf for v = 1 or 0.
//
// The fitted colour is always that of the reflectance under D65 observed by the 1931
// observer; a render with another light or observer sees the same spectrum, as it should.
#pragma once

#include "relray/spectral/spectrum.h"

#include <array>
#include <cstdint>
#include <filesystem>
#include <glm/vec3.hpp>
#include <memory>
#include <vector>

namespace relray::spectral {

struct SigmoidPolynomial {
  double c0 = 0.0, c1 = 0.0, c2 = 0.0; // in nm: x = c0 lambda^2 + c1 lambda + c2
  // The reflectance at lambda (nm): S(x) in [0, 1] for every lambda > 0, computed without
  // cancellation (1 - S(|x|) = 1 / (2 h (h + |x|)), h = hypot(1, x)) and without overflow:
  // where x is not finite (lambda -> inf) the sign of the leading coefficient decides.
  double operator()(double lambda_nm) const;
  // log of the same value, finite where the value underflows (strong Doppler shifts).
  double log_value(double lambda_nm) const;
  // c0 = c1 = 0: the same value at every wavelength.
  bool is_flat() const { return c0 == 0.0 && c1 == 0.0; }
};

// The sigmoid and its inverse (S^-1(y) = (y - 1/2) / sqrt(y (1 - y)), +-inf at 1 and 0).
double sigmoid(double x);
double inverse_sigmoid(double y);

// The exact per-colour fit (for constant materials, at scene load). `linear_rec709` must be
// in [0, 1]^3 (std::invalid_argument otherwise: the scene loader checks the range first).
// Thread-safe; the D65 and CMF tables are loaded once (std::runtime_error if missing).
SigmoidPolynomial fit_rgb_reflectance(glm::dvec3 linear_rec709);

// The same fit with the RGB white (rgb_white_spectrum) as the illuminant: the factor of an
// RGB emitter's or light's spectrum, so that rho x white has the colour rgb at rest.
SigmoidPolynomial fit_rgb_emission(glm::dvec3 linear_rec709);

// The linear Rec.709 colour of a reflectance under D65 as the fit defines it (the round
// trip: fit_rgb_reflectance then reflectance_rec709 gives back the colour to the stated
// error), by the fit's own 1 nm sum.
glm::dvec3 reflectance_rec709(const SigmoidPolynomial& p);

// Coefficients for many colours (textures: a lookup per hit), after Jakob and Hanika
// section 4: for each choice of the largest component m (3 blocks), a grid over
// z = rgb[m] (kResolution values, denser near 0 and 1: z_k = smoothstep(smoothstep(k / (R - 1))))
// and the other two components divided by z (x = rgb[m+1] / z, y = rgb[m+2] / z, uniform in
// [0, 1]). Each cell is fitted by the same Levenberg-Marquardt (continuation along z from
// the middle of each column outward); lookup interpolates the coefficients trilinearly.
// Coefficients are stored in the normalised wavelength t, where they stay moderate.
// The table relray renders with is not fitted at run time: tools/make_rgb_table.cpp runs
// fit() once and writes data/rgb_to_spectrum_rec709_32.bin (data/SOURCES.md), which
// shared() loads (a few ms instead of seconds of fitting). The file stores the fitted
// doubles bit for bit, so the loaded table is the fitted one exactly.
// Immutable and thread-safe once built or loaded.
// Round-trip error of lookup (max over an 11^3 grid of RGB in [0, 1]^3 and over random colours, as
// tests/spectral/rgb_upsampling_test.cpp measures it): stated in docs/physics.md section 3.
class RgbToSpectrumTable {
public:
  static constexpr int kResolution = 32;
  static constexpr const char* kFileName = "rgb_to_spectrum_rec709_32.bin";
  using Column = std::array<std::array<double, 3>, kResolution>; // [z], normalised t

  static RgbToSpectrumTable fit(); // fits every cell from scratch (parallel, ~6 s of CPU)
  // One column (block, y, x) of fit(): its kResolution cells along z (what fit() stores).
  static Column fit_column(int block, int yi, int xi);
  // Reads a table file written by save(); std::runtime_error with one line naming `file`
  // when it cannot be read or is not a valid table (size, magic, version, resolution,
  // wavelength normalisation, finite coefficients).
  static RgbToSpectrumTable load(const std::filesystem::path& file);
  void save(const std::filesystem::path& file) const; // std::runtime_error on failure
  // load(find_data_file(kFileName)) on first use (thread-safe); throws like load() and
  // find_data_file (spectral/data_path.h), again on every call while it fails.
  static const RgbToSpectrumTable& shared();

  SigmoidPolynomial lookup(glm::dvec3 linear_rec709) const; // components clamped to [0, 1]
  // Cell (block, z, y, x) of the grid: coefficients (a, b, c) in the normalised t.
  const std::array<double, 3>& cell(int block, int zi, int yi, int xi) const;

private:
  RgbToSpectrumTable();
  std::array<double, kResolution> z_; // the z grid
  // The z cell search's start: z_start_[b] is how many of z_[1..] are <= b / kZBuckets, so
  // that for z in [b, b + 1) / kZBuckets (b = z kZBuckets, exact: a power of two) a walk
  // up from it finds the cell in a step or two, not a pass over the whole grid per lookup.
  static constexpr int kZBuckets = 256;
  std::array<std::uint8_t, kZBuckets + 1> z_start_{};
  std::vector<std::array<double, 3>> coefficients_; // [block][z][y][x], normalised t
};

// The white of RGB lights and emitters (docs/physics.md section 3, "RGB lights and
// emitters"): a Planck spectrum at 6504 K, D65's correlated colour temperature, times a
// smooth correction confined to the visible (RgbWhiteSpectrum) so that at rest it has D65's
// XYZ exactly (by the fit's 1 nm sum). Not D65 itself: the table is zero outside 300-780 nm,
// so an RGB emitter would turn a saturated cyan at D = 0.7 and black at D <= 0.45, which no
// broadband source does. This white has Planck's tails at every wavelength: a white RGB
// emitter seen at D is close to a 6504 K body seen at D (T/D), and never black.
inline constexpr double kRgbWhiteTemperatureK = 6504.0;
SpectrumPtr rgb_white_spectrum();
// CIE D65 as the reflectance fit uses it (the 5 nm table, linear between rows, zero
// outside 300-780 nm): the illuminant under which an RGB reflectance has its colour.
SpectrumPtr cie_d65_spectrum();

// The spectra of rgb lights and emitters: the chromaticity rgb / max(rgb) upsampled under
// the RGB white (fit_rgb_emission) times the RGB white above, so that at rest it has the
// colour rgb to the fit's error. `rgb` >= 0 with a component > 0 (std::invalid_argument
// otherwise). (A textured emitter's per-hit colour uses the reflectance table, fitted under
// D65, times the white: its residual is stated in docs/physics.md.)
// - rgb_illuminant_spectrum: the shape of a light (its illuminance sets the scale).
// - rgb_radiance_spectrum: a spectral radiance (W sr^-1 m^-3) whose luminance at rest, by
//   the fit's 1 nm sum with K_m = 683 lm/W, is Y = 0.2126 r + 0.7152 g + 0.0722 b in cd/m^2
//   (the renderer's output units), exactly; its chromaticity is rgb's to the fit's error.
//   rgb = (0, 0, 0) is allowed here and gives the zero spectrum.
SpectrumPtr rgb_illuminant_spectrum(glm::dvec3 rgb);
SpectrumPtr rgb_radiance_spectrum(glm::dvec3 rgb);

// scale B(lambda, 6504 K) exp(g(lambda)), g = a0 G(450, 25) + a1 G(550, 40) + a2 G(610, 35)
// with G(mu, sigma) = exp(-(lambda - mu)^2 / (2 sigma^2)) in nm: Gaussians near the lobes of
// the colour-matching functions, so that the correction sits where the eye is sensitive and
// is the smallest that reaches D65's XYZ (|g| < 0.05), and vanishes outside 300-850 nm
// (|g| < 1e-9): the tails are Planck's. a is solved (Newton, 3 x 3) so that the fit's 1 nm sum of the CIE
// 1931 functions gives D65's XYZ; scale gives D65's Y.
class RgbWhiteSpectrum final : public SmoothSpectrum {
public:
  RgbWhiteSpectrum(double scale, std::array<double, 3> a) : scale_(scale), a_(a) {}
  double value(double lambda_m) const override;
  double log_value(double lambda_m) const override;
  std::string describe() const override;
  std::optional<std::vector<double>> breakpoints_m() const override { return std::vector<double>{}; }
  SpectrumPtr scaled(double k) const override;
  // g(lambda) for coefficients a, and its basis functions (the three Gaussians).
  static double correction(double lambda_m, const std::array<double, 3>& a);
  static std::array<double, 3> basis(double lambda_m);
  const std::array<double, 3>& coefficients() const { return a_; }

private:
  double scale_;
  std::array<double, 3> a_;
};

// An upsampled reflectance as a spectrum of the renderer (wavelengths in metres).
class RgbReflectanceSpectrum final : public SmoothSpectrum {
public:
  // `rgb`: the colour it was fitted to, kept for describe().
  RgbReflectanceSpectrum(SigmoidPolynomial p, glm::dvec3 rgb, double scale = 1.0)
      : p_(p), rgb_(rgb), scale_(scale) {}
  double value(double lambda_m) const override { return scale_ * p_(lambda_m * 1e9); }
  double log_value(double lambda_m) const override;
  std::string describe() const override;
  std::optional<std::vector<double>> breakpoints_m() const override { return std::vector<double>{}; }
  SpectrumPtr scaled(double k) const override;
  // A grey input is flat: shading folds it into the light's form.
  std::optional<double> constant_value() const override;
  const SigmoidPolynomial& polynomial() const { return p_; }

private:
  SigmoidPolynomial p_;
  glm::dvec3 rgb_;
  double scale_;
};

} // namespace relray::spectral
