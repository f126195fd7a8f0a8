#include "relray/render/prepared_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/geometric.hpp>
#include <stdexcept>

namespace relray::render {

namespace {

std::vector<ObjectShading> prepare_objects(const scene::Scene& sc) {
  std::vector<ObjectShading> out;
  for (const scene::ObjectDesc& o : sc.objects) {
    ObjectShading s;
    s.material = o.material;
    if (o.type == scene::ObjectDesc::Type::Plane && o.checker) {
      s.checker_material = o.checker->material;
      s.set_checker_size(o.checker->size);
      s.origin = o.point;
      const glm::dvec3 n = glm::normalize(o.normal);
      // The squares follow the two world axes other than the normal's dominant one, in
      // x, y, z order, projected into the plane (docs/scene-format.md): for a y-up floor
      // the cells are floor(x / size) + floor(z / size) measured from `point`.
      const glm::dvec3 an = glm::abs(n);
      const int dominant = an.x >= an.y && an.x >= an.z ? 0 : (an.y >= an.z ? 1 : 2);
      glm::dvec3 e[2];
      for (int i = 0, k = 0; i < 3; ++i)
        if (i != dominant) e[k++] = glm::dvec3(i == 0, i == 1, i == 2);
      s.u = glm::normalize(e[0] - glm::dot(e[0], n) * n);
      const glm::dvec3 v = e[1] - glm::dot(e[1], n) * n - glm::dot(e[1], s.u) * s.u;
      s.v = glm::normalize(v);
    }
    out.push_back(s);
  }
  return out;
}

} // namespace

bool PreparedScene::spectral_bound_covers(const relativity::Velocity& v, const glm::dvec3& forward,
                                          const glm::dvec3& up) const {
  if (!effects_.doppler || v.at_rest()) return true;
  if (view_) { // the camera's own observer, up to rounding
    const glm::dvec3 f = glm::normalize(forward), u = glm::normalize(up - glm::dot(up, f) * f);
    constexpr double kSame = 1e-12;
    return std::abs(v.rapidity() - view_->rapidity) <= kSame * std::max(1.0, view_->rapidity) &&
           glm::dot(v.direction(), view_->direction) > 1.0 - kSame &&
           glm::dot(f, view_->forward) > 1.0 - kSame && glm::dot(u, view_->up) > 1.0 - kSame;
  }
  return v.rapidity() <= sensor_->policy().rapidity * (1.0 + 1e-12);
}

void ObjectShading::set_checker_size(double size) {
  checker_size = size;
  checker_inverse = 0.0;
  // x * 2^-k and x / 2^k are the same real number, each rounded once: the same double, so
  // a power-of-two size multiplies instead of dividing.
  int e = 0;
  if (!(std::isfinite(size) && std::frexp(size, &e) == 0.5)) return;
  const double inverse = std::ldexp(1.0, 1 - e); // size = 2^(e - 1)
  if (std::isfinite(inverse)) checker_inverse = inverse;
}

PreparedScene::PreparedScene(const scene::Scene& sc, double max_rapidity, double job_rapidity)
    : info_{sc.file,
            sc.display_name(),
            sc.file_sha256,
            sc.source_json,
            sc.overrides,
            sc.render.spectral.method,
            sc.render.spectral.samples,
            sc.render.observer,
            sc.output.colorspace,
            sc.output.cryptomatte_depth},
      effects_(sc.render.effects) {
  cmf_ = std::make_unique<const spectral::ColorMatchingFunctions>(
      sc.render.observer == scene::ColourObserver::Cie1964_10deg
          ? spectral::ColorMatchingFunctions::load_cie1964()
          : spectral::ColorMatchingFunctions::load_cie1931());
  // The terms' node counts are chosen for every D an observer at this rapidity can see.
  SpectralPolicy policy;
  policy.samples = sc.render.spectral.samples;
  policy.expected_samples = double(sc.camera.width) * double(sc.camera.height) * double(sc.render.spp);
  policy.rapidity = max_rapidity >= 0.0 ? max_rapidity : sc.camera.velocity.rapidity();
  if (max_rapidity >= 0.0 && job_rapidity >= 0.0) policy.part_rapidity = std::min(job_rapidity, max_rapidity);
  if (max_rapidity < 0.0) {
    // A single frame of the scene camera: only the D its pixels see need the bound (a
    // narrow forward view does not pay for the redshift behind it).
    const auto [lo, hi] = camera_view_doppler_range(sc.camera);
    policy.view_d_lo = lo;
    policy.view_d_hi = hi;
    if (hi > 0.0)
      view_ = View{sc.camera.velocity.rapidity(), sc.camera.velocity.direction(), sc.camera.forward,
                   sc.camera.up};
  }
  sensor_ = std::make_unique<const SpectralSensor>(*cmf_, policy, sc.render.effects,
                                                   sc.render.spectral.method == scene::SpectralMethod::Auto);
  try {
    shading_ = prepare_shading(sc, *sensor_);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(sc.display_name() + ": " + e.what());
  }
  sensor_->bind(shading_);
  for (const scene::MaterialDesc& m : sc.materials)
    material_names_.push_back(m.name);
  for (size_t i = 0; i < sc.objects.size(); ++i)
    object_names_.push_back(sc.objects[i].name.empty() ? "objects[" + std::to_string(i) + "]"
                                                       : sc.objects[i].name);
  device_ = std::make_unique<const geometry::Device>();
  geometry_ = std::make_unique<const geometry::SceneGeometry>(*device_, sc);
  objects_ = prepare_objects(sc);

  // From what was built: a Lambert material with per-light terms, used by an object (as
  // its material or its checker's), makes shadow rays.
  for (const PreparedMaterial& m : shading_.materials) {
    if (!m.emitter) lambert_light_pairs_ += int(m.per_light.size());
    if (m.per_hit_reflectance || m.per_hit_emission || m.emits) uniform_materials_ = false;
  }
  auto lit = [&](int mi) {
    if (mi >= 0 && !shading_.materials[size_t(mi)].emitter &&
        !shading_.materials[size_t(mi)].per_light.empty())
      shadow_rays_ = true;
  };
  for (const ObjectShading& o : objects_)
    for (int mi : {o.material, o.checker_material})
      lit(mi);
  for (const scene::MeshPtr& mesh : sc.meshes) // glTF primitives carry their own materials
    for (const scene::MeshPrimitive& p : mesh->primitives)
      lit(p.material);
}

} // namespace relray::render
