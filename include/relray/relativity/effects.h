// The three relativistic effect switches (docs/physics.md section 3; the paper's figures 6, 8).
#pragma once

#include <string>

namespace relray::relativity {

struct Effects {
  bool aberration = true;  // observer rays are inverse-aberrated into the world frame
  bool doppler = true;     // wavelengths are shifted: lambda' = D lambda
  bool searchlight = true; // radiance is scaled by D^-4 (D^-5 per unit wavelength)

  bool any() const { return aberration || doppler || searchlight; }
  // The exponent p of the factor D^p the switches put on an observed spectral radiance per
  // unit wavelength, L'(lambda') = D^p L(lambda' / D) (docs/physics.md section 3): -5 with
  // the searchlight and Doppler (the D^-4 of the searchlight and the D^-1 of
  // d lambda' = D d lambda), -4 with the searchlight alone, 0 without it. A spectrum that
  // scales as L(lambda / D) = D^q L(lambda) (a line's delta function q = 1, Planck's
  // B(lambda / D, T) = D^5 B(lambda, T / D) q = 5, Rayleigh-Jeans q = 4) is observed as
  // D^(p + q) times its unshifted form when Doppler shifts it: the one rule every
  // observation method takes its power of D from.
  int radiance_exponent() const { return searchlight ? (doppler ? -5 : -4) : 0; }
  // "aberration,doppler,searchlight" style list of the switches that are on ("none").
  std::string to_string() const {
    std::string s;
    auto add = [&](bool on, const char* name) {
      if (!on) return;
      if (!s.empty()) s += ",";
      s += name;
    };
    add(aberration, "aberration");
    add(doppler, "doppler");
    add(searchlight, "searchlight");
    return s.empty() ? "none" : s;
  }
};

} // namespace relray::relativity
