// Film::commit_only_sample (the 1-spp loop's fused add and commit) against add_sample on a
// fresh estimate followed by commit: the same floats, fates and clamp counts, on the
// plain film it writes directly and on films that take the general path.
#include "relray/render/film.h"

#include <bit>
#include <cstdint>
#include <gtest/gtest.h>
#include <limits>
#include <vector>

namespace relray::render {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

const std::vector<glm::dvec3>& samples() {
  static const std::vector<glm::dvec3> s = {
      {0.3, 0.5, 0.2},       {-0.0, -0.0, -0.0}, {-0.0, 0.0, 0.0}, // (a -0 red: 3.24 * -0 + -1.54 * 0 + ...)
      {1e-300, 2e-310, 0.0}, {1e39, 1e39, 1e39},                   // beyond float
      {-1e39, 0.0, 1e39},    {kInf, 1.0, 1.0},   {1.0, -kInf, 0.0}, {std::nan(""), 1.0, 1.0},
      {123.0, 456.0, 7.5},   {3e38, 3e38, 3e38}};
  return s;
}

std::vector<std::uint32_t> bits(const std::vector<float>& v) {
  std::vector<std::uint32_t> b;
  for (float f : v)
    b.push_back(std::bit_cast<std::uint32_t>(f));
  return b;
}

void expect_same(const std::vector<scene::Aov>& aovs, scene::OutputColourSpace cs, bool noise) {
  const int n = int(samples().size());
  Film fused(n, 1, aovs, cs, noise), general(n, 1, aovs, cs, noise);
  for (int x = 0; x < n; ++x) {
    const glm::dvec3& s = samples()[size_t(x)];
    PixelEstimate e;
    const SampleFate want = general.add_sample(e, s);
    general.commit(x, 0, e, CentreSample{});
    EXPECT_EQ(fused.commit_only_sample(x, 0, s), want) << x;
  }
  const FilmOutput a = std::move(fused).develop(), b = std::move(general).develop();
  EXPECT_EQ(a.clamped_values, b.clamped_values);
  ASSERT_EQ(a.image.channels.size(), b.image.channels.size());
  for (size_t c = 0; c < a.image.channels.size(); ++c)
    EXPECT_EQ(bits(a.image.channels[c].data), bits(b.image.channels[c].data)) << a.image.channels[c].name;
  EXPECT_EQ(a.relative_noise, b.relative_noise);
}

TEST(FilmCommit, OnlySampleOnAPlainFilmIsAddThenCommitBitForBit) {
  expect_same({}, scene::OutputColourSpace::Rec709, false);
  expect_same({}, scene::OutputColourSpace::AcesCg, false);
}

TEST(FilmCommit, OnlySampleOnOtherFilmsTakesTheGeneralPath) {
  expect_same({}, scene::OutputColourSpace::Rec709, true); // with the noise estimate
  expect_same({scene::Aov::Stderr}, scene::OutputColourSpace::Rec709, false);
}

TEST(FilmCommit, TheClampedValuesAreCounted) {
  Film f(2, 1, {}, scene::OutputColourSpace::Rec709, false);
  EXPECT_EQ(f.commit_only_sample(0, 0, {1e39, 1e39, 1e39}), SampleFate::Added); // finite in double
  EXPECT_EQ(f.commit_only_sample(1, 0, {0.1, 0.1, 0.1}), SampleFate::Added);
  const FilmOutput out = std::move(f).develop();
  EXPECT_GT(out.clamped_values, 0u);
  EXPECT_EQ(out.image.find("A")->data, (std::vector<float>{1.0f, 1.0f}));
}

} // namespace
} // namespace relray::render
