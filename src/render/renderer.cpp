#include "relray/render/renderer.h"

#include "relray/render/metadata.h"
#include "relray/render/sampler.h"

#include <stdexcept>

namespace relray::render {

namespace {

void check_stderr_aov(const std::vector<scene::Aov>& aovs, std::uint32_t spp, std::uint32_t replicas,
                      const std::string& scene) {
  for (scene::Aov a : aovs) {
    if (a == scene::Aov::SampleStderr && spp < 2)
      throw std::runtime_error(scene + ": output.aovs: the sample_stderr AOV needs render.spp >= 2");
    if (a == scene::Aov::Stderr && replica_count(spp, replicas) < 2)
      throw std::runtime_error(scene +
                               ": output.aovs: the stderr AOV needs render.spp >= 2 and render.replicas >= "
                               "2 (the error comes from the spread of independent replicas; one has none)");
  }
}

} // namespace

RenderResult render_observer(const PreparedScene& scene, const camera::Observer& observer,
                             const camera::Projection& projection, const std::vector<scene::Aov>& aovs,
                             const FrameOptions& options, bool reproducible) {
  check_stderr_aov(aovs, options.spp, options.replicas, scene.info().display_name);
  // One replica (one sample per pixel, say) has no variance to estimate: the film leaves
  // its arrays out.
  Film film(projection.width(), projection.height(), aovs, scene.info().colorspace,
            replica_count(options.spp, options.replicas) > 1);
  if (!options.spectral_nm.empty()) film.add_spectral_output(options.spectral_nm, scene.cmf());
  for (scene::Aov a : aovs)
    if (scene::is_cryptomatte(a)) {
      std::vector<float> ids;
      for (const std::string& n :
           a == scene::Aov::CryptoObject ? scene.object_names() : scene.material_names())
        ids.push_back(cryptomatte_id(n));
      film.add_cryptomatte(a, std::move(ids), scene.info().cryptomatte_depth);
    }
  RenderResult r;
  r.plan = make_plan(scene, observer, aovs);
  r.stats = render_frame(scene, observer, projection, film, options);
  FilmOutput out = std::move(film).develop();
  r.stats.relative_noise = out.relative_noise;
  r.stats.clamped_values = out.clamped_values;
  r.image = std::move(out.image);
  r.image.attributes = make_metadata(scene, observer, projection, r.plan, r.stats, options, reproducible);
  if (r.stats.partial()) {
    // The samples each pixel of a stopped frame holds (exact integers in float32: spp is
    // at most 2^24, scene/limits.h).
    Channel spp{"spp", std::vector<float>(r.stats.samples_reached.begin(), r.stats.samples_reached.end()),
                true};
    r.image.channels.push_back(std::move(spp));
  }
  if (out.spectral) {
    r.spectral = std::move(out.spectral);
    std::vector<Attribute> layout = std::move(r.spectral->attributes);
    r.spectral->attributes = r.image.attributes;
    r.spectral->attributes.insert(r.spectral->attributes.end(), layout.begin(), layout.end());
  }
  return r;
}

RenderResult render(const scene::Scene& sc, const RenderSettings& settings) {
  // Checked before the (longer) preparation, as the loader would if it could.
  check_stderr_aov(sc.output.aovs, std::uint32_t(sc.render.spp), std::uint32_t(sc.render.replicas),
                   sc.display_name());
  const PreparedScene prepared(sc);
  const camera::Observer observer = camera::Observer::from_camera(sc.camera);
  const std::unique_ptr<const camera::Projection> projection = camera::make_projection(sc.camera);
  FrameOptions options{std::uint32_t(sc.render.spp), sc.render.seed, settings.threads};
  options.replicas = std::uint32_t(sc.render.replicas);
  return render_observer(prepared, observer, *projection, sc.output.aovs, options, settings.reproducible);
}

} // namespace relray::render
