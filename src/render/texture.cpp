#include "relray/render/texture.h"

#include <algorithm>
#include <cmath>

namespace relray::render {

namespace {

// Texel index i (any integer) mapped into [0, n) by the wrap mode.
int wrap_index(long long i, int n, scene::TextureDesc::Wrap mode) {
  switch (mode) {
  case scene::TextureDesc::Wrap::ClampToEdge:
    return int(std::clamp<long long>(i, 0, n - 1));
  case scene::TextureDesc::Wrap::MirroredRepeat: {
    const long long p = 2LL * n;
    long long m = ((i % p) + p) % p;
    return int(m < n ? m : p - 1 - m);
  }
  case scene::TextureDesc::Wrap::Repeat:
    break;
  }
  return int(((i % n) + n) % n);
}

// The wrapped indices of texels i and i + 1 (i any integer). Inside the image (the usual
// case) neither needs wrapping: no integer division per lookup.
struct WrappedPair {
  int first, second;
};
WrappedPair wrap_pair(long long i, int n, scene::TextureDesc::Wrap mode) {
  if (i >= 0 && i + 1 < n) return {int(i), int(i) + 1};
  if (mode == scene::TextureDesc::Wrap::Repeat) {
    // (i + 1) mod n from i mod n, without a second division.
    const int a = wrap_index(i, n, mode);
    return {a, a + 1 == n ? 0 : a + 1};
  }
  return {wrap_index(i, n, mode), wrap_index(i + 1, n, mode)};
}

// Texel coordinates are kept within +-2^40 texels so that floor() and the casts stay exact
// for any finite UV (a repeat of 2^40 periods is the same texel to float precision).
double bounded(double x) { return std::isfinite(x) ? std::clamp(x, -0x1p40, 0x1p40) : 0.0; }

// floor(x) for x within +-2^40 (bounded()'s range), without a library call: x truncates
// exactly to a 64-bit integer t, and floor(x) = t - (t > x).
double floor_bounded(double x) {
  const long long t = (long long)x;
  return double(t - (double(t) > x ? 1 : 0));
}

// hit_uv's body, inlined into BoundTexture::at (a call per hit otherwise).
[[gnu::always_inline]] inline glm::dvec2 uv_at(const geometry::Hit& hit, int set) {
  const scene::MeshPrimitive* p = hit.surface;
  const std::vector<float>* uvs = p ? (set == 1 ? &p->uv1 : &p->uv0) : nullptr;
  if (!uvs || uvs->empty()) return glm::dvec2(0.0);
  const double w[3] = {1.0 - hit.u - hit.v, hit.u, hit.v};
  glm::dvec2 uv(0.0);
  for (int k = 0; k < 3; ++k) {
    const std::size_t vi = p->indices[3 * std::size_t(hit.primitive) + std::size_t(k)];
    uv += w[k] * glm::dvec2((*uvs)[2 * vi], (*uvs)[2 * vi + 1]);
  }
  return uv;
}

} // namespace

glm::dvec2 hit_uv(const geometry::Hit& hit, int set) { return uv_at(hit, set); }

glm::dvec3 hit_colour(const geometry::Hit& hit) {
  const scene::MeshPrimitive* p = hit.surface;
  if (!p || p->colours.empty()) return glm::dvec3(1.0);
  const double w[3] = {1.0 - hit.u - hit.v, hit.u, hit.v};
  glm::dvec3 c(0.0);
  for (int k = 0; k < 3; ++k) {
    const std::size_t vi = p->indices[3 * std::size_t(hit.primitive) + std::size_t(k)];
    c += w[k] * glm::dvec3(p->colours[3 * vi], p->colours[3 * vi + 1], p->colours[3 * vi + 2]);
  }
  return glm::clamp(c, 0.0, 1.0); // barycentric rounding may step just outside [0, 1]
}

glm::dvec3 BoundTexture::at(const geometry::Hit& hit) const {
  glm::dvec2 uv = uv_at(hit, ref.texcoord);
  if (ref.transformed) {
    const double* m = ref.m;
    uv = glm::dvec2(m[0] * uv.x + m[2] * uv.y + m[4], m[1] * uv.x + m[3] * uv.y + m[5]);
  }
  return sample_bilinear(*texture, uv);
}

glm::dvec3 HitColour::at(const geometry::Hit& hit) const {
  glm::dvec3 c = factor;
  if (texture.texture) c *= texture.at(hit);
  if (vertex_colours) c *= hit_colour(hit);
  return c;
}

glm::dvec3 sample_bilinear(const scene::TextureDesc& t, const glm::dvec2& uv) {
  const double x = bounded(uv.x * t.width - 0.5), y = bounded(uv.y * t.height - 0.5);
  const double fx = floor_bounded(x), fy = floor_bounded(y);
  const double ax = x - fx, ay = y - fy;
  const long long x0 = (long long)fx, y0 = (long long)fy;
  // The two columns and rows of the 2 x 2 neighbourhood, each wrapped once.
  const WrappedPair i = wrap_pair(x0, t.width, t.wrap_s), j = wrap_pair(y0, t.height, t.wrap_t);
  const std::size_t w = std::size_t(t.width);
  const float* row0 = t.rgb.data() + 3 * (std::size_t(j.first) * w);
  const float* row1 = t.rgb.data() + 3 * (std::size_t(j.second) * w);
  const float* t00 = row0 + 3 * std::size_t(i.first);
  const float* t10 = row0 + 3 * std::size_t(i.second);
  const float* t01 = row1 + 3 * std::size_t(i.first);
  const float* t11 = row1 + 3 * std::size_t(i.second);
  // Per component, the same products and sums in the same order as
  // (1 - ay) ((1 - ax) t00 + ax t10) + ay ((1 - ax) t01 + ax t11) in glm's vector form.
  const double bx = 1 - ax, by = 1 - ay;
  glm::dvec3 out;
  for (int c = 0; c < 3; ++c)
    out[c] =
        by * (bx * double(t00[c]) + ax * double(t10[c])) + ay * (bx * double(t01[c]) + ax * double(t11[c]));
  return out;
}

} // namespace relray::render
