// The per-hit reflectance kernel (spectral/reflected_kernel.h) against direct quadrature of
// rho(lambda) L(lambda) over the same nodes (observed_xyz, what --spectral exact and the
// kernel's fallback compute): for upsampled RGB colours drawn at random from the whole
// cube, the saturated corners and the greys (black and white included), steep sigmoids
// beyond the table's (both sides of S at one hit, S down to 1e-17), Doppler factors
// drawn log-uniformly over each prepared range and its ends, and every Doppler/searchlight
// setting, the actual relative error per component is within the kernel's stated bound,
// and the bound within 1e-5; a tabulated light (kinks in ln D) is refused.
#include "relray/spectral/observed.h"
#include "relray/spectral/reflected_kernel.h"
#include "relray/spectral/rgb_upsampling.h"
#include "relray/spectral/tabulated.h"
#include "support/spectral_fixtures.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <gtest/gtest.h>
#include <memory>
#include <random>
#include <span>
#include <string>
#include <vector>

namespace {

using namespace relray::spectral;
using relray::relativity::Effects;
using relray_test::spectral::cmf;
using relray_test::spectral::fx;

// rho(lambda) times a light, as the sensor's direct path forms it.
class Reflected final : public SmoothSpectrum {
public:
  Reflected(const SigmoidPolynomial& rho, const SpectrumPtr& lit) : rho_(rho), lit_(lit) {}
  double value(double lambda_m) const override { return rho_(lambda_m * 1e9) * lit_->value(lambda_m); }
  std::string describe() const override { return "rho x light"; }

private:
  SigmoidPolynomial rho_;
  SpectrumPtr lit_;
};

std::vector<SigmoidPolynomial> colours() {
  const RgbToSpectrumTable& table = RgbToSpectrumTable::shared();
  std::vector<SigmoidPolynomial> out;
  for (const glm::dvec3 c :
       {glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1), glm::dvec3(1, 1, 0),
        glm::dvec3(0, 1, 1), glm::dvec3(1, 0, 1), glm::dvec3(0.02, 0.9, 0.01), glm::dvec3(0, 0, 0),
        glm::dvec3(1, 1, 1), glm::dvec3(0.5, 0.5, 0.5)})
    out.push_back(table.lookup(c));
  std::mt19937_64 rng(26);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 40; ++i)
    out.push_back(table.lookup({u(rng), u(rng), u(rng)}));
  // Steep sigmoids beyond the table's: a step up or down at 550 nm (|x| up to 1e5, S down
  // to ~1e-11 on the small side, which the kernel must not lose to cancellation), a
  // parabola whose sign flips twice within the nodes, one with |x| ~ 1e8 (S ~ 1e-17: the
  // sign select and t = 1 / (2 h (h + a)) at every node, both sides in one hit), and x =
  // +0 and -0 (S = 1/2).
  for (const SigmoidPolynomial& p :
       {SigmoidPolynomial{0.0, 100.0, -55000.0}, SigmoidPolynomial{0.0, -100.0, 55000.0},
        SigmoidPolynomial{-0.01, 11.0, -3000.0}, SigmoidPolynomial{1e3, 0.0, -3e8},
        SigmoidPolynomial{-1e3, 0.0, 3e8}, SigmoidPolynomial{0.0, 0.0, 0.0},
        SigmoidPolynomial{0.0, 0.0, -0.0}})
    out.push_back(p);
  return out;
}

struct Range {
  double lo, hi;
};

// The largest |kernel / direct - 1| per component over the colours and Doppler factors.
double worst_error(const ReflectedKernel& k, const SpectrumPtr& light, const SpectralQuadrature& q,
                   const Effects& e, Range r, const std::vector<SigmoidPolynomial>& rhos) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(std::log(r.lo), std::log(r.hi));
  std::vector<double> ds{r.lo, r.hi};
  for (int i = 0; i < 30; ++i)
    ds.push_back(std::min(r.hi, std::max(r.lo, std::exp(u(rng)))));
  double worst = 0.0;
  for (double D : ds) {
    EXPECT_TRUE(k.covers(D));
    for (const SigmoidPolynomial& rho : rhos) {
      const glm::dvec3 got = k.xyz(rho, D);
      const glm::dvec3 want = observed_xyz(Reflected(rho, light), D, e, q);
      for (int c = 0; c < 3; ++c) {
        if (want[c] == 0.0) {
          EXPECT_EQ(got[c], 0.0) << "D = " << D;
          continue;
        }
        worst = std::max(worst, std::abs(got[c] / want[c] - 1.0));
      }
    }
  }
  return worst;
}

