// The Planck table's batch observation (planck_table_batch.cpp): every SIMD level this CPU
// runs gives the baseline compilation's bits (a digest over ~10^5 lights x Doppler factors,
// special values included), a batch gives each sample's xyz(D) bits, its results agree
// with the scalar logarithmic path (glibc's exp and log) to the stated rounding, and no
// NaN comes out but for a NaN Doppler factor. (The bound against direct quadrature is
// planck_table_test.cpp's, whose xyz goes through the batch.)
#include "relray/spectral/observation.h"
#include "relray/spectral/planck_table.h"
#include "relray/util/simd.h"
#include "support/spectral_fixtures.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <gtest/gtest.h>
#include <limits>
#include <random>
#include <vector>

namespace {

using namespace relray::spectral;
using relray::util::SimdLevel;
namespace f = relray_test::spectral;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Doppler factors: log-uniform over double's range, ordinary ones, and the special values.
std::vector<double> doppler_factors() {
  std::vector<double> d;
  std::mt19937_64 rng(7);
  for (int i = 0; i < 800; ++i)
    d.push_back(std::exp(std::uniform_real_distribution<double>(-745.0, 709.0)(rng)));
  for (int i = 0; i < 800; ++i)
    d.push_back(std::exp(std::uniform_real_distribution<double>(-3.0, 3.0)(rng)));
  for (double v : {1.0, std::nextafter(1.0, 0.0), std::nextafter(1.0, 2.0), 0.0, -0.0, -1.0, kInf, -kInf,
                   std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::denorm_min(),
                   std::numeric_limits<double>::min(), std::numeric_limits<double>::max(), 1e-300, 1e300})
    d.push_back(v);
  return d;
}

struct Case {
  const PlanckTable* table;
  PlanckTable::Light light;
};

// Lights from 1 K to 1e9 K (cold ones at the scale of 1000 lux, ~e^690), every power of D
// the switches give (0 full, 5 Doppler only, -4 searchlight only), with and without the
// Doppler switch, on the whole table and on a part (whose far side is computed directly).
std::vector<Case> cases(const PlanckTable& whole, const PlanckTable& part) {
  std::vector<Case> c;
  for (const PlanckTable* t : {&whole, &part})
    for (double T : {1.0, 25.0, 2800.0, 6500.0, 1e6, 1e9})
      for (double log_s : {0.0, std::log(3.7e-4), T < 30.0 ? 690.0 : -20.0})
        for (int power : {0, 5, -4})
          for (bool doppler : {true, false}) {
            PlanckTable::Light l;
            l.log_s = log_s;
            l.log_t = std::log(T);
            l.inv_t = 1.0 / T;
            l.doppler = doppler;
            l.power = power;
            c.push_back({t, l});
          }
  return c;
}

std::uint64_t digest(std::uint64_t h, const std::vector<glm::dvec3>& v) {
  for (const glm::dvec3& x : v)
    for (int c = 0; c < 3; ++c)
      h = (h ^ std::bit_cast<std::uint64_t>(x[c])) * 0x100000001b3ull; // FNV-1a-like
  return h;
}

TEST(PlanckTableBatch, EverySimdLevelGivesTheBaselineBits) {
  const SpectralQuadrature& q = f::q128();
  const PlanckTable part(q, std::log(5800.0) - 0.9, std::log(5800.0) + 0.9);
  const std::vector<double> d = doppler_factors();
  const std::vector<Case> cs = cases(q.planck_table(), part);
  std::vector<glm::dvec3> base(d.size()), other(d.size());
  int levels = 0;
  for (SimdLevel level : {SimdLevel::kAvx2, SimdLevel::kAvx512}) {
    if (!relray::util::simd_supported(level)) continue;
    ++levels;
    std::uint64_t hb = 1469598103934665603ull, ho = hb;
    for (const Case& c : cs) {
      c.table->observed_xyz(c.light, d, base, SimdLevel::kBaseline);
      c.table->observed_xyz(c.light, d, other, level);
      hb = digest(hb, base);
      ho = digest(ho, other);
      for (size_t i = 0; i < d.size(); ++i)
        for (int k = 0; k < 3; ++k)
          ASSERT_EQ(std::bit_cast<std::uint64_t>(base[i][k]), std::bit_cast<std::uint64_t>(other[i][k]))
              << "level " << int(level) << " D " << d[i] << " T " << std::exp(c.light.log_t);
    }
    EXPECT_EQ(hb, ho);
    std::printf("level %d: digest %016llx over %zu observations (baseline %016llx)\n", int(level),
                (unsigned long long)ho, cs.size() * d.size(), (unsigned long long)hb);
  }
  if (levels == 0) GTEST_SKIP() << "this CPU or build runs only the baseline compilation (clang builds: util/simd.cpp)";
}

// A batch of any length, split anywhere, gives each sample's own bits (the render's batch
// and a single ray's observe agree), and the observation's xyz(D) is the batch's.
TEST(PlanckTableBatch, ABatchGivesEachSamplesOwnBits) {
  const SpectralQuadrature& q = f::q128();
  const std::vector<double> d = doppler_factors();
  for (const relray::relativity::Effects& fx : {f::fx(true, true), f::fx(true, false), f::fx(false, true)}) {
    const auto s = std::make_shared<PlanckSpectrum>(4000.0, 2.5);
    const auto obs = make_observation(s, q, fx, true);
    ASSERT_EQ(obs->method(), "planck table F(T/D)");
    std::vector<glm::dvec3> all(d.size());
    obs->xyz_batch(d, all);
    for (size_t i = 0; i < d.size(); i += 37) {
      const glm::dvec3 one = obs->xyz(d[i]);
      for (int k = 0; k < 3; ++k)
        ASSERT_EQ(std::bit_cast<std::uint64_t>(one[k]), std::bit_cast<std::uint64_t>(all[i][k])) << d[i];
    }
  }
}

// Against the scalar logarithmic path with glibc's exp and log (observed_log_xyz, the path
// every sample took before the batch): within the batch's stated rounding wherever the
// result is an ordinary number; the same zeros, infinities and NaNs elsewhere (a NaN only
// for D outside (0, inf), such as NaN, where the scalar path gives NaN too: none comes from
// a ray's Doppler factor).
TEST(PlanckTableBatch, AgreesWithTheScalarPathToItsStatedRounding) {
  const SpectralQuadrature& q = f::q128();
  const PlanckTable part(q, std::log(5800.0) - 0.9, std::log(5800.0) + 0.9);
  const std::vector<double> d = doppler_factors();
  double worst = 0.0;
  for (const Case& c : cases(q.planck_table(), part)) {
    std::vector<glm::dvec3> out(d.size());
    c.table->observed_xyz(c.light, d, out);
    // The rounding of exp(V) for |V| up to ~1.5e3 (ln s ~ 690 against the Wien tail) is a
    // few ulps of |V| on either path, plus the batch's own.
    const double allowed = c.table->batch_rounding_bound(c.light.power) + 16.0 * 1.5e3 * 2.2e-16;
    for (size_t i = 0; i < d.size(); ++i) {
      const double D = d[i];
      const glm::dvec3 l = c.table->observed_log_xyz(c.light, D, D == 1.0 ? 0.0 : std::log(D));
      for (int k = 0; k < 3; ++k) {
        const double ref = std::exp(l[k]), v = out[i][k];
        if (std::isnan(v)) {
          EXPECT_TRUE(!(D > 0.0 && D < kInf)) << "NaN at D " << D;
          EXPECT_TRUE(std::isnan(ref));
          continue;
        }
        ASSERT_FALSE(std::isnan(ref)) << D;
        if (ref >= 1e-300 && ref <= 1e300) {
          const double e = std::abs(v / ref - 1.0);
          worst = std::max(worst, e);
          ASSERT_LE(e, allowed) << "D " << D << " T " << std::exp(c.light.log_t) << " p " << c.light.power;
        } else if (ref == 0.0 || ref == kInf) {
          // Beyond double either way: the batch may round an exponent at the edge the other
          // way, never to an ordinary number.
          EXPECT_TRUE(v <= 1e-290 || v >= 1e290) << "D " << D << " ref " << ref << " batch " << v;
        }
      }
    }
  }
  std::printf("batch against the scalar path: worst relative gap %.3g\n", worst);
}

// The slope bound in batch_rounding_bound is one stated value (10) for every whole table on
// the node ladder and for every part, so that a sequence job's Planck terms state the whole
// table's error bound (frames equal however a sequence is split): the measured slopes are
// below it, else max_slope() would state them.
TEST(PlanckTableBatch, TheSlopeBoundIsOneValueForEveryTableAndPart) {
  for (int nodes : {16, 31, 61, 96, 121, 128, 191, 241, 381, 761, 1521}) {
    const SpectralQuadrature q(f::cmf(), nodes);
    EXPECT_EQ(q.planck_table().max_slope(), 10.0) << nodes;
    for (double T : {2.0, 300.0, 5800.0, 1e5, 1e9}) {
      const PlanckTable part(q, std::log(T) - 0.5, std::log(T) + 0.3);
      EXPECT_EQ(part.max_slope(), 10.0) << nodes << " nodes, part at " << T << " K";
      EXPECT_EQ(part.batch_rounding_bound(5), q.planck_table().batch_rounding_bound(5));
    }
  }
}

} // namespace
