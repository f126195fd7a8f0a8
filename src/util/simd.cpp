#include "relray/util/simd.h"

namespace relray::util {

bool simd_supported(SimdLevel level) {
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
  switch (level) {
  case SimdLevel::kBaseline:
    return true;
  case SimdLevel::kAvx2:
    return __builtin_cpu_supports("avx2");
  case SimdLevel::kAvx512:
    return __builtin_cpu_supports("avx512f");
  }
  return false;
#else
  return level == SimdLevel::kBaseline; // other compilers: the baseline compilation only
#endif
}

SimdLevel simd_best() {
  static const SimdLevel best = simd_supported(SimdLevel::kAvx512) ? SimdLevel::kAvx512
                                : simd_supported(SimdLevel::kAvx2) ? SimdLevel::kAvx2
                                                                   : SimdLevel::kBaseline;
  return best;
}

} // namespace relray::util
