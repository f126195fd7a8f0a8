// A spectrum kind that exists only in this test (a Lorentzian profile) goes through the
// generic SmoothSpectrum machinery: direct quadrature via sample(), the default scaled()
// and no closed form. Its observed XYZ must be the independent integral
// K_m * integral cmf(l') D^p L(l' / D) dl' (docs/physics.md section 3, the paper's eq. 7),
// computed here by a plain fine trapezoid over the test's own CIE table reader.
//
// The other tests pin the vector evaluation to the scalar one: sample() gives value()
// bit for bit for every kind, and direct quadrature is the same sum in the same order
// as evaluating value() node by node (so images do not change).
#include "relray/spectral/observation.h"
#include "relray/spectral/observed.h"
#include "relray/spectral/spectrum.h"
#include "support/spectral_fixtures.h"
#include "support/spectral_oracle.h"

#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace {

namespace o = relray_test::spectral;
using namespace relray::spectral;
using relray::relativity::Effects;

// peak / (1 + ((lambda - mu) / gamma)^2), W sr^-1 m^-3, defined for every lambda.
class LorentzSpectrum final : public SmoothSpectrum {
public:
  LorentzSpectrum(double mu_m, double gamma_m, double peak) : mu_(mu_m), gamma_(gamma_m), peak_(peak) {}
  double value(double l) const override {
    const double u = (l - mu_) / gamma_;
    return peak_ / (1.0 + u * u);
  }
  std::string describe() const override { return "lorentz (test)"; }

private:
  double mu_, gamma_, peak_;
};

const double kMu = 560e-9, kGamma = 30e-9, kPeak = 2e3;

long double lorentz(long double l) {
  const long double u = (l - kMu) / kGamma;
  return kPeak / (1.0L + u * u);
}

// 683 * integral cmf(l) f(l) dl over the CIE table's range by the trapezoid rule with
// `sub` steps per 1 nm, the CMF interpolated linearly between its samples.
glm::dvec3 trapezoid_xyz(long double (*f)(long double, long double, int), long double D, int p,
                         int sub = 40) {
  const o::CieTable& t = o::CieTable::get();
  const long double first = t.rows().front().nm, last = t.rows().back().nm;
  const long double h = 1.0L / sub;
  const long n = std::lround((last - first) * sub);
  long double s[3] = {0.0L, 0.0L, 0.0L};
  for (long i = 0; i <= n; ++i) {
    const long double nm = first + h * static_cast<long double>(i);
    const long double w = (i == 0 || i == n) ? 0.5L : 1.0L;
    const auto c = t.at_nm(nm);
    const long double v = w * f(nm * 1e-9L, D, p);
    for (int k = 0; k < 3; ++k)
      s[k] += v * c[size_t(k)];
  }
  return glm::dvec3(double(s[0]), double(s[1]), double(s[2])) * double(o::kKm * h * 1e-9L);
}

// D^p L(l / D) (Doppler on) and D^p L(l) (Doppler off, passed as D < 0).
long double shifted(long double l, long double D, int p) {
  return D > 0 ? std::pow(D, static_cast<long double>(p)) * lorentz(l / D)
               : std::pow(-D, static_cast<long double>(p)) * lorentz(l);
}

TEST(ToySpectrumKind, DirectQuadratureOfAToyKindIsTheIndependentIntegral) {
  const auto toy = std::make_shared<LorentzSpectrum>(kMu, kGamma, kPeak);
  const SpectralQuadrature q(o::cmf(), 1024);
  struct Switch {
    bool dop, sea;
    int p; // the power of D on L'
  };
  for (const Switch s : {Switch{true, true, -5}, Switch{true, false, 0}, Switch{false, true, -4}}) {
    const Effects fx = o::fx(s.dop, s.sea);
    // No closed form: method "auto" falls back to direct quadrature, the same sum.
    const auto obs = make_observation(toy, q, fx, true);
    EXPECT_EQ(obs->method(), "direct quadrature");
    for (double D : {0.62, 1.0, 1.45}) {
      const glm::dvec3 got = observed_xyz(*toy, D, fx, q);
      EXPECT_EQ(obs->xyz(D), got);
      const glm::dvec3 want = trapezoid_xyz(shifted, s.dop ? D : -D, s.p);
      for (int k = 0; k < 3; ++k)
        // Node spacing 0.46 nm against a half width of 30 D nm: the interpolant's error
        // O(h^2 L'') measured <= 1.2e-5 (Z at D = 0.62); the trapezoid's is far smaller.
        EXPECT_NEAR(got[k] / want[k], 1.0, 5e-5) << "D " << D << " fx " << fx.to_string() << " k " << k;
    }
  }
}

