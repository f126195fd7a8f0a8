// The hue-keeping clamp (issue 25 item 2; docs/outputs.md, "Numerical trouble"): a pixel
// beyond float32 is written scaled as a whole, so that its largest component is the float
// maximum and the ratios between its channels (its chromaticity, the sign of its
// luminance) are those of the same pixel made small enough to fit; its error AOVs are
// scaled with it; every value written scaled is counted. A sample beyond double reaches
// the film as its colour (render/integrator.cpp, overflowed_sample) and keeps it.
//
// The reference for each pixel is the film itself fed the same samples times 1e-60, which
// fit float32 unscaled: the clamp must give the same ratios. The colour matrix is never
// needed.
#include "relray/render/film.h"
#include "relray/render/integrator.h"

#include <cmath>
#include <gtest/gtest.h>
#include <limits>
#include <vector>

namespace relray::render {
namespace {

constexpr float kFmax = std::numeric_limits<float>::max();

struct Written {
  float r, g, b;
  std::vector<float> aov;
  std::uint64_t clamped;
};

// One pixel of replicas (each a list of XYZ samples), on a film with `aovs`.
Written render(const std::vector<std::vector<glm::dvec3>>& replicas, double k,
               const std::vector<scene::Aov>& aovs = {}) {
  Film f(1, 1, aovs);
  PixelEstimate e;
  for (const std::vector<glm::dvec3>& rep : replicas) {
    for (const glm::dvec3& s : rep)
      f.add_sample(e, s * k);
    f.end_replica(e);
  }
  f.commit(0, 0, e, CentreSample{});
  FilmOutput out = std::move(f).develop();
  Written w{out.image.find("R")->data[0],
            out.image.find("G")->data[0],
            out.image.find("B")->data[0],
            {},
            out.clamped_values};
  for (size_t c = 4; c < out.image.channels.size(); ++c)
    w.aov.push_back(out.image.channels[c].data[0]);
  return w;
}

// A deep red XYZ, far outside the Rec.709 gamut (R > 0 > G, B): the chromaticity of the
// CIE table's red end, (0.7347, 0.2653).
const glm::dvec3 kRed(0.7347, 0.2653, 1e-6);

TEST(FilmClamp, APixelBeyondFloatKeepsItsChannelRatios) {
  const std::vector<std::vector<glm::dvec3>> px = {{kRed * 3e40, kRed * 5e40}};
  const Written big = render(px, 1.0), small = render(px, 1e-60);
  ASSERT_GT(small.r, 0.0f);
  ASSERT_LT(small.g, 0.0f); // out of gamut
  EXPECT_EQ(big.r, kFmax);  // the largest component exactly at the float maximum
  EXPECT_NEAR(big.g / big.r, small.g / small.r, 1e-6);
  EXPECT_NEAR(big.b / big.r, small.b / small.r, 1e-6);
  // The BT.709 luminance row of the issue: positive, as the small pixel's.
  EXPECT_GT(0.2126 * big.r + 0.7152 * big.g + 0.0722 * big.b, 0.0);
  EXPECT_EQ(big.clamped, 3u); // R, G and B written scaled
  EXPECT_EQ(small.clamped, 0u);
}

TEST(FilmClamp, ErrorAovsAreScaledWithTheColour) {
  const std::vector<std::vector<glm::dvec3>> px = {{kRed * 2e40}, {kRed * 6e40}, {kRed * 4e40}};
  const std::vector<scene::Aov> aovs = {scene::Aov::Stderr, scene::Aov::SampleStderr};
  const Written big = render(px, 1.0, aovs), small = render(px, 1e-60, aovs);
  ASSERT_EQ(big.aov.size(), 7u); // stderr.R, G, B, Y; sample_stderr.R, G, B
  // Each error relative to the pixel's red, as in the small pixel: the written relative
  // error is the pixel's.
  for (size_t c = 0; c < big.aov.size(); ++c) {
    ASSERT_TRUE(std::isfinite(big.aov[c])) << c;
    EXPECT_GT(std::abs(small.aov[c]), 0.0f) << c;
    EXPECT_NEAR(big.aov[c] / big.r, small.aov[c] / small.r, 1e-6 * std::abs(small.aov[c] / small.r)) << c;
  }
  EXPECT_EQ(big.clamped, 3u + 7u);
}

TEST(FilmClamp, APixelWithinFloatIsUntouched) {
  const Written w = render({{glm::dvec3(1e37, 2e37, 3e37)}}, 1.0);
  EXPECT_EQ(w.clamped, 0u);
  EXPECT_LT(std::max({std::abs(w.r), std::abs(w.g), std::abs(w.b)}), kFmax);
}

// A sample beyond double arrives as overflowed_sample's colour (largest component inf, the
// others in proportion times DBL_MAX) and is clamped keeping it: the same ratios as the
// sample brought into range.
TEST(FilmClamp, ASampleBeyondDoubleKeepsItsColour) {
  const glm::dvec3 colour(0.31, 0.33, 0.36); // ln XYZ = ln colour + 1000: e^1000 overflows
  const glm::dvec3 l(std::log(colour.x) + 1000.0, std::log(colour.y) + 1000.0, std::log(colour.z) + 1000.0);
  const glm::dvec3 handed = overflowed_sample(l);
  EXPECT_EQ(handed.z, std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isfinite(handed.x) && std::isfinite(handed.y));
  Film f(1, 1, {});
  PixelEstimate e;
  EXPECT_EQ(f.add_sample(e, handed), SampleFate::Clamped);
  f.commit(0, 0, e, CentreSample{});
  FilmOutput out = std::move(f).develop();
  const Written w{out.image.find("R")->data[0],
                  out.image.find("G")->data[0],
                  out.image.find("B")->data[0],
                  {},
                  out.clamped_values};
  const Written small = render({{colour}}, 1.0);
  const float top = std::max({w.r, w.g, w.b});
  EXPECT_EQ(top, kFmax);
  EXPECT_NEAR(w.r / top, small.r / std::max({small.r, small.g, small.b}), 1e-6);
  EXPECT_NEAR(w.g / top, small.g / std::max({small.r, small.g, small.b}), 1e-6);
  EXPECT_NEAR(w.b / top, small.b / std::max({small.r, small.g, small.b}), 1e-6);
  EXPECT_EQ(w.clamped, 0u); // the sample was clamped (SampleFate), the pixel then fits

  // Logarithms that fit double after all (a term overflowed on the way): the value itself.
  const glm::dvec3 fits =
      overflowed_sample({std::log(2.0), std::log(3.0), -std::numeric_limits<double>::infinity()});
  EXPECT_NEAR(fits.x, 2.0, 1e-15);
  EXPECT_NEAR(fits.y, 3.0, 1e-15);
  EXPECT_EQ(fits.z, 0.0);
  EXPECT_TRUE(std::isnan(overflowed_sample({std::nan(""), 1.0, 1.0}).x)); // dropped by the film
}

} // namespace
} // namespace relray::render
