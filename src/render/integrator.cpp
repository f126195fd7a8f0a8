#include "relray/render/integrator.h"

#include "relray/render/texture.h"
#include "relray/spectral/observed.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>

namespace relray::render {

namespace {

// Shadow rays leave the hit offset along the normal by ~64 float ulps of the largest
// coordinate involved (hit point, ray origin, distance): the rounding of Embree's
// single-precision hit, independent of the scene's scale.
double shadow_offset(const glm::dvec3& origin, const geometry::Hit& hit) {
  const double mag = std::max({std::abs(hit.position.x), std::abs(hit.position.y), std::abs(hit.position.z),
                               std::abs(origin.x), std::abs(origin.y), std::abs(origin.z), hit.t});
  return 64.0 * 0x1.0p-24 * std::max(mag, 1e-30);
}

// Where a shadow ray toward `to_light` leaves the hit: from the point on the smooth surface
// the shading normals describe (Hit::smooth_offset, Hanika 2021), moved off the
// triangle's plane to the light's side of it. From the flat triangle itself, shadow rays of
// lights grazing a coarse smooth-normal mesh hit the neighbouring triangles and leave black
// facets along the terminator; toward a light behind the plane (the shading normal facing
// it, the geometric normal not) a ray offset to the viewer's side would hit its own
// triangle.
glm::dvec3 shadow_origin(const geometry::Hit& hit, double eps, const glm::dvec3& to_light) {
  const double side = glm::dot(hit.normal, to_light) >= 0.0 ? eps : -eps;
  return hit.position + hit.smooth_offset + side * hit.normal;
}

// What a surface hit gives before its lights: the material, the per-hit reflectance of a
// glTF base colour, and the emission.
struct SurfaceAtHit {
  int material = -1;
  const PreparedMaterial* m = nullptr;
  spectral::SigmoidPolynomial rho; // per_hit_reflectance
  // Emission (m->emitter alone, or m->emits on top of the reflection): its weight, and for
  // a textured glTF emission the hit's upsampled chromaticity.
  double emission_weight = 1.0;
  bool emission_rho = false;
  spectral::SigmoidPolynomial erho;
};

// The per-hit colours of a glTF material (the rare path, kept out of line); `rho`: the base
// colour's reflectance where the caller has looked it up already, else null.
[[gnu::noinline]] void per_hit_colours(const PreparedMaterial& m, const geometry::Hit& hit,
                                       const spectral::SigmoidPolynomial* rho, SurfaceAtHit& s) {
  const spectral::RgbToSpectrumTable& table = spectral::RgbToSpectrumTable::shared();
  // The base colour's upsampling (linear Rec.709, clamped to [0, 1] by the lookup).
  if (m.per_hit_reflectance) s.rho = rho ? *rho : table.lookup(m.base.at(hit));
  if (m.per_hit_emission) {
    // The RGB radiance of c: max(c) x (the chromaticity c / max(c) upsampled) x white's.
    const glm::dvec3 c = m.emission_colour.at(hit);
    const double peak = std::max({c.r, c.g, c.b});
    s.emission_weight = peak > 0.0 && std::isfinite(peak) ? peak : 0.0;
    if (s.emission_weight > 0.0) {
      s.emission_rho = true;
      s.erho = table.lookup(c / peak);
    }
  }
}

// `material`: scene.material_at(hit); `rho`: as per_hit_colours takes it.
inline SurfaceAtHit surface_at(const PreparedScene& scene, const geometry::Hit& hit, int material,
                               const spectral::SigmoidPolynomial* rho) {
  SurfaceAtHit s;
  s.material = material;
  s.m = &scene.shading().materials[size_t(s.material)];
  if (s.m->per_hit_reflectance || s.m->per_hit_emission) per_hit_colours(*s.m, hit, rho, s);
  return s;
}

// The shading rule of a primary ray's first hit (docs/physics.md section 3), the one rule
// of both forms of Li and of shade. A miss: the background alone, if any. An emitter: its
// emission alone. Otherwise a glTF emission (where it has one), then each light the shading
// normal faces, in light order. term(t, weight, alone, rho) takes a term that counts as it
// is (`alone`: the single term of an emitter or the background, whose observation is the
// result as it is; rho: a per-hit reflectance, or null); lit(l, t, cos_theta, rho, from)
// takes light l's term, which counts only where the shadow ray from `from` toward the light
// is not blocked (the caller traces it: at once, or with the batch's). Returns the
// material (-1 on a miss). Templates, inlined: no call per term. `material`, `rho`: as
// surface_at takes them (material ignored on a miss).
template <class Term, class Lit>
inline int shade_hit(const PreparedScene& scene, const glm::dvec3& origin, const geometry::Hit& hit,
                     int material, const spectral::SigmoidPolynomial* rho, Term&& term, Lit&& lit) {
  const ShadingModel& shading = scene.shading();
  if (!hit.hit) {
    if (shading.has_background) term(shading.background, 1.0, true, nullptr);
    return -1;
  }
  const SurfaceAtHit s = surface_at(scene, hit, material, rho);
  const PreparedMaterial& m = *s.m;
  if (m.emitter) {
    term(m.emission, 1.0, true, nullptr);
    return s.material;
  }
  if (m.emits && s.emission_weight > 0.0)
    term(m.emission, s.emission_weight, false, s.emission_rho ? &s.erho : nullptr);
  const double eps = shadow_offset(origin, hit);
  for (size_t l = 0; l < shading.lights.size(); ++l) {
    const glm::dvec3& to_light = shading.lights[l].to_light;
    const double cos_theta = glm::dot(hit.shading_normal, to_light);
    if (cos_theta <= 0.0) continue;
    lit(l, m.per_light[l], cos_theta, m.per_hit_reflectance ? &s.rho : nullptr,
        shadow_origin(hit, eps, to_light));
  }
  return s.material;
}

// One ray at a time (Li, shade): calls visit(term, weight, alone, rho) for each radiance
// term the ray brings back, tracing each shadow ray at once. No allocation (Li runs it in
// the render loop's spectral-image form).
template <class Visit>
geometry::Hit visit_terms(const PreparedScene& scene, const geometry::Ray& ray, IntegratorCounters& c,
                          int& material, Visit&& visit) {
  ++c.primary;
  const geometry::Hit hit = scene.geometry().intersect(ray);
  const std::vector<PreparedLight>& lights = scene.shading().lights;
  material = shade_hit(
      scene, ray.origin, hit, hit.hit ? scene.material_at(hit) : -1, nullptr, visit,
      [&](size_t l, const RadianceTerm& t, double cos_theta, const spectral::SigmoidPolynomial* rho,
          const glm::dvec3& from) {
        const geometry::Ray sray{from, lights[l].to_light, 0.0, std::numeric_limits<double>::infinity()};
        ++c.shadow;
        if (scene.geometry().occluded(sray)) return;
        visit(t, cos_theta, false, rho);
      });
  return hit;
}

bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Li of a sample whose plain sum is not finite: its terms again (the ray traced again, on
// this rare path, with counters of its own so the render's counts stay those of one trace),
// observed in logarithms.
glm::dvec3 recompute_in_logs(const Integrator& integrator, const PreparedScene& scene,
                             const geometry::Ray& ray, double D) {
  IntegratorCounters again;
  return overflowed_sample(observe_terms_log(scene, integrator.shade(ray, again), D));
}

// Requests grouped by term for one SpectralSensor batch call per term (the Planck table's and
// the reflected kernel's in SIMD lanes): groups[g] is the g-th term met among terms[r], the
// requests are counting-sorted by group (in request order within each), request r goes to
// slot[r] of the sorted order, and group g spans [start[g], start[g + 1]). A batch meets few
// terms (its materials x lights), found by a linear search from the last one met.
void group_by_term(const std::vector<const RadianceTerm*>& terms, std::vector<const RadianceTerm*>& groups,
                   std::vector<std::uint32_t>& slot, std::vector<std::uint32_t>& start) {
  const size_t nr = terms.size();
  groups.clear();
  slot.resize(nr);
  // One term only (one light on one material, the common case): the order as it is.
  if (nr > 0 &&
      std::all_of(terms.begin(), terms.end(), [&](const RadianceTerm* t) { return t == terms[0]; })) {
    groups.push_back(terms[0]);
    for (size_t r = 0; r < nr; ++r)
      slot[r] = std::uint32_t(r);
    start.assign({0, std::uint32_t(nr)});
    return;
  }
  size_t last = 0;
  for (size_t r = 0; r < nr; ++r) { // slot holds each request's group for now
    const RadianceTerm* t = terms[r];
    if (last >= groups.size() || groups[last] != t) {
      last = size_t(std::find(groups.begin(), groups.end(), t) - groups.begin());
      if (last == groups.size()) groups.push_back(t);
    }
    slot[r] = std::uint32_t(last);
  }
  const size_t ng = groups.size();
  start.assign(ng + 2, 0); // counts at g + 2, so that start[g + 1] is g's cursor below
  for (size_t r = 0; r < nr; ++r)
    ++start[slot[r] + 2];
  for (size_t g = 1; g < ng + 1; ++g)
    start[g + 1] += start[g];
  for (size_t r = 0; r < nr; ++r) // start[g + 1] advances past g's slots: g's end when done
    slot[r] = start[slot[r] + 1]++;
  start.pop_back();
}

// The requests b.req_term[r] at b.req_d[r], observed by term (group_by_term), each result at
// b.group_xyz[b.req_slot[r]]: the same bits as observing each request on its own
// (SpectralSensor::observe's batch form).
void observe_batch(const SpectralSensor& sensor, BatchScratch& b) {
  group_by_term(b.req_term, b.groups, b.req_slot, b.group_start);
  const size_t nr = b.req_term.size();
  b.group_d.resize(nr);
  b.group_xyz.resize(nr);
  for (size_t r = 0; r < nr; ++r)
    b.group_d[b.req_slot[r]] = b.req_d[r];
  for (size_t g = 0; g < b.groups.size(); ++g) {
    const size_t begin = b.group_start[g], m = b.group_start[g + 1] - begin;
    sensor.observe(*b.groups[g], std::span<const double>(b.group_d.data() + begin, m),
                   std::span<glm::dvec3>(b.group_xyz.data() + begin, m));
  }
}

// observe_batch's textured counterpart: the unblocked textured lit terms b.tex_term[r], with
// b.tex_rho[r] at b.tex_d[r], by term (SpectralSensor::observe_reflected's batch form), each
// result at b.tex_group_xyz[b.tex_slot[r]]; the same bits as observing each on its own.
void observe_textured(const SpectralSensor& sensor, BatchScratch& b) {
  group_by_term(b.tex_term, b.tex_groups, b.tex_slot, b.tex_group_start);
  const size_t nr = b.tex_term.size();
  b.tex_group_d.resize(nr);
  b.tex_group_rho.resize(nr);
  b.tex_group_xyz.resize(nr);
  for (size_t r = 0; r < nr; ++r) {
    b.tex_group_d[b.tex_slot[r]] = b.tex_d[r];
    b.tex_group_rho[b.tex_slot[r]] = b.tex_rho[r];
  }
  for (size_t g = 0; g < b.tex_groups.size(); ++g) {
    const size_t begin = b.tex_group_start[g], m = b.tex_group_start[g + 1] - begin;
    sensor.observe_reflected(*b.tex_groups[g], std::span(b.tex_group_rho.data() + begin, m),
                             std::span<const double>(b.tex_group_d.data() + begin, m),
                             std::span(b.tex_group_xyz.data() + begin, m));
  }
}

} // namespace

glm::dvec3 observe_terms_log(const PreparedScene& scene, const ShadedRay& shaded, double D) {
  spectral::LogSum sum[3];
  for (const TermContribution& tc : shaded.terms) {
    const glm::dvec3 l = tc.has_rho ? scene.sensor().observe_reflected_log(*tc.term, tc.rho, D)
                                    : scene.sensor().observe_log(*tc.term, D);
    const double lw = std::log(tc.weight);
    for (int c = 0; c < 3; ++c)
      sum[c].add(lw + l[c]);
  }
  return {sum[0].value(), sum[1].value(), sum[2].value()};
}

glm::dvec3 overflowed_sample(const glm::dvec3& l) {
  if (std::isnan(l.x) || std::isnan(l.y) || std::isnan(l.z))
    return glm::dvec3(std::numeric_limits<double>::quiet_NaN());
  const double top = std::max({l.x, l.y, l.z});
  constexpr double dmax = std::numeric_limits<double>::max();
  // Within double (a term overflowed on the way, the sum did not): the value itself.
  if (top < std::log(dmax)) return glm::dvec3(std::exp(l.x), std::exp(l.y), std::exp(l.z));
  // Beyond it: the colour, exact in its ratios (XYZ are >= 0: no signs to keep).
  glm::dvec3 v;
  bool marked = false;
  for (int c = 0; c < 3; ++c) {
    if (l[c] == top && !marked) {
      v[c] = std::numeric_limits<double>::infinity();
      marked = true;
    } else {
      v[c] = std::exp(l[c] - top) * dmax;
    }
  }
  return v;
}

glm::dvec3 Integrator::Li(const geometry::Ray& ray, double D, IntegratorCounters& c) const {
  const SpectralSensor& sensor = scene_.sensor();
  glm::dvec3 xyz(0.0);
  int material = -1;
  visit_terms(scene_, ray, c, material,
              [&](const RadianceTerm& t, double weight, bool alone, const spectral::SigmoidPolynomial* rho) {
                ++c.spectral;
                if (alone) // weight 1 (1 * x is x, bit for bit)
                  xyz = weight * sensor.observe(t, D);
                else
                  xyz += weight * (rho ? sensor.observe_reflected(t, *rho, D) : sensor.observe(t, D));
              });
  if (!finite(xyz)) return recompute_in_logs(*this, scene_, ray, D);
  return xyz;
}

void Integrator::Li(const glm::dvec3& origin, std::span<const glm::dvec3> directions,
                    std::span<const double> D, std::span<glm::dvec3> xyz, IntegratorCounters& c,
                    BatchScratch& b) const {
  if (li_lean(origin, directions, D, xyz, c, b)) return;
  const SpectralSensor& sensor = scene_.sensor();
  const ShadingModel& shading = scene_.shading();
  const size_t n = directions.size();
  b.hits.resize(n);
  c.primary += n;
  scene_.geometry().intersect(origin, directions, std::span<geometry::Hit>(b.hits.data(), n));
  const size_t nl = shading.lights.size();
  b.shadow.resize(nl);
  b.blocked.resize(nl);
  for (std::vector<glm::dvec3>& o : b.shadow)
    o.clear();
  b.lit.clear();
  b.first.clear();
  // The hits' materials, and the base colours' reflectances of those that have one: their
  // texture lookups, then their table lookups, each hit's independent of the others' (so
  // that their loads overlap, rather than each waiting at the head of its hit's shading).
  b.material.resize(n);
  b.rho.resize(n);
  b.colour_hit.clear();
  b.colour.clear();
  const std::vector<PreparedMaterial>& materials = shading.materials;
  for (size_t i = 0; i < n; ++i) {
    const geometry::Hit& hit = b.hits[i];
    if (!hit.hit) continue;
    const int mi = scene_.material_at(hit);
    b.material[i] = mi;
    const PreparedMaterial& m = materials[size_t(mi)];
    if (m.per_hit_reflectance) {
      b.colour_hit.push_back(std::uint32_t(i));
      b.colour.push_back(m.base.at(hit));
    }
  }
  if (!b.colour_hit.empty()) {
    const spectral::RgbToSpectrumTable& table = spectral::RgbToSpectrumTable::shared();
    for (size_t k = 0; k < b.colour_hit.size(); ++k)
      b.rho[b.colour_hit[k]] = table.lookup(b.colour[k]);
  }
  // shade_hit per ray, as visit_terms: the terms that count as they are (the emission before
  // the lights, the order visit_terms sums them in) and the lit lights kept (their shadow
  // rays traced together below), then all observed by term (observe_batch) and summed in
  // that order.
  for (size_t i = 0; i < n; ++i) {
    xyz[i] = glm::dvec3(0.0);
    shade_hit(
        scene_, origin, b.hits[i], b.material[i], &b.rho[i],
        [&](const RadianceTerm& t, double weight, bool alone, const spectral::SigmoidPolynomial* rho) {
          // (The sample's first term, so assigned; weight 1 alone: 1 * x is x, bit for bit.)
          ++c.spectral;
          if (rho)
            xyz[i] = weight * sensor.observe_reflected(t, *rho, D[i]);
          else
            b.first.push_back({std::uint32_t(i), alone, &t, weight});
        },
        [&](size_t l, const RadianceTerm& t, double cos_theta, const spectral::SigmoidPolynomial* rho,
            const glm::dvec3& from) {
          // Written field by field into the vector's own element: a Lit built on the stack and
          // copied stalls on store forwarding (its 16-byte copies span the 8-byte stores).
          BatchScratch::Lit& lit = b.lit.emplace_back();
          lit.sample = std::uint32_t(i);
          lit.light = std::uint32_t(l);
          lit.ray = std::uint32_t(b.shadow[l].size());
          lit.term = &t;
          lit.weight = cos_theta;
          lit.textured = rho != nullptr;
          if (rho) lit.rho = *rho;
          b.shadow[l].push_back(from);
        });
  }
  // Each light's shadow rays share its direction: traced together (one packet loop per
  // light), then summed in the lit order above.
  for (size_t l = 0; l < nl; ++l) {
    c.shadow += b.shadow[l].size();
    b.blocked[l].resize(b.shadow[l].size());
    scene_.geometry().occluded(shading.lights[l].to_light, b.shadow[l],
                               std::span<char>(b.blocked[l].data(), b.blocked[l].size()));
  }
  // The observations of the first terms, then of the unblocked lit terms (request r of the
  // first's is r, of lit k the next in lit order), by term.
  b.req_term.clear();
  b.req_d.clear();
  for (const BatchScratch::First& f : b.first) {
    b.req_term.push_back(f.term);
    b.req_d.push_back(D[f.sample]);
  }
  for (const BatchScratch::Lit& l : b.lit)
    if (!l.textured && !b.blocked[l.light][l.ray]) {
      b.req_term.push_back(l.term);
      b.req_d.push_back(D[l.sample]);
    }
  observe_batch(sensor, b);
  b.tex_term.clear();
  b.tex_rho.clear();
  b.tex_d.clear();
  for (const BatchScratch::Lit& l : b.lit)
    if (l.textured && !b.blocked[l.light][l.ray]) {
      b.tex_term.push_back(l.term);
      b.tex_rho.push_back(l.rho);
      b.tex_d.push_back(D[l.sample]);
    }
  observe_textured(sensor, b);
  size_t r = 0, tr = 0;
  for (const BatchScratch::First& f : b.first) {
    const glm::dvec3& v = b.group_xyz[b.req_slot[r++]];
    xyz[f.sample] = f.alone ? v : f.weight * v;
  }
  for (size_t k = 0; k < b.lit.size(); ++k) {
    if (b.blocked[b.lit[k].light][b.lit[k].ray]) continue;
    const BatchScratch::Lit& l = b.lit[k];
    ++c.spectral;
    xyz[l.sample] +=
        l.weight * (l.textured ? b.tex_group_xyz[b.tex_slot[tr++]] : b.group_xyz[b.req_slot[r++]]);
  }
  for (size_t i = 0; i < n; ++i)
    if (!finite(xyz[i]))
      xyz[i] = recompute_in_logs(*this, scene_,
                                 {origin, directions[i], 0.0, std::numeric_limits<double>::infinity()}, D[i]);
}

ShadedRay Integrator::shade(const geometry::Ray& ray, IntegratorCounters& c) const {
  ShadedRay s;
  s.hit = visit_terms(
      scene_, ray, c, s.material,
      [&](const RadianceTerm& t, double weight, bool, const spectral::SigmoidPolynomial* rho) {
        s.terms.push_back({&t, weight, rho != nullptr, rho ? *rho : spectral::SigmoidPolynomial{}});
      });
  return s;
}

geometry::Hit Integrator::first_hit(const geometry::Ray& ray, IntegratorCounters& c) const {
  ++c.aov;
  return scene_.geometry().intersect(ray);
}

void Integrator::first_hits(const glm::dvec3& origin, std::span<const glm::dvec3> directions,
                            std::span<geometry::Hit> hits, IntegratorCounters& c) const {
  c.aov += directions.size();
  scene_.geometry().intersect(origin, directions, hits);
}

} // namespace relray::render