TEST(ToySpectrumKind, DefaultScaledWrapsTheSpectrum) {
  const auto toy = std::make_shared<LorentzSpectrum>(kMu, kGamma, kPeak);
  const SpectrumPtr three = toy->scaled(3.0);
  EXPECT_EQ(three->describe(), "3 * (lorentz (test))");
  EXPECT_FALSE(three->constant_value().has_value());
  for (double l : {1e-9, 400e-9, 560e-9, 7e-7, 1e-3})
    EXPECT_EQ(three->value(l), 3.0 * toy->value(l)) << l;
  const SpectralQuadrature q(o::cmf(), 128);
  const Effects fx = o::fx(true, true);
  for (double D : {0.5, 2.0}) {
    const glm::dvec3 a = observed_xyz(*three, D, fx, q), b = observed_xyz(*toy, D, fx, q);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(a[k] / (3.0 * b[k]), 1.0, 1e-13) << D; // rounding of a 128-term sum
  }
  // Scaling a scaled spectrum multiplies the factors.
  EXPECT_EQ(three->scaled(0.5)->value(580e-9), 1.5 * toy->value(580e-9));
  // The default needs shared ownership to refer to the spectrum.
  const LorentzSpectrum on_stack(kMu, kGamma, kPeak);
  EXPECT_THROW(on_stack.scaled(2.0), std::logic_error);
}

// A kind that brings its own closed form is selected through the virtual, not by type.
class TaggedObservation final : public Observation {
public:
  glm::dvec3 xyz(double D) const override { return glm::dvec3(D); }
  std::string method() const override { return "toy closed form"; }
};
class ToyWithClosedForm final : public SmoothSpectrum {
public:
  double value(double) const override { return 1.0; }
  std::string describe() const override { return "toy with closed form"; }
  std::unique_ptr<const Observation> closed_form(const SpectralQuadrature&, const Effects&) const override {
    return std::make_unique<TaggedObservation>();
  }
};

TEST(ToySpectrumKind, ClosedFormsAreChosenByTheSpectrum) {
  const SpectralQuadrature& q = o::q128();
  const Effects fx = o::fx(true, true);
  const SpectrumPtr toy = std::make_shared<ToyWithClosedForm>();
  EXPECT_EQ(make_observation(toy, q, fx, true)->method(), "toy closed form");
  EXPECT_EQ(make_observation(toy, q, fx, false)->method(), "direct quadrature");

  // The built-in kinds, and their scaled copies, which keep kind and closed form.
  const SpectrumPtr planck = std::make_shared<PlanckSpectrum>(3000.0, 1.0);
  const SpectrumPtr rj = std::make_shared<RayleighJeansSpectrum>(3000.0, 1.0);
  const SpectrumPtr grey = std::make_shared<ConstantSpectrum>(0.5);
  EXPECT_EQ(make_observation(planck->scaled(7.0), q, fx, true)->method().rfind("planck", 0), 0u);
  EXPECT_EQ(make_observation(rj->scaled(7.0), q, fx, true)->method().rfind("rayleigh-jeans", 0), 0u);
  EXPECT_EQ(make_observation(grey->scaled(7.0), q, fx, true)->method().rfind("constant", 0), 0u);
  const double k = 0.1234567;
  // Held: the pointer below must not outlive the scaled spectrum (ASan found a
  // use-after-free when the temporary shared_ptr died at the end of the statement).
  const SpectrumPtr scaled = planck->scaled(k);
  const auto* p = dynamic_cast<const PlanckSpectrum*>(scaled.get());
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->scale(), k); // 1 * k exactly: the scale a light's prepared form always had
  EXPECT_EQ(p->temperature(), 3000.0);
  EXPECT_EQ(grey->scaled(k)->constant_value(), 0.5 * k);
  EXPECT_EQ(grey->constant_value(), 0.5);
  EXPECT_FALSE(planck->constant_value().has_value());
  // Products have no closed form and are not constant, even of constants.
  const SpectrumPtr product = std::make_shared<ProductSpectrum>(grey, grey, 2.0);
  EXPECT_EQ(product->closed_form(q, fx), nullptr);
  EXPECT_FALSE(product->constant_value().has_value());
  EXPECT_EQ(product->scaled(3.0)->value(500e-9), 6.0 * 0.5 * 0.5);
}

