// Embree wants flush-to-zero and denormals-are-zero set on every thread that traces
// (Embree 3 documentation, "Performance recommendations"). This guard sets both for a
// scope and restores the caller's MXCSR afterwards. SceneGeometry puts it around each
// rtcIntersect1 / rtcOccluded1 call only, so that everything else, shading and the
// spectral sums in particular, keeps IEEE subnormals and gives the library's values
// (at eta ~ 700 intermediate values pass through the subnormal range).
#pragma once

#include <xmmintrin.h>

namespace relray::geometry {

class ScopedTraceFpMode {
public:
  ScopedTraceFpMode() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | 0x8040u); } // FTZ (bit 15) | DAZ (bit 6)
  ~ScopedTraceFpMode() { _mm_setcsr(saved_); }
  ScopedTraceFpMode(const ScopedTraceFpMode&) = delete;
  ScopedTraceFpMode& operator=(const ScopedTraceFpMode&) = delete;

private:
  unsigned saved_;
};

} // namespace relray::geometry
