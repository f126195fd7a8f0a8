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

// Texel coordinates are kept within +-2^40 texels so that floor() and the casts stay exact
// for any finite UV (a repeat of 2^40 periods is the same texel to float precision).
double bounded(double x) { return std::isfinite(x) ? std::clamp(x, -0x1p40, 0x1p40) : 0.0; }

} // namespace

glm::dvec2 hit_uv(const geometry::Hit& hit, int set) {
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
  glm::dvec2 uv = hit_uv(hit, ref.texcoord);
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
  const double fx = std::floor(x), fy = std::floor(y);
  const double ax = x - fx, ay = y - fy;
  const long long x0 = (long long)fx, y0 = (long long)fy;
  auto texel = [&](long long i, long long j) {
    const std::size_t at = 3 * (std::size_t(wrap_index(j, t.height, t.wrap_t)) * std::size_t(t.width) +
                                std::size_t(wrap_index(i, t.width, t.wrap_s)));
    return glm::dvec3(t.rgb[at], t.rgb[at + 1], t.rgb[at + 2]);
  };
  return (1 - ay) * ((1 - ax) * texel(x0, y0) + ax * texel(x0 + 1, y0)) +
         ay * ((1 - ax) * texel(x0, y0 + 1) + ax * texel(x0 + 1, y0 + 1));
}

} // namespace relray::render
