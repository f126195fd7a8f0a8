// The statistics of `relray diff` (io/image_diff.h): Student's t tail probabilities
// against a direct numerical integration of the t density, and the test's behaviour on
// synthetic images whose noise is known exactly: same mean passes, a local bump and a
// 1 % global change fail, and the tolerance test where no stderr exists.
#include "relray/io/exr.h"
#include "relray/io/image_diff.h"

#include <cmath>
#include <gtest/gtest.h>
#include <random>

namespace relray::io {
namespace {

// P(|T| >= t) by Simpson's rule on the density of Student's t with nu degrees of freedom,
// integrated from 0 to t (p = 1 - 2 * that), independent of the incomplete beta function.
double t_tail_by_quadrature(double t, double nu) {
  const double c = std::exp(std::lgamma(0.5 * (nu + 1)) - std::lgamma(0.5 * nu)) / std::sqrt(nu * M_PI);
  auto f = [&](double x) { return c * std::pow(1.0 + x * x / nu, -0.5 * (nu + 1)); };
  const int n = 20000;
  const double h = t / n;
  double s = f(0) + f(t);
  for (int i = 1; i < n; ++i)
    s += (i % 2 ? 4.0 : 2.0) * f(i * h);
  return 1.0 - 2.0 * s * h / 3.0;
}

TEST(ImageDiff, StudentTTailMatchesQuadrature) {
  for (const double nu : {1.0, 3.0, 6.0, 30.0, 126.0})
    for (const double t : {0.1, 1.0, 2.0, 3.5, 6.0}) {
      const double want = t_tail_by_quadrature(t, nu);
      EXPECT_NEAR(student_t_two_sided_p(t, nu), want, 1e-9 + 1e-7 * want) << "t " << t << " nu " << nu;
      EXPECT_DOUBLE_EQ(student_t_two_sided_p(-t, nu), student_t_two_sided_p(t, nu));
    }
  // The Cauchy case in closed form, and the normal limit.
  EXPECT_NEAR(student_t_two_sided_p(1.0, 1.0), 0.5, 1e-12);
  EXPECT_NEAR(student_t_two_sided_p(1.959963984540054, INFINITY), 0.05, 1e-12);
  EXPECT_NEAR(student_t_two_sided_p(3.0, 1e9), std::erfc(3.0 / std::sqrt(2.0)), 1e-12);
}

// An image whose R, G, B pixel means are mean * shape(x, y) plus Gaussian noise of the
// stated stderr, which is stored as the stderr AOV (the noise really has that spread).
render::Image noisy(int w, int h, double mean, double rel_stderr, unsigned seed, int spp) {
  render::Image img;
  img.width = w;
  img.height = h;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  for (const char* c : {"R", "G", "B"}) {
    render::Channel v{c, {}}, s{std::string("stderr.") + c, {}};
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double m = mean * (1.0 + 0.5 * std::sin(0.1 * x) * std::cos(0.13 * y));
        const double se = rel_stderr * m;
        v.data.push_back(float(m + se * g(rng)));
        s.data.push_back(float(se));
      }
    img.channels.push_back(std::move(v));
    img.channels.push_back(std::move(s));
  }
  img.attributes.push_back(render::Attribute::integer("relray:spp", spp));
  return img;
}

TEST(ImageDiff, SameMeansPassAtEveryLevelOfNoise) {
  // Ten independent pairs: at level 0.01 the test must pass them all (each fails with
  // probability at most 0.01; the seeds are fixed, so this is deterministic).
  for (unsigned k = 0; k < 10; ++k) {
    const DiffResult r = diff_images(noisy(120, 80, 100.0, 0.05, 2 * k + 1, 64),
                                     noisy(120, 80, 100.0, 0.05, 2 * k + 2, 64), {}, "a.exr", "b.exr");
    EXPECT_TRUE(r.statistical);
    EXPECT_TRUE(r.pass) << r.verdict;
    EXPECT_EQ(r.rejected, 0u);
    EXPECT_GT(r.tested, 0.99 * 3 * 120 * 80); // all but pixels whose two floats happen to be equal
  }
}

TEST(ImageDiff, ALocalBumpFailsThePixelTest) {
  render::Image b = noisy(120, 80, 100.0, 0.05, 2, 64);
  for (render::Channel& c : b.channels)
    if (c.name == "G")
      for (int i = 0; i < 12; ++i)
        c.data[size_t(40 * 120 + 60 + i)] *= 1.6f; // 12 pixels, 12 stderr up
  const DiffResult r = diff_images(noisy(120, 80, 100.0, 0.05, 1, 64), b, {}, "a.exr", "b.exr");
  EXPECT_FALSE(r.pass);
  EXPECT_GE(r.rejected, 10u);
  EXPECT_LE(r.rejected, 14u);
  EXPECT_GT(r.per_pixel[40 * 120 + 65], 5.0f); // red: b > a
}

TEST(ImageDiff, AOnePercentGlobalChangeFailsTheMeanTest) {
  // 1 % is a fifth of one pixel's stderr: no pixel can show it, the image mean does
  // (sqrt(9600) * 0.2 / sqrt(2) ~ 14 standard errors).
  render::Image b = noisy(120, 80, 100.0, 0.05, 2, 64);
  for (render::Channel& c : b.channels)
    if (c.name.size() == 1)
      for (float& v : c.data)
        v *= 1.01f;
  const DiffResult r = diff_images(noisy(120, 80, 100.0, 0.05, 1, 64), b, {}, "a.exr", "b.exr");
  EXPECT_FALSE(r.pass) << r.verdict;
  for (const ChannelDiff& c : r.channels) {
    EXPECT_GT(c.global_z, 8.0) << c.name;
    EXPECT_NEAR(c.mean_difference / c.mean_a, 0.01, 2e-3);
  }
}

TEST(ImageDiff, WithoutStderrItIsAToleranceTest) {
  render::Image a = noisy(20, 10, 1.0, 0.0, 1, 1), b = a;
  for (render::Image* img : {&a, &b})
    std::erase_if(img->channels, [](const render::Channel& c) { return c.name.rfind("stderr.", 0) == 0; });
  b.channels[0].data[7] *= 1.02f; // R of one pixel 2 % off
  DiffOptions o;
  DiffResult r = diff_images(a, b, o, "a.exr", "b.exr");
  EXPECT_FALSE(r.statistical);
  EXPECT_FALSE(r.pass);
  EXPECT_NEAR(r.channels[0].max_relative, 0.02 / 1.02, 1e-6);
  EXPECT_DOUBLE_EQ(r.channels[0].fraction_above, 1.0 / 200.0);
  o.threshold = 0.03;
  EXPECT_TRUE(diff_images(a, b, o, "a.exr", "b.exr").pass);
  o.threshold = 0.01;
  o.max_fraction = 1.0 / 600.0; // one of 600 pixel-channels allowed
  EXPECT_TRUE(diff_images(a, b, o, "a.exr", "b.exr").pass);
}

TEST(ImageDiff, MismatchesAreErrorsNamingTheFile) {
  const render::Image a = noisy(20, 10, 1.0, 0.1, 1, 4), b = noisy(21, 10, 1.0, 0.1, 1, 4);
  try {
    diff_images(a, b, {}, "a.exr", "b.exr");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_STREQ(e.what(), "b.exr: 21x10 differs from a.exr: 20x10");
  }
  DiffOptions o;
  o.channels = {"D"};
  try {
    diff_images(a, a, o, "a.exr", "b.exr");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("a.exr: no channel 'D'"), std::string::npos) << e.what();
  }
}