// Wavelengths from 1 nm to 1 mm (the Doppler shift reaches far outside 360-830 nm):
// more than one of ProductSpectrum's 128-element stack blocks.
std::vector<double> wavelengths() {
  std::vector<double> l;
  for (int i = 0; i < 301; ++i)
    l.push_back(1e-9 * std::pow(1e6, i / 300.0));
  return l;
}

TEST(ToySpectrumKind, SampleGivesValueBitForBitForEveryKind) {
  const auto toy = std::make_shared<LorentzSpectrum>(kMu, kGamma, kPeak);
  const SpectrumPtr planck = std::make_shared<PlanckSpectrum>(5800.0, 0.37);
  const SpectrumPtr rj = std::make_shared<RayleighJeansSpectrum>(9000.0, 1e-3);
  const SpectrumPtr grey = std::make_shared<ConstantSpectrum>(0.8);
  const SpectrumPtr kinds[] = {
      toy,
      planck,
      rj,
      grey,
      toy->scaled(2.5),
      std::make_shared<ProductSpectrum>(grey, planck, 1.0 / 3.14159),
      std::make_shared<ProductSpectrum>(std::make_shared<ProductSpectrum>(toy, rj, 0.7), planck, 1.3),
  };
  const std::vector<double> l = wavelengths();
  for (const SpectrumPtr& s : kinds) {
    std::vector<double> out(l.size(), -1.0);
    s->sample(l, out);
    for (size_t i = 0; i < l.size(); ++i)
      ASSERT_EQ(out[i], s->value(l[i])) << s->describe() << " at " << l[i];
    // Sub-spans and the empty span.
    std::vector<double> part(5, -1.0);
    s->sample(std::span<const double>(l).subspan(130, 5), part);
    for (size_t i = 0; i < part.size(); ++i)
      EXPECT_EQ(part[i], s->value(l[130 + i])) << s->describe();
    s->sample({}, {});
  }
}

// Direct quadrature through sample() is the node-by-node sum of value() in node order,
// then the D^p factor: the same operations as before the vector path, to the bit.
TEST(ToySpectrumKind, DirectQuadratureIsTheNodeByNodeSumToTheBit) {
  const auto toy = std::make_shared<LorentzSpectrum>(kMu, kGamma, kPeak);
  const SpectrumPtr planck = std::make_shared<PlanckSpectrum>(2800.0, 1.0);
  const SpectrumPtr product = std::make_shared<ProductSpectrum>(toy, planck, 0.3);
  for (const int nodes : {2, 128, 300}) {
    const SpectralQuadrature q(o::cmf(), nodes);
    for (const SpectrumPtr& s : {SpectrumPtr(toy), planck, product}) {
      for (const Effects& fx :
           {o::fx(true, true), o::fx(true, false), o::fx(false, true), o::fx(false, false)}) {
        for (double D : {0.3, 1.0, 2.7, 1e12}) {
          const SmoothTransform t = smooth_transform(D, fx);
          glm::dvec3 sum(0.0);
          for (int j = 0; j < q.size(); ++j)
            sum += q.weights()[size_t(j)] * s->value(q.wavelengths_m()[size_t(j)] * t.arg_scale);
          EXPECT_EQ(observed_xyz(*s, D, fx, q), t.factor * sum)
              << s->describe() << " nodes " << nodes << " D " << D << " fx " << fx.to_string();
        }
      }
    }
  }
}

} // namespace
