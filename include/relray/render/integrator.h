// The integrator: the radiance a world-frame ray brings back to the observer (the paper's
// eq. 7-13, docs/physics.md section 3). Li(ray, D) traces the ray in S, shades the hit
// (Lambert with one shadow ray per light, emitters, or the background on a miss) and
// observes the world-frame spectrum at Doppler factor D under the effect switches the
// prepared scene was bound with. It knows nothing of cameras, pixels or observers, so
// tests can call it on rays of their own and packets can later replace its insides.
#pragma once

#include "relray/geometry/ray.h"
#include "relray/render/prepared_scene.h"
#include "relray/spectral/rgb_upsampling.h"

#include <cstdint>
#include <glm/vec3.hpp>
#include <span>
#include <vector>

namespace relray::render {

// Work counters (per thread; summed into the frame's statistics). They are the render
// plan's test hooks: a stage the plan skips leaves its counter at 0.
struct IntegratorCounters {
  std::uint64_t primary = 0, shadow = 0, aov = 0;
  std::uint64_t spectral = 0; // observations of a radiance term (one per emitter hit, lit light, background)
  IntegratorCounters& operator+=(const IntegratorCounters& o) {
    primary += o.primary;
    shadow += o.shadow;
    aov += o.aov;
    spectral += o.spectral;
    return *this;
  }
};

// One world-frame radiance term reaching the ray, with its scalar weight (cos theta of a
// visible light; 1 for an emitter or the background).
struct TermContribution {
  const RadianceTerm* term;
  double weight;
  // A textured glTF Lambert hit: the term is of reflectance 1 and this is the hit's
  // upsampled reflectance, multiplying it (SpectralSensor::observe_reflected).
  bool has_rho = false;
  spectral::SigmoidPolynomial rho;
};

// What a ray sees before observation: its first hit, the material there (-1 on a miss)
// and every radiance term it brings back (an emitter, the visible lights of a Lambert
// surface, or the background). Li observes exactly these terms; `relray trace` also
// evaluates their spectra.
struct ShadedRay {
  geometry::Hit hit;
  int material = -1;
  std::vector<TermContribution> terms;
};

// Per-thread buffers of Integrator::Li over many rays, kept between calls so that the
// render loop allocates only while they grow.
struct BatchScratch {
  // After Li with keep_hits: hits[i] is ray i's first hit (the Cryptomatte AOVs read it).
  // Without, Li may take its lean path (a scene without glTF instances or per-hit colours:
  // the hits in arrays, below) and leave `hits` as it was.
  bool keep_hits = true;
  std::vector<geometry::Hit> hits;
  // The lean path's: the hits (geometry::SceneGeometry::intersect_lean), per light its lit
  // samples (sample, cos theta, the term's id and the observation's slot; the shadow rays
  // are `shadow` and `blocked` below), the samples whose term counts alone (an emitter or
  // the background), and the count of each term id.
  std::vector<double> ht, hpx, hpy, hpz, hnx, hny, hnz;
  std::vector<int> hobject;
  struct LightLits {
    std::vector<std::uint32_t> sample, id, slot;
    std::vector<double> cos;
  };
  std::vector<LightLits> lits;
  std::vector<std::uint32_t> alone_sample, alone_id, alone_slot, id_start;
  // Per light: the shadow rays' origins (all along its direction) and their answers.
  std::vector<std::vector<glm::dvec3>> shadow;
  std::vector<std::vector<char>> blocked;
  struct Lit {
    std::uint32_t sample;
    std::uint32_t light, ray; // the shadow ray: shadow[light][ray]
    const RadianceTerm* term;
    double weight; // texture weight x cos(theta), as visit_terms gives it
    bool textured; // a per-hit reflectance: observe_reflected with rho
    spectral::SigmoidPolynomial rho;
  };
  std::vector<Lit> lit;
  // The samples' first terms (emission or background, without a per-hit colour), observed
  // with the lit terms after the shadow rays: sample, term, weight, whether it is alone.
  struct First {
    std::uint32_t sample;
    bool alone;
    const RadianceTerm* term;
    double weight;
  };
  std::vector<First> first;
  // The batch's observations grouped by term (one SpectralSensor batch call per term):
  // per request its term's group and its place in the gathered arrays.
  std::vector<const RadianceTerm*> req_term, groups;
  std::vector<double> req_d, group_d;
  std::vector<std::uint32_t> req_slot, group_start;
  std::vector<glm::dvec3> group_xyz;
  // Ahead of shading, per hit its material (-1 on a miss) and, where the material has a
  // per-hit base colour, its upsampled reflectance (rho[i]); the hits that have one and
  // their colours.
  std::vector<int> material;
  std::vector<spectral::SigmoidPolynomial> rho;
  std::vector<std::uint32_t> colour_hit;
  std::vector<glm::dvec3> colour;
  // The unblocked textured lit terms, in lit order (term, rho, D), observed by term as
  // req_term is (SpectralSensor::observe_reflected's batch form), each request's result at
  // tex_group_xyz[tex_slot[r]].
  std::vector<const RadianceTerm*> tex_term, tex_groups;
  std::vector<spectral::SigmoidPolynomial> tex_rho, tex_group_rho;
  std::vector<double> tex_d, tex_group_d;
  std::vector<std::uint32_t> tex_slot, tex_group_start;
  std::vector<glm::dvec3> tex_group_xyz;
};

// ln X, ln Y, ln Z of a shaded ray's terms observed at D (each term's
// SpectralSensor::observe_log, weighted and summed per component by spectral::LogSum):
// finite where the XYZ itself overflows double.
glm::dvec3 observe_terms_log(const PreparedScene& scene, const ShadedRay& shaded, double D);

// What a sample whose plain sum is not finite is handed to the film as (docs/outputs.md,
// "Numerical trouble"), from its logarithms: where the XYZ is a double after all (some
// term overflowed only on the way) that XYZ; beyond double its colour in the form
// Film::add_sample clamps as a whole: the largest component +inf (the overflow, counted
// in relray:clamped_samples), the others their ratio to it times DBL_MAX. NaN stays NaN.
glm::dvec3 overflowed_sample(const glm::dvec3& log_xyz);

class Integrator {
public:
  explicit Integrator(const PreparedScene& scene) : scene_(scene) {}
  // XYZ (Y in cd/m^2) arriving along the world ray (its origin is the observer's event,
  // its direction the viewing direction d in S) at Doppler factor D. A sum that is not
  // finite is computed again in logarithms (overflowed_sample).
  glm::dvec3 Li(const geometry::Ray& ray, double D, IntegratorCounters& c) const;
  // xyz[i] = Li(Ray{origin, directions[i]}, D[i]) for every i (primary rays: one origin,
  // the observer's event), the same sums in the same order, with the primary rays and then
  // the shadow rays traced in Embree packets (geometry::SceneGeometry::intersect/occluded
  // over spans). Not always the per-ray Li's bits: Embree's packet traversal rounds a few
  // hit distances a float ulp away from its single-ray traversal, and the shading follows
  // the hit (images within 1e-5 per pixel: tests/e2e/fast_paths_test.cpp).
  void Li(const glm::dvec3& origin, std::span<const glm::dvec3> directions, std::span<const double> D,
          std::span<glm::dvec3> xyz, IntegratorCounters& c, BatchScratch& scratch) const;
  // The terms Li(ray, D) observes, for any D (shading in S does not depend on D).
  ShadedRay shade(const geometry::Ray& ray, IntegratorCounters& c) const;
  // The first hit of a world ray, for AOVs.
  geometry::Hit first_hit(const geometry::Ray& ray, IntegratorCounters& c) const;
  // The same for many rays from one origin (tnear 0, tfar infinite), in Embree packets:
  // hits[i] = first_hit(Ray{origin, directions[i]}).
  void first_hits(const glm::dvec3& origin, std::span<const glm::dvec3> directions,
                  std::span<geometry::Hit> hits, IntegratorCounters& c) const;

private:
  // The batch Li's lean path (integrator_lean.cpp): false, with nothing done, where it does
  // not apply (BatchScratch::keep_hits, glTF instances, per-hit colours, a far origin).
  bool li_lean(const glm::dvec3& origin, std::span<const glm::dvec3> directions, std::span<const double> D,
               std::span<glm::dvec3> xyz, IntegratorCounters& c, BatchScratch& scratch) const;
  const PreparedScene& scene_;
};

} // namespace relray::render
