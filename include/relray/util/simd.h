// The SIMD instruction sets a batch loop is compiled for (x86-64's baseline SSE2, AVX2,
// AVX-512F), and the best one this CPU runs. A loop compiled for each of them from one
// source, of plain IEEE operations without FMA (CMakeLists.txt's -ffp-contract=off), gives
// the same bits in each; tests run every level the CPU supports and compare
// (tests/spectral/planck_table_batch_test.cpp).
#pragma once

namespace relray::util {

enum class SimdLevel { kBaseline = 0, kAvx2 = 1, kAvx512 = 2 };

// Whether this CPU (and build) can run code compiled for `level`.
bool simd_supported(SimdLevel level);
// The highest supported level (computed once).
SimdLevel simd_best();

} // namespace relray::util
