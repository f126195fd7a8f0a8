#include "relray/spectral/line_spectrum.h"

#include <sstream>

namespace relray::spectral {

std::string LineSpectrum::describe() const {
  std::ostringstream s;
  s.precision(8);
  s << "lines";
  for (const SpectralLine& l : lines)
    s << " [" << l.lambda_m * 1e9 << " nm, " << l.weight << "]";
  return s.str();
}

} // namespace relray::spectral
