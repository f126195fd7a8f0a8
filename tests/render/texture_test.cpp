// render::sample_bilinear against an independent statement of glTF 2.0's bilinear filter
// (section 3.8.4: texel centres at (i + 0.5) / size, the sampler's wrap modes): the
// wrap modes written from their definitions in floating point (fmod, not the renderer's
// integer arithmetic), and the texels read through a plain (column, row) accessor.
#include "relray/render/texture.h"

#include <cmath>
#include <gtest/gtest.h>
#include <limits>
#include <random>

namespace {

using relray::render::sample_bilinear;
using relray::scene::TextureDesc;
using Wrap = TextureDesc::Wrap;

// A texture of distinct, non-trivial texels (every channel a different value).
TextureDesc make_texture(int w, int h, Wrap s, Wrap t) {
  TextureDesc d;
  d.width = w;
  d.height = h;
  d.wrap_s = s;
  d.wrap_t = t;
  std::mt19937 rng(unsigned(17 * w + h));
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  d.rgb.resize(std::size_t(3 * w * h));
  for (float& v : d.rgb)
    v = u(rng);
  return d;
}

// glTF's wrap modes by their definitions, on a double holding an integer: repeat is the
// index modulo n, mirrored repeat reflects every other period, clamp holds the edge.
int reference_wrap(double i, int n, Wrap mode) {
  switch (mode) {
  case Wrap::ClampToEdge:
    return int(std::min(std::max(i, 0.0), double(n - 1)));
  case Wrap::MirroredRepeat: {
    double m = std::fmod(i, 2.0 * n);
    if (m < 0) m += 2.0 * n;
    return int(m < n ? m : 2.0 * n - 1.0 - m);
  }
  case Wrap::Repeat:
    break;
  }
  double m = std::fmod(i, double(n));
  if (m < 0) m += n;
  return int(m);
}

glm::dvec3 reference_bilinear(const TextureDesc& t, glm::dvec2 uv) {
  const double x = uv.x * t.width - 0.5, y = uv.y * t.height - 0.5;
  const double x0 = std::floor(x), y0 = std::floor(y);
  const double ax = x - x0, ay = y - y0;
  auto texel = [&](double i, double j) {
    const int c = reference_wrap(i, t.width, t.wrap_s), r = reference_wrap(j, t.height, t.wrap_t);
    const float* p = &t.rgb[std::size_t(3 * (r * t.width + c))];
    return glm::dvec3(p[0], p[1], p[2]);
  };
  glm::dvec3 out(0.0);
  for (int dj = 0; dj < 2; ++dj)
    for (int di = 0; di < 2; ++di)
      out += (di ? ax : 1 - ax) * (dj ? ay : 1 - ay) * texel(x0 + di, y0 + dj);
  return out;
}

constexpr Wrap kModes[] = {Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat};

TEST(Texture, BilinearMatchesTheSpecsFilterForEveryWrapModeAndSize) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uv(-3.5, 3.5);
  for (const int w : {1, 2, 5, 16})
    for (const int h : {1, 3, 8})
      for (const Wrap s : kModes)
        for (const Wrap t : kModes) {
          const TextureDesc tex = make_texture(w, h, s, t);
          for (int k = 0; k < 400; ++k) {
            const glm::dvec2 p(uv(rng), uv(rng));
            const glm::dvec3 got = sample_bilinear(tex, p), want = reference_bilinear(tex, p);
            for (int c = 0; c < 3; ++c)
              ASSERT_NEAR(got[c], want[c], 1e-12) << w << "x" << h << " uv " << p.x << "," << p.y;
          }
        }
}

TEST(Texture, TexelCentresGiveTheTexelAndEdgesWrapToTheOtherSide) {
  for (const Wrap mode : kModes) {
    const TextureDesc tex = make_texture(4, 3, mode, mode);
    // Every texel centre, in the image and one period beyond it on each side.
    for (int j = -3; j < 6; ++j)
      for (int i = -4; i < 8; ++i) {
        const glm::dvec2 p((i + 0.5) / 4.0, (j + 0.5) / 3.0);
        const int c = reference_wrap(i, 4, mode), r = reference_wrap(j, 3, mode);
        const float* want = &tex.rgb[std::size_t(3 * (r * 4 + c))];
        const glm::dvec3 got = sample_bilinear(tex, p);
        for (int k = 0; k < 3; ++k)
          EXPECT_NEAR(got[k], double(want[k]), 1e-12) << int(mode) << " texel " << i << "," << j;
      }
    // Halfway between the last and the first column (u = 0 and u = 1): repeat averages
    // them, clamp and mirror keep the edge texel.
    for (const double u : {0.0, 1.0}) {
      const glm::dvec3 got = sample_bilinear(tex, {u, 0.5 / 3.0});
      const int first = mode == Wrap::Repeat ? 3 : (u == 0.0 ? 0 : 3);
      const int second = mode == Wrap::Repeat ? 0 : first;
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(got[k],
                    0.5 *
                        (double(tex.rgb[std::size_t(3 * first + k)]) + tex.rgb[std::size_t(3 * second + k)]),
                    1e-15);
    }
  }
}

TEST(Texture, FarAndNonFiniteCoordinatesStayInTheImage) {
  for (const Wrap mode : kModes) {
    const TextureDesc tex = make_texture(5, 3, mode, mode);
    // Beyond the +-2^40-texel bound, and not finite: a texel of the image (finite, within
    // the texels' range), never a read outside it.
    for (const double u : {1e13, -1e13, 1e300, -1e300, std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::quiet_NaN()}) {
      const glm::dvec3 got = sample_bilinear(tex, {u, u});
      for (int k = 0; k < 3; ++k) {
        EXPECT_TRUE(std::isfinite(got[k])) << u;
        EXPECT_GE(got[k], 0.0);
        EXPECT_LE(got[k], 1.0);
      }
    }
    // Within the bound, an even number of periods away (the mirror's period is two): the
    // same value as inside the image; clamped, the corner texel.
    const glm::dvec2 p(0.37, 0.61);
    const glm::dvec2 far(p.x + 2.0 * 1024.0, p.y - 2.0 * 1024.0);
    const glm::dvec3 b = sample_bilinear(tex, far);
    // Clamped: column 4, row 0 (u far right, v far above the top row).
    const glm::dvec3 a = mode == Wrap::ClampToEdge
                             ? glm::dvec3(tex.rgb[3 * 4], tex.rgb[3 * 4 + 1], tex.rgb[3 * 4 + 2])
                             : sample_bilinear(tex, p);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(a[k], b[k], 1e-9) << int(mode);
  }
}

} // namespace
