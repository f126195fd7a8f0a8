#include "relray/render/ray_batch.h"

#include "relray/scene/limits.h"

#include <cmath>
#include <limits>

namespace relray::render {

namespace {

bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

} // namespace

std::vector<std::string> RayTracer::scene_overrides() {
  // Direct quadrature of every smooth term on the finest node grid the loader accepts (the
  // closed forms below are then built on that grid).
  return {"render.spectral.method=\"exact\"",
          "render.spectral.samples=" + std::to_string(scene::kMaxSpectralSamples)};
}

RayTracer::RayTracer(const PreparedScene& scene, const relativity::Velocity& velocity,
                     std::vector<double> wavelengths_nm)
    : scene_(scene), velocity_(velocity), aberration_(velocity), wavelengths_(std::move(wavelengths_nm)) {
  const SpectralSensor& sensor = scene.sensor();
  const double d_hi = std::exp(std::abs(velocity.rapidity()));
  auto bind = [&](const RadianceTerm& t) {
    if (!t.smooth || fast_.count(&t)) return;
    ++smooth_;
    // The same nodes as the term's direct quadrature (SpectralSensor::observe).
    const spectral::SpectralQuadrature& q = t.nodes > 0 ? sensor.quadrature(t.nodes) : sensor.quadrature();
    // A Planck term builds only the part of its table over the Doppler factors a ray can
    // have, D in [e^-eta, e^eta] (docs/physics.md section 3), stating the bound measured on
    // that part: a few dozen nodes instead of the whole ln T' range (0.2 s of set-up at
    // 4096 nodes, which a short list paid in full). Rounding at the ends is covered by the
    // part's margin and, beyond it, by direct evaluation.
    spectral::ObservationRange range;
    if (std::isfinite(d_hi)) {
      range.part_d_lo = 1.0 / d_hi;
      range.part_d_hi = d_hi;
      range.part_own_bound = true;
    }
    std::unique_ptr<const spectral::Observation> o =
        spectral::make_observation(t.smooth, q, scene.effects(), true, range);
    if (o->is_direct_quadrature()) return; // no closed form: the sensor's own sum
    bound_ = std::max(bound_, o->error_bound());
    ++closed_;
    fast_.emplace(&t, Fast{std::move(o), sensor.observe(t, 1.0)});
  };
  const ShadingModel& m = scene.shading();
  for (const PreparedMaterial& pm : m.materials) {
    bind(pm.emission);
    for (const RadianceTerm& t : pm.per_light)
      bind(t);
  }
  if (m.has_background) bind(m.background);
}

glm::dvec3 RayTracer::observe(const ShadedRay& s, double D) const {
  const SpectralSensor& sensor = scene_.sensor();
  glm::dvec3 xyz(0.0);
  for (const TermContribution& tc : s.terms) {
    if (tc.has_rho) {
      xyz += tc.weight * sensor.observe_reflected(*tc.term, tc.rho, D);
      continue;
    }
    const auto it = fast_.find(tc.term);
    xyz += tc.weight * (it == fast_.end() ? sensor.observe(*tc.term, D)
                        : D == 1.0        ? it->second.at_rest
                                          : it->second.observation->xyz(D));
  }
  if (finite(xyz)) return xyz;
  // Beyond double somewhere on the way: direct quadrature in logarithms, each component
  // exp of its logarithm (inf only where it is beyond double), as query_ray.
  const glm::dvec3 l = observe_terms_log(scene_, s, D);
  return glm::dvec3(std::exp(l.x), std::exp(l.y), std::exp(l.z));
}

RayAnswer RayTracer::answer(const scene::ObserverRay& ray) const {
  // The scene is static: the event's time changes nothing (docs/camera.md). As
  // query_ray: with aberration off the world ray is the observer ray, and D is still that
  // of the observer direction.
  const relativity::Effects& fx = scene_.effects();
  RayAnswer a;
  a.world = fx.aberration ? aberration_.to_world(ray.direction)
                          : relativity::AberratedDirection{ray.direction,
                                                           aberration_.doppler_from_observer(ray.direction)};
  const double D = a.world.doppler;
  const Integrator integrator(scene_);
  IntegratorCounters c;
  const ShadedRay s =
      integrator.shade({ray.position, a.world.direction, 0.0, std::numeric_limits<double>::infinity()}, c);
  a.hit = s.hit.hit;
  a.distance = s.hit.hit ? s.hit.t : 0.0;
  a.object = s.hit.hit ? s.hit.object : -1;
  a.material = s.material;
  a.xyz = observe(s, D);
  a.spectral_radiance.assign(wavelengths_.size(), 0.0);
  a.has_lines = add_observed_spectral_radiance(scene_, s, D, wavelengths_, a.spectral_radiance);
  return a;
}

} // namespace relray::render
