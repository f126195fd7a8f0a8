// The code under test's CIE table and quadratures, loaded once per test binary. (The
// independent oracles live in spectral_oracle.h; these are the objects being tested.)
#pragma once

#include "relray/relativity/effects.h"
#include "relray/spectral/cmf.h"
#include "relray/spectral/quadrature.h"

namespace relray_test::spectral {

inline const relray::spectral::ColorMatchingFunctions& cmf() {
  static const relray::spectral::ColorMatchingFunctions c =
      relray::spectral::ColorMatchingFunctions::load(RELRAY_SOURCE_DIR "/data/cie1931_2deg_xyz_1nm.csv");
  return c;
}

inline const relray::spectral::SpectralQuadrature& q128() {
  static const relray::spectral::SpectralQuadrature q(cmf(), 128);
  return q;
}

// Effect switches by name: fx(doppler, searchlight[, aberration]).
inline relray::relativity::Effects fx(bool dop, bool search, bool aberr = true) {
  relray::relativity::Effects e;
  e.aberration = aberr;
  e.doppler = dop;
  e.searchlight = search;
  return e;
}

} // namespace relray_test::spectral
