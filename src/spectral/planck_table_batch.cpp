// The Planck table's batch observation (planck_table.h, observed_xyz): per sample ln D, the
// table's cubic Hermite in ln T' and one exp per component, in SIMD lanes. The lanes'
// arithmetic is that of PlanckTable::log_xyz and observed_log_xyz (same operations, same
// order), with util/simd_math.h's exp and log in place of glibc's; lanes outside the built
// table (asymptotes, a part table's far side, 1/T' beyond the normal range, D <= 0, NaN)
// go through observed_log_xyz itself, then the same exp.
#include "relray/spectral/planck_table.h"
#include "relray/util/simd_math.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <type_traits>

namespace relray::spectral {

namespace {

constexpr std::size_t kChunk = 64;
// Below this many samples the SIMD loops' set-up costs more than they save.
constexpr std::size_t kMinLanes = 4;

// What the lanes read of the table and the light.
struct Lanes {
  double t_lo, t_hi, inv_h, h;
  int last;             // the last interval, size() - 2
  int built_a, built_b; // the nodes built
  const double* t;      // t_i
  const double* g[3];   // ln G_c at t_i (null for a zero component)
  const double* dg[3];  // its derivative
  double log_a_m[3], k_m[3];
  double log_s, log_t, inv_t;
  bool doppler;
  double power; // p', 0 for none
};

// The lanes' arithmetic, shared by the SIMD loops and the single-sample path (the same
// operations in the same order: the same bits).
// ln D, ln T', 1 / T', the table position and whether the lane is an ordinary one (within
// the table, 1 / T' normal; false for NaN). (& not &&: no comparison is conditional.)
struct Prep {
  double ld, lt, inv, pos;
  bool in;
};
template <bool kDoppler> [[gnu::always_inline]] inline Prep prep(const Lanes& p, double D) {
  constexpr double kMin = std::numeric_limits<double>::min(), kMax = std::numeric_limits<double>::max();
  Prep r;
  r.ld = util::simd_log(D); // 0 at D = 1 exactly, as observed_log_xyz has it
  r.lt = kDoppler ? p.log_t - r.ld : p.log_t;
  r.inv = kDoppler ? p.inv_t * D : p.inv_t; // 1 / T' = D / T
  r.in = (r.lt >= p.t_lo) & (r.lt <= p.t_hi) & (r.inv >= kMin) & (r.inv <= kMax);
  const double at = (r.lt - p.t_lo) * p.inv_h;
  r.pos = r.in ? at : 0.0;
  return r;
}
// The interval of an ordinary lane, or (ok false: beyond a part table's nodes, or not
// ordinary) any built one, for a lane that is redone.
[[gnu::always_inline]] inline int interval(const Lanes& p, double pos, bool& ok) {
  int a = std::min(int(pos), p.last);
  if (a < p.built_a || a + 1 > p.built_b) ok = false;
  return ok ? a : p.built_a;
}
// Component c: PlanckTable::log_xyz's Hermite, then observed_log_xyz's + ln s + p' ln D,
// and exp.
[[gnu::always_inline]] inline double component(const Lanes& p, int c, double lt, double ta, double inv,
                                               double ld, double g0, double d0, double g1, double d1) {
  const double s = (lt - ta) * p.inv_h;
  const double s2 = s * s, u = 1.0 - s, u2 = u * u;
  const double h00 = (1.0 + 2.0 * s) * u2, h10 = s * u2 * p.h, h01 = s2 * (3.0 - 2.0 * s),
               h11 = -s2 * u * p.h;
  const double r = p.log_a_m[c] + (h00 * g0 + h10 * d0 + h01 * g1 + h11 * d1) - p.k_m[c] * inv;
  const double pl = p.power * ld;
  const double lp = p.log_s + (p.power == 0.0 ? 0.0 : pl);
  const double e = util::simd_exp(r + lp);
  return p.g[c] == nullptr ? 0.0 : e;
}

// One sample without the loops (a single ray's observation); false: the scalar path.
bool one(const Lanes& p, double D, glm::dvec3& out, double& ld) {
  const Prep q = p.doppler ? prep<true>(p, D) : prep<false>(p, D);
  ld = q.ld;
  bool ok = q.in;
  const int a = interval(p, q.pos, ok);
  if (!ok) return false;
  for (int c = 0; c < 3; ++c) {
    const bool z = p.g[c] == nullptr;
    out[c] =
        z ? 0.0
          : component(p, c, q.lt, p.t[a], q.inv, q.ld, p.g[c][a], p.dg[c][a], p.g[c][a + 1], p.dg[c][a + 1]);
  }
  return true;
}

// One chunk of at most kChunk samples: out*[i] = XYZ at d[i]; ok[i] = 0 where the lane is
// left to the scalar path (ld[i] then holds its ln D). Three plain loops, the first and
// last over arrays in SIMD lanes, the middle the table's loads (scalar, into arrays, so
// that the loops either side need no gathers). Inlined into one function per SIMD level.
[[gnu::always_inline]] inline void chunk_body(const Lanes& p, std::size_t m, const double* __restrict d,
                                              double* __restrict ld, double* __restrict ok,
                                              double* __restrict ox, double* __restrict oy,
                                              double* __restrict oz) {
  double lt[kChunk], inv[kChunk], pos[kChunk];
  // (The switch outside the loop: a loop-invariant bool in its selects keeps GCC from
  // vectorising it.)
  const auto lanes = [&](auto doppler) {
    for (std::size_t i = 0; i < m; ++i) {
      const Prep q = prep<decltype(doppler)::value>(p, d[i]);
      ld[i] = q.ld;
      lt[i] = q.lt;
      inv[i] = q.inv;
      pos[i] = q.pos;
      ok[i] = q.in ? 1.0 : 0.0;
    }
  };
  if (p.doppler)
    lanes(std::true_type{});
  else
    lanes(std::false_type{});
  double ta[kChunk], ga[3][kChunk], da[3][kChunk], gb[3][kChunk], db[3][kChunk];
  for (std::size_t i = 0; i < m; ++i) {
    bool in = ok[i] != 0.0;
    const int a = interval(p, pos[i], in);
    ok[i] = in ? 1.0 : 0.0;
    ta[i] = p.t[a];
    for (int c = 0; c < 3; ++c) {
      const bool z = p.g[c] == nullptr;
      ga[c][i] = z ? 0.0 : p.g[c][a];
      da[c][i] = z ? 0.0 : p.dg[c][a];
      gb[c][i] = z ? 0.0 : p.g[c][a + 1];
      db[c][i] = z ? 0.0 : p.dg[c][a + 1];
    }
  }
  double* out[3] = {ox, oy, oz};
  for (int c = 0; c < 3; ++c) {
    double* __restrict o = out[c];
    const double* __restrict g0 = ga[c];
    const double* __restrict d0 = da[c];
    const double* __restrict g1 = gb[c];
    const double* __restrict d1 = db[c];
    for (std::size_t i = 0; i < m; ++i)
      o[i] = component(p, c, lt[i], ta[i], inv[i], ld[i], g0[i], d0[i], g1[i], d1[i]);
  }
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define RELRAY_TARGET(isa) __attribute__((target(isa)))
#else
#define RELRAY_TARGET(isa)
#endif

using ChunkFn = void (*)(const Lanes&, std::size_t, const double*, double*, double*, double*, double*,
                         double*);

void chunk_baseline(const Lanes& p, std::size_t m, const double* d, double* ld, double* ok, double* ox,
                    double* oy, double* oz) {
  chunk_body(p, m, d, ld, ok, ox, oy, oz);
}
RELRAY_TARGET("avx2")
void chunk_avx2(const Lanes& p, std::size_t m, const double* d, double* ld, double* ok, double* ox,
                double* oy, double* oz) {
  chunk_body(p, m, d, ld, ok, ox, oy, oz);
}
RELRAY_TARGET("avx512f")
void chunk_avx512(const Lanes& p, std::size_t m, const double* d, double* ld, double* ok, double* ox,
                  double* oy, double* oz) {
  chunk_body(p, m, d, ld, ok, ox, oy, oz);
}

ChunkFn chunk_for(util::SimdLevel level) {
  // A level the CPU cannot run falls back to the best it can (same bits).
  if (!util::simd_supported(level)) level = util::simd_best();
  switch (level) {
  case util::SimdLevel::kAvx512:
    return chunk_avx512;
  case util::SimdLevel::kAvx2:
    return chunk_avx2;
  case util::SimdLevel::kBaseline:
    break;
  }
  return chunk_baseline;
}

} // namespace

glm::dvec3 PlanckTable::observed_log_xyz(const Light& light, double D, double ld) const {
  double lt = light.log_t, inv = light.inv_t;
  if (light.doppler && D != 1.0) {
    lt = light.log_t - ld;
    inv = light.inv_t * D; // 1 / T' = D / T
    if (!std::isfinite(inv) || inv < std::numeric_limits<double>::min()) inv = std::exp(-lt);
  }
  const glm::dvec3 lf = log_xyz(lt, inv);
  const double lp = light.log_s + (light.power == 0 ? 0.0 : double(light.power) * ld);
  return lf + lp;
}

void PlanckTable::observed_xyz(const Light& light, std::span<const double> D, std::span<glm::dvec3> out,
                               util::SimdLevel level) const {
  Lanes p{};
  p.t_lo = t_lo_;
  p.t_hi = t_hi_;
  p.inv_h = inv_h_;
  p.h = h_;
  p.last = int(t_.size()) - 2;
  p.built_a = int(built_a_);
  p.built_b = int(built_b_);
  p.t = t_.data();
  for (int c = 0; c < 3; ++c) {
    const Component& cp = comp_[size_t(c)];
    p.g[c] = cp.zero ? nullptr : cp.g.data();
    p.dg[c] = cp.zero ? nullptr : cp.dg.data();
    p.log_a_m[c] = cp.log_a_m;
    p.k_m[c] = cp.k_m;
  }
  p.log_s = light.log_s;
  p.log_t = light.log_t;
  p.inv_t = light.inv_t;
  p.doppler = light.doppler;
  p.power = double(light.power);
  const std::size_t n = D.size();
  if (n < kMinLanes) { // too few for the loops to pay: one at a time (the same bits)
    for (std::size_t i = 0; i < n; ++i) {
      double ld;
      if (one(p, D[i], out[i], ld)) continue;
      const glm::dvec3 l = observed_log_xyz(light, D[i], ld);
      out[i] = glm::dvec3(util::simd_exp(l.x), util::simd_exp(l.y), util::simd_exp(l.z));
    }
    return;
  }
  const ChunkFn chunk = chunk_for(level);
  for (std::size_t base = 0; base < n; base += kChunk) {
    const std::size_t m = std::min(kChunk, n - base);
    double ld[kChunk], ok[kChunk], ox[kChunk], oy[kChunk], oz[kChunk];
    chunk(p, m, D.data() + base, ld, ok, ox, oy, oz);
    for (std::size_t i = 0; i < m; ++i) {
      if (ok[i] == 0.0) { // the scalar path, with the lanes' ln D and exp
        const glm::dvec3 l = observed_log_xyz(light, D[base + i], ld[i]);
        out[base + i] = glm::dvec3(util::simd_exp(l.x), util::simd_exp(l.y), util::simd_exp(l.z));
      } else {
        out[base + i] = glm::dvec3(ox[i], oy[i], oz[i]);
      }
    }
  }
}

} // namespace relray::spectral
