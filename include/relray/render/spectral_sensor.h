// The spectral sensor (relray's counterpart of pbrt's PixelSensor): the CIE colour-matching
// functions and the observer-frame wavelength quadratures that turn a world-frame radiance
// term into observed XYZ at Doppler factor D, and the policy by which it chooses each
// term's wavelength nodes (docs/physics.md section 4).
#pragma once

#include "relray/relativity/effects.h"
#include "relray/scene/scene.h"
#include "relray/spectral/cmf.h"
#include "relray/spectral/quadrature.h"
#include "relray/spectral/quadrature_error.h"
#include "relray/spectral/rgb_upsampling.h"
#include "relray/spectral/spectrum.h"

#include <glm/vec3.hpp>
#include <map>
#include <memory>
#include <span>
#include <utility>
#include <vector>

namespace relray::render {

struct RadianceTerm; // shading.h
struct ShadingModel;

// How the sensor chooses wavelength nodes per term (docs/physics.md section 4).
struct SpectralPolicy {
  int samples = 128;       // render.spectral.samples: the least node count of every term
  double tolerance = 1e-3; // relative quadrature error allowed per term
  int max_samples = 16384; // node counts are raised (N -> 2N - 1) up to this
  double rapidity = 0.0;   // the observer's: the Doppler range checked is [e^-eta, e^eta]
  // When view_d_hi > 0: the Doppler range the camera's own view can see (all its pixels'
  // directions), checked instead of the whole sphere [e^-eta, e^eta]; a render of another
  // observer (other orientation or velocity) falls outside it (render_plan reports that).
  double view_d_lo = 0.0, view_d_hi = 0.0;
  // A sequence job: the largest rapidity of the frames this process renders (<= rapidity),
  // or negative for all of [e^-eta, e^eta]. Node counts are still chosen for `rapidity`
  // (the whole worldline: every job chooses the same), but Planck tables are built only
  // for [e^-part, e^part] (ObservationRange::part_d_lo), so a job's set-up follows its frames.
  double part_rapidity = -1.0;
  // Pixels x spp of a frame: how many samples a term may take, for the choice of a ln D
  // table (spectral::make_observation); 0 (unknown) keeps direct quadrature.
  double expected_samples = 0.0;
};

// The Doppler factors the scene camera's own pixels can see, [lo, hi], for
// SpectralPolicy::view_d_lo and view_d_hi: {1, 1} at rest, {0, 0} (none: check the whole
// sphere) where no film point has a ray.
std::pair<double, double> camera_view_doppler_range(const scene::CameraDesc& camera);

// The spectral sensor: CIE colour-matching functions and the observer-frame wavelength
// quadratures, giving observed tristimulus values (Y in cd/m^2) of a term at Doppler
// factor D. (Not the moving observer: that is camera::Observer.) Each smooth term gets the
// least node count, from render.spectral.samples up, whose computed error bound
// (spectral/quadrature_error.h) over the render's Doppler range is within the tolerance.
class SpectralSensor {
public:
  // `closed_forms`: spectral method "auto" (exact closed forms per spectrum where they
  // exist) rather than "exact" (direct quadrature of every smooth spectrum).
  SpectralSensor(const spectral::ColorMatchingFunctions& cmf, const SpectralPolicy& policy,
                 const relativity::Effects& fx, bool closed_forms);
  SpectralSensor(const spectral::ColorMatchingFunctions& cmf, int spectral_samples,
                 const relativity::Effects& fx, bool closed_forms)
      : SpectralSensor(cmf, SpectralPolicy{spectral_samples}, fx, closed_forms) {}
  // Bound observations refer to this object's quadratures: not copyable or movable.
  SpectralSensor(const SpectralSensor&) = delete;
  SpectralSensor& operator=(const SpectralSensor&) = delete;
  // Binds every smooth term of the model to its quadrature, once per render (set-up only,
  // not thread-safe: it may build quadratures).
  void bind(ShadingModel& model) const;
  glm::dvec3 observe(const RadianceTerm& t, double D) const;
  // observe(t, D[i]) into out[i] for every i, with the same bits: the term's observation
  // over the whole batch at once (the Planck table's in SIMD lanes: spectral/planck_table.h).
  void observe(const RadianceTerm& t, std::span<const double> D, std::span<glm::dvec3> out) const;
  // ln of observe's X, Y, Z (-inf for zero), finite where they overflow double (an
  // overflowing sample keeps its colour from these: render/integrator.cpp).
  glm::dvec3 observe_log(const RadianceTerm& t, double D) const;
  // A per-hit reflectance rho (a textured glTF base colour, RGB-upsampled) times a lit term
  // of reflectance 1 (t.smooth = E / pi): rho(lambda) t(lambda) observed at D at the term's
  // nodes. Through the term's kernel table over ln D where bind built one and it covers D
  // (spectral/reflected_kernel.h: the sigmoid per node, not the light; within its stated
  // bound, added to the term's), else by direct quadrature (exact for that quadrature).
  // The logarithmic form is always direct quadrature (the rare overflowing sample).
  glm::dvec3 observe_reflected(const RadianceTerm& t, const spectral::SigmoidPolynomial& rho, double D) const;
  // observe_reflected(t, rho[i], D[i]) into out[i] for every i, with the same bits: the
  // kernel table's batch form (ReflectedKernel::xyz) where it covers D[i].
  void observe_reflected(const RadianceTerm& t, std::span<const spectral::SigmoidPolynomial> rho,
                         std::span<const double> D, std::span<glm::dvec3> out) const;
  glm::dvec3 observe_reflected_log(const RadianceTerm& t, const spectral::SigmoidPolynomial& rho,
                                   double D) const;
  // The base quadrature (render.spectral.samples nodes).
  const spectral::SpectralQuadrature& quadrature() const { return *quadratures_.at(policy_.samples); }
  // The quadrature of `nodes` nodes, built on first use (set-up only).
  const spectral::SpectralQuadrature& quadrature(int nodes) const;
  const spectral::ColorMatchingFunctions& cmf() const { return cmf_; }
  const SpectralPolicy& policy() const { return policy_; }

  struct Choice {
    int nodes = 0;
    spectral::QuadratureError error;
    bool within_tolerance = true;
  };
  // The least node count >= max(samples, min_nodes) on the ladder N -> 2N - 1 whose bound
  // over `probes` is within the tolerance (or the largest one, marked not within it).
  Choice choose(const spectral::SmoothSpectrum& s, const std::vector<double>& probes,
                int min_nodes = 0) const;
  // The Doppler factors the render's terms are checked at (spectral::doppler_probes).
  const std::vector<double>& probes() const { return probes_; }
  // K_m sum_j W_j.y s(lambda_j) with the `nodes`-node quadrature: illuminance in lux of an
  // irradiance spectrum, as this sensor would render it.
  double luminous(const spectral::SmoothSpectrum& s, int nodes) const;
  // Its natural logarithm, from the logarithms of the nodes' values (LogSum): finite for a
  // light whose illuminance per unit scale is beyond double's range (a Planck light at a
  // few kelvin: e^-25900 at 1 K), -inf where no node sees light.
  double log_luminous(const spectral::SmoothSpectrum& s, int nodes) const;

private:
  const spectral::ColorMatchingFunctions& cmf_;
  SpectralPolicy policy_;
  mutable std::map<int, std::unique_ptr<const spectral::SpectralQuadrature>> quadratures_;
  relativity::Effects effects_;
  bool closed_forms_;
  std::vector<double> probes_;
};

} // namespace relray::render