// Issue 23 item 4: NaN or infinity in either image is a difference unless both agree on
// it; NaN options are refused.
TEST(ImageDiff, NonFiniteValuesDifferUnlessBothFilesAgree) {
  const render::Image a = noisy(20, 10, 1.0, 0.01, 1, 16);
  for (const bool tolerance : {false, true}) {
    DiffOptions o;
    o.force_tolerance = tolerance;
    render::Image nan = a;
    for (float& v : nan.channels[0].data)
      v = NAN; // an all-NaN R channel against a finite one
    DiffResult r = diff_images(a, nan, o, "a.exr", "b.exr");
    EXPECT_FALSE(r.pass) << r.verdict;
    EXPECT_EQ(r.nonfinite_mismatches, 200u);
    EXPECT_NE(r.verdict.find("NaN or infinite"), std::string::npos) << r.verdict;
    EXPECT_TRUE(std::isfinite(r.channels[0].mean_a)); // the statistics leave them out
    // The same NaN in both, and +inf in both (depth's misses), agree.
    r = diff_images(nan, nan, o, "a.exr", "b.exr");
    EXPECT_TRUE(r.pass) << r.verdict;
    render::Image inf = a;
    inf.channels[0].data[3] = INFINITY;
    EXPECT_TRUE(diff_images(inf, inf, o, "a.exr", "b.exr").pass);
    // One infinity against a finite value, or -inf against +inf, differs.
    r = diff_images(a, inf, o, "a.exr", "b.exr");
    EXPECT_FALSE(r.pass);
    EXPECT_EQ(r.nonfinite_mismatches, 1u);
    EXPECT_GT(r.per_pixel[3], 1e29f);
    render::Image minus = inf;
    minus.channels[0].data[3] = -INFINITY;
    EXPECT_FALSE(diff_images(minus, inf, o, "a.exr", "b.exr").pass);
  }
}