TEST(ReflectedKernel, WithinItsBoundAgainstDirectQuadrature) {
  const SpectralQuadrature q96(cmf(), 96), q385(cmf(), 385);
  const std::vector<SigmoidPolynomial> rhos = colours();
  struct Light {
    std::string name;
    SpectrumPtr s;
  };
  const std::vector<Light> lights{{"Planck 5800 K", std::make_shared<PlanckSpectrum>(5800.0, 3e-3)},
                                  {"Planck 2500 K", std::make_shared<PlanckSpectrum>(2500.0, 1.0)},
                                  {"Planck 30000 K", std::make_shared<PlanckSpectrum>(30000.0, 1.0)},
                                  {"RGB white", rgb_white_spectrum()}};
  // The Duck's view (beta 0.8), a moderate sphere, a strong one (which may be refused: then
  // the render stays on direct quadrature), at rest.
  const std::vector<Range> ranges{{0.855, 2.48}, {0.5, 2.0}, {1e-3, 1e3}, {1.0, 1.0}};
  for (const SpectralQuadrature* q : {&q96, &q385})
    for (const Light& l : lights)
      for (const Effects& e : {fx(true, true), fx(true, false), fx(false, true)})
        for (const Range& r : ranges) {
          const auto k = ReflectedKernel::build(l.s, *q, e, r.lo, r.hi, 1e12);
          const std::string what = l.name + ", " + std::to_string(q->size()) + " nodes, D in [" +
                                   std::to_string(r.lo) + ", " + std::to_string(r.hi) + "], doppler " +
                                   std::to_string(e.doppler) + " searchlight " +
                                   std::to_string(e.searchlight);
          // Moderate ranges at the default node count must be tabulated (finer quadratures
          // of a cold light at D = 2.48 may exceed the table cap: then direct quadrature).
          if (r.hi <= 2.5 && q->size() == 96) {
            ASSERT_TRUE(k) << what;
          }
          if (!k) continue;
          EXPECT_LE(k->error_bound(), 1e-5) << what;
          const double err = worst_error(*k, l.s, *q, e, r, rhos);
          EXPECT_LE(err, k->error_bound()) << what;
          std::printf("%s: %d rows, worst error %.3g, bound %.3g\n", what.c_str(), k->rows(), err,
                      k->error_bound());
          EXPECT_FALSE(k->covers(r.lo * 0.99)) << what;
          EXPECT_FALSE(k->covers(r.hi * 1.01)) << what;
        }
}

TEST(ReflectedKernel, RefusesTabulatedLightsAndTooSmallBudgets) {
  const SpectralQuadrature q(cmf(), 96);
  const auto table =
      std::make_shared<TabulatedSpectrum>(std::vector<double>{400e-9, 500e-9, 600e-9, 700e-9},
                                          std::vector<double>{1.0, 2.0, 1.5, 1.0}, Extrapolation::Clamp, "t");
  EXPECT_FALSE(ReflectedKernel::build(table, q, fx(true, true), 0.8, 1.25, 1e12));
  const SpectrumPtr planck = std::make_shared<PlanckSpectrum>(5800.0, 1.0);
  EXPECT_FALSE(ReflectedKernel::build(planck, q, fx(true, true), 0.8, 1.25, 100.0));
  EXPECT_TRUE(ReflectedKernel::build(planck, q, fx(true, true), 0.8, 1.25, 1e12));
}

// The batch form (what Integrator::Li calls) gives xyz's bits for every hit it covers, in
// runs longer and shorter than its internal one, and NaN for D outside the table.
TEST(ReflectedKernel, BatchFormHasTheSingleFormsBits) {
  const SpectralQuadrature q(cmf(), 96);
  const SpectrumPtr planck = std::make_shared<PlanckSpectrum>(5800.0, 3e-3);
  const std::vector<SigmoidPolynomial> rhos = colours();
  for (const Effects& e : {fx(true, true), fx(false, true)})
    for (const Range r : {Range{0.855, 2.48}, Range{1.0, 1.0}}) {
      const auto k = ReflectedKernel::build(planck, q, e, r.lo, r.hi, 1e12);
      ASSERT_TRUE(k);
      std::mt19937_64 rng(5);
      std::uniform_real_distribution<double> u(std::log(r.lo) - 0.05, std::log(r.hi) + 0.05);
      std::vector<SigmoidPolynomial> rho;
      std::vector<double> D;
      for (int i = 0; i < 300; ++i) {
        rho.push_back(rhos[std::size_t(i) % rhos.size()]);
        D.push_back(i % 7 == 0 ? r.lo : i % 11 == 0 ? r.hi : std::exp(u(rng)));
      }
      D[3] = std::nan("");
      D[4] = 0.0;
      for (const std::size_t n :
           {std::size_t(1), std::size_t(63), std::size_t(64), std::size_t(65), D.size()}) {
        std::vector<glm::dvec3> out(n);
        k->xyz(std::span(rho.data(), n), std::span<const double>(D.data(), n), out);
        for (std::size_t i = 0; i < n; ++i) {
          if (!k->covers(D[i])) {
            EXPECT_TRUE(std::isnan(out[i].x) && std::isnan(out[i].y) && std::isnan(out[i].z)) << i;
            continue;
          }
          const glm::dvec3 want = k->xyz(rho[i], D[i]);
          for (int c = 0; c < 3; ++c)
            EXPECT_EQ(std::bit_cast<std::uint64_t>(out[i][c]), std::bit_cast<std::uint64_t>(want[c]))
                << "hit " << i << " of " << n << ", D = " << D[i];
        }
      }
    }
}

} // namespace
