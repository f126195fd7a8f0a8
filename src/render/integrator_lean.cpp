// The batch Li's lean path: a scene whose hits are a point, a normal and an object (no glTF
// instances, so no surface, shading normal or smooth offset of a hit's own) and whose
// materials have no per-hit colour or glTF emission. Then each sample is one of three: a
// miss (the background alone, if any), an emitter (its emission alone), or a Lambert hit
// (the sum, from 0, of cos theta x each light's term whose shadow ray is not blocked). The
// same rule as shade_hit in integrator.cpp, with the same operations in the same order, so
// the same bits as the general batch path; but the hits come in arrays
// (SceneGeometry::intersect_lean), the shadow rays and lit samples go straight into per-light
// arrays, and the observations are grouped by a term id found arithmetically (material x
// light, a material's emission, the background) rather than by searching the terms met.
// Each group's requests are in the general path's order, so its SpectralSensor batch call
// sees the same D in the same places.
#include "relray/render/integrator.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <type_traits>

namespace relray::render {

bool Integrator::li_lean(const glm::dvec3& origin, std::span<const glm::dvec3> directions,
                         std::span<const double> D, std::span<glm::dvec3> xyz, IntegratorCounters& c,
                         BatchScratch& b) const {
  const geometry::SceneGeometry& geo = scene_.geometry();
  const ShadingModel& shading = scene_.shading();
  if (b.keep_hits || !scene_.uniform_materials() || !geo.lean_from(origin)) return false;
  const SpectralSensor& sensor = scene_.sensor();
  const std::vector<ObjectShading>& objects = scene_.objects();
  const size_t n = directions.size(), nl = shading.lights.size(), nm = shading.materials.size();
  // Term ids: light l of material mi mi nl + l, material mi's emission nm nl + mi, the
  // background nm (nl + 1).
  const size_t emission_id = nm * nl, background_id = nm * (nl + 1), nid = background_id + 1;
  b.ht.resize(n);
  b.hpx.resize(n);
  b.hpy.resize(n);
  b.hpz.resize(n);
  b.hnx.resize(n);
  b.hny.resize(n);
  b.hnz.resize(n);
  b.hobject.resize(n);
  c.primary += n;
  geo.intersect_lean(origin, directions,
                     {b.ht.data(), b.hpx.data(), b.hpy.data(), b.hpz.data(), b.hnx.data(), b.hny.data(),
                      b.hnz.data(), b.hobject.data()});
  b.shadow.resize(nl);
  b.blocked.resize(nl);
  b.lits.resize(nl);
  for (size_t l = 0; l < nl; ++l) { // room for every sample, filled from 0 (no per-sample growth checks)
    b.shadow[l].resize(n);
    b.lits[l].sample.resize(n);
    b.lits[l].id.resize(n);
    b.lits[l].cos.resize(n);
  }
  std::uint32_t lit_count[64];
  std::vector<std::uint32_t> lit_count_big;
  std::uint32_t* count = lit_count;
  if (nl > 64) {
    lit_count_big.resize(nl);
    count = lit_count_big.data();
  }
  std::fill(count, count + nl, 0u);
  b.alone_sample.resize(n);
  b.alone_id.resize(n);
  size_t na = 0; // samples whose term counts alone
  // shade_hit per ray: the term that counts alone, or the lights the normal faces with
  // their shadow rays' origins (shadow_offset and shadow_origin in integrator.cpp; the
  // shading normal is the normal and the smooth offset 0 here). The arrays through local
  // pointers (stores to one would otherwise reload the others' data()), and the loop
  // compiled apart for one light (both scenes of the speed benchmark have one).
  const double* __restrict ht = b.ht.data();
  const double *hpx = b.hpx.data(), *hpy = b.hpy.data(), *hpz = b.hpz.data();
  const double *hnx = b.hnx.data(), *hny = b.hny.data(), *hnz = b.hnz.data();
  const int* hobject = b.hobject.data();
  std::uint32_t *alone_sample = b.alone_sample.data(), *alone_id = b.alone_id.data();
  const auto shade_rays = [&](auto one_light) {
    const size_t lights = one_light ? 1 : nl;
    for (size_t i = 0; i < n; ++i) {
      xyz[i] = glm::dvec3(0.0);
      const int obj = hobject[i];
      if (obj < 0) {
        if (shading.has_background) {
          alone_sample[na] = std::uint32_t(i);
          alone_id[na++] = std::uint32_t(background_id);
        }
        continue;
      }
      const glm::dvec3 p(hpx[i], hpy[i], hpz[i]);
      const int mi = objects[size_t(obj)].material_at(p);
      if (shading.materials[size_t(mi)].emitter) {
        alone_sample[na] = std::uint32_t(i);
        alone_id[na++] = std::uint32_t(emission_id + size_t(mi));
        continue;
      }
      const double mag = std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z), std::abs(origin.x),
                                   std::abs(origin.y), std::abs(origin.z), ht[i]});
      const double eps = 64.0 * 0x1.0p-24 * std::max(mag, 1e-30);
      const glm::dvec3 nrm(hnx[i], hny[i], hnz[i]);
      const glm::dvec3 from = p + glm::dvec3(0.0); // + the smooth offset, as shadow_origin adds it
      for (size_t l = 0; l < lights; ++l) {
        const glm::dvec3& to_light = shading.lights[l].to_light;
        const double cos_theta = glm::dot(nrm, to_light);
        if (cos_theta <= 0.0) continue;
        const double side = cos_theta >= 0.0 ? eps : -eps;
        const std::uint32_t k = count[l]++;
        BatchScratch::LightLits& lits = b.lits[l];
        lits.sample[k] = std::uint32_t(i);
        lits.id[k] = std::uint32_t(size_t(mi) * lights + l);
        lits.cos[k] = cos_theta;
        b.shadow[l][k] = from + side * nrm;
      }
    }
  };
  if (nl == 1)
    shade_rays(std::true_type{});
  else
    shade_rays(std::false_type{});
  // Each light's shadow rays, traced together.
  for (size_t l = 0; l < nl; ++l) {
    c.shadow += count[l];
    b.blocked[l].resize(count[l]);
    geo.occluded_lean(shading.lights[l].to_light, std::span<const glm::dvec3>(b.shadow[l].data(), count[l]),
                      std::span<char>(b.blocked[l].data(), count[l]));
  }
  // The observations by term id (a counting sort: group g's slots follow group g - 1's),
  // then one SpectralSensor batch call per term met.
  b.id_start.assign(nid + 1, 0);
  for (size_t r = 0; r < na; ++r)
    ++b.id_start[b.alone_id[r] + 1];
  for (size_t l = 0; l < nl; ++l)
    for (std::uint32_t k = 0; k < count[l]; ++k)
      if (!b.blocked[l][k]) ++b.id_start[b.lits[l].id[k] + 1];
  for (size_t g = 0; g < nid; ++g)
    b.id_start[g + 1] += b.id_start[g];
  const size_t nr = b.id_start[nid];
  b.group_d.resize(nr);
  b.group_xyz.resize(nr);
  b.alone_slot.resize(na);
  for (size_t r = 0; r < na; ++r) { // id_start[g] advances past g's filled slots here
    const std::uint32_t slot = b.id_start[b.alone_id[r]]++;
    b.group_d[slot] = D[b.alone_sample[r]];
    b.alone_slot[r] = slot;
  }
  for (size_t l = 0; l < nl; ++l) {
    BatchScratch::LightLits& lits = b.lits[l];
    lits.slot.resize(count[l]);
    for (std::uint32_t k = 0; k < count[l]; ++k) {
      if (b.blocked[l][k]) continue;
      const std::uint32_t slot = b.id_start[lits.id[k]]++;
      b.group_d[slot] = D[lits.sample[k]];
      lits.slot[k] = slot;
    }
  }
  size_t begin = 0; // group g now spans [id_start[g - 1], id_start[g]) (0 for g = 0)
  for (size_t g = 0; g < nid; ++g) {
    const size_t end = b.id_start[g];
    if (end == begin) continue;
    const RadianceTerm& t = g < emission_id     ? shading.materials[g / nl].per_light[g % nl]
                            : g < background_id ? shading.materials[g - emission_id].emission
                                                : shading.background;
    sensor.observe(t, std::span<const double>(b.group_d.data() + begin, end - begin),
                   std::span<glm::dvec3>(b.group_xyz.data() + begin, end - begin));
    begin = end;
  }
  // The sums: the alone terms as they are; the lit terms from 0 in light order. With one
  // light each sum is final where it is written, and `bad` (a sum of v - v, which is 0 for
  // finite v and NaN otherwise) finds a sum that is not finite without a pass of its own.
  std::uint64_t spectral = na;
  double bad = 0.0;
  const glm::dvec3* __restrict gx = b.group_xyz.data();
  for (size_t r = 0; r < na; ++r) {
    const glm::dvec3 v = gx[b.alone_slot[r]];
    xyz[alone_sample[r]] = v;
    const glm::dvec3 f = v - v;
    bad += (f.x + f.y) + f.z;
  }
  for (size_t l = 0; l < nl; ++l) {
    const BatchScratch::LightLits& lits = b.lits[l];
    const std::uint32_t *sample = lits.sample.data(), *slot = lits.slot.data();
    const double* cos = lits.cos.data();
    const char* blocked = b.blocked[l].data();
    for (std::uint32_t k = 0; k < count[l]; ++k) {
      if (blocked[k]) continue;
      ++spectral;
      const glm::dvec3 v = xyz[sample[k]] + cos[k] * gx[slot[k]];
      xyz[sample[k]] = v;
      const glm::dvec3 f = v - v;
      bad += (f.x + f.y) + f.z;
    }
  }
  c.spectral += spectral;
  if (nl <= 1 && bad == 0.0) return true;
  // A sum that is not finite (one test for all three components): its terms again, in
  // logarithms (recompute_in_logs).
  for (size_t i = 0; i < n; ++i) {
    const glm::dvec3 f = xyz[i] - xyz[i];
    if (f.x + f.y + f.z == 0.0) [[likely]]
      continue;
    IntegratorCounters again;
    const geometry::Ray ray{origin, directions[i], 0.0, std::numeric_limits<double>::infinity()};
    xyz[i] = overflowed_sample(observe_terms_log(scene_, shade(ray, again), D[i]));
  }
  return true;
}

} // namespace relray::render