TEST(ImageDiff, NanOrOutOfRangeOptionsAreRefused) {
  const render::Image a = noisy(4, 4, 1.0, 0.01, 1, 16);
  for (const auto& set : std::vector<void (*)(DiffOptions&)>{
           [](DiffOptions& o) { o.threshold = NAN; }, [](DiffOptions& o) { o.threshold = INFINITY; },
           [](DiffOptions& o) { o.level = NAN; }, [](DiffOptions& o) { o.level = 1.0; },
           [](DiffOptions& o) { o.max_fraction = NAN; }, [](DiffOptions& o) { o.max_fraction = -0.1; }}) {
    DiffOptions o;
    set(o);
    EXPECT_THROW(check_diff_options(o), IoError);
    EXPECT_THROW(diff_images(a, a, o, "a.exr", "b.exr"), IoError);
  }
}

// The sign test: only for files that state equal spp and replicas (exchangeable draws of
// one estimator), exact against a direct binomial sum, and failing where most pixels move
// one way by less than their noise.
render::Image with_replicas(render::Image img, int replicas) {
  img.attributes.push_back(render::Attribute::integer("relray:replicas", replicas));
  return img;
}

TEST(ImageDiff, TheSignTestIsExactAndOnlyForExchangeableFiles) {
  const render::Image a = noisy(120, 80, 100.0, 0.05, 1, 16), b = noisy(120, 80, 100.0, 0.05, 2, 16);
  DiffResult r = diff_images(a, b, {}, "a.exr", "b.exr");
  EXPECT_FALSE(r.exchangeable); // no relray:replicas
  r = diff_images(with_replicas(a, 4), with_replicas(b, 4), {}, "a.exr", "b.exr");
  ASSERT_TRUE(r.exchangeable);
  EXPECT_TRUE(r.pass) << r.verdict;
  for (const ChannelDiff& c : r.channels) {
    const std::uint64_t n = c.sign_up + c.sign_down, k = std::max(c.sign_up, c.sign_down);
    EXPECT_GT(n, 9500u);
    // 2 P(X >= k), X ~ Binomial(n, 1/2), summed directly in logarithms.
    double tail = 0.0;
    for (std::uint64_t j = k; j <= n; ++j)
      tail += std::exp(std::lgamma(double(n) + 1) - std::lgamma(double(j) + 1) -
                       std::lgamma(double(n - j) + 1) - double(n) * std::log(2.0));
    EXPECT_NEAR(c.sign_p, std::min(1.0, 2.0 * tail), 1e-9) << c.name;
  }
  EXPECT_FALSE(diff_images(with_replicas(a, 4), with_replicas(b, 2), {}, "a.exr", "b.exr").exchangeable);
  // Every pixel of B up by 1.06, about a seventh of the difference's standard deviation
  // at the mean brightness: ~56 % of the pixels higher, which the sign test finds.
  render::Image up = b;
  for (render::Channel& c : up.channels)
    if (c.name.size() == 1)
      for (size_t i = 0; i < c.data.size(); ++i)
        c.data[i] = float(c.data[i] + 0.1 * 0.05 * 100.0 * std::sqrt(2.0) * 1.5);
  r = diff_images(with_replicas(a, 4), with_replicas(up, 4), {}, "a.exr", "b.exr");
  EXPECT_FALSE(r.pass) << r.verdict;
  for (const ChannelDiff& c : r.channels)
    EXPECT_LT(c.sign_p, 1e-6) << c.name << " " << c.sign_up << " up " << c.sign_down << " down";
}

} // namespace
} // namespace relray::io
