// Line spectra: sum_i a_i delta(lambda - lambda_i) (the paper's eq. 9-13).
#pragma once

#include <string>
#include <vector>

namespace relray::spectral {

struct SpectralLine {
  double lambda_m; // world-frame wavelength, metres
  double weight;   // a_i: integrated radiance (W sr^-1 m^-2), or a reflectance factor
};

struct LineSpectrum {
  std::vector<SpectralLine> lines;
  std::string describe() const;
};

} // namespace relray::spectral
