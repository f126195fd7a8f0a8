// The three relativistic effect switches (docs/physics.md section 3; the paper's figures 6, 8).
#pragma once

#include <string>

namespace relray::relativity {

struct Effects {
  bool aberration = true;  // observer rays are inverse-aberrated into the world frame
  bool doppler = true;     // wavelengths are shifted: lambda' = D lambda
  bool searchlight = true; // radiance is scaled by D^-4 (D^-5 per unit wavelength)

  bool any() const { return aberration || doppler || searchlight; }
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
