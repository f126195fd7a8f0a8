#include "relray/render/sampler.h"

#include <algorithm>
#include <cmath>

namespace relray::render {

namespace {
// Kensler's hash-based permutation of [0, l) with cycle walking (section 3 of the
// paper): a bijection chosen by `p`, evaluated without storing the permutation.
std::uint32_t permute(std::uint32_t i, std::uint32_t l, std::uint32_t p) {
  if (l <= 1) return 0;
  std::uint32_t w = l - 1;
  w |= w >> 1;
  w |= w >> 2;
  w |= w >> 4;
  w |= w >> 8;
  w |= w >> 16;
  do {
    i ^= p;
    i *= 0xe170893d;
    i ^= p >> 16;
    i ^= (i & w) >> 4;
    i ^= p >> 8;
    i *= 0x0929eb3f;
    i ^= p >> 23;
    i ^= (i & w) >> 1;
    i *= 1 | p >> 27;
    i *= 0x6935fa69;
    i ^= (i & w) >> 11;
    i *= 0x74dcb303;
    i ^= (i & w) >> 2;
    i *= 0x9e501cc3;
    i ^= (i & w) >> 2;
    i *= 0xc860a3df;
    i &= w;
    i ^= i >> 5;
  } while (i >= l);
  return (i + p) % l;
}
} // namespace

CmjPattern::CmjPattern(std::uint32_t n)
    : n_(n), m_(std::max<std::uint32_t>(1, std::uint32_t(std::sqrt(double(n))))), k_((n + m_ - 1) / m_) {}

glm::dvec2 CmjPattern::stratified(std::uint32_t s, std::uint32_t p) const {
  s = permute(s, n_, p * 0x51633e2du);
  const std::uint32_t sx = m_ > 1 ? permute(s % m_, m_, p * 0x68bc21ebu) : 0;
  const std::uint32_t sy = k_ > 1 ? permute(m_ > 1 ? s / m_ : s, k_, p * 0x02e5be93u) : 0;
  const double jx = cmj_jitter(s, p * 0x967a889bu);
  const double jy = cmj_jitter(s, p * 0x368cc8b7u);
  return {(double(sx) + (double(sy) + jx) / double(k_)) / double(m_), (double(s) + jy) / double(n_)};
}

std::uint32_t replica_count(std::uint32_t spp, std::uint32_t requested) {
  if (spp <= 1 || requested <= 1) return 1;
  for (std::uint32_t k = std::min(spp, requested); k >= 2; --k)
    if (spp % k == 0) return k;
  return spp;
}

glm::dvec2 cmj_sample(std::uint32_t s, std::uint32_t n, std::uint32_t p) {
  return CmjPattern(n).sample(s, p);
}

} // namespace relray::render
