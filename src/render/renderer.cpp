#include "relray/render/renderer.h"

#include "relray/camera/camera.h"
#include "relray/geometry/embree_scene.h"
#include "relray/geometry/fp_mode.h"
#include "relray/relativity/aberration.h"
#include "relray/render/metadata.h"
#include "relray/render/sampler.h"
#include "relray/render/shading.h"
#include "relray/spectral/colour.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <limits>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace relray::render {

namespace {

constexpr int kTile = 16;

// Per-object shading data: the material and, for checkered planes, the plane's frame.
struct ObjectShading {
  int material = -1;
  int checker_material = -1;
  double checker_size = 1.0;
  glm::dvec3 origin{0.0}, u{1, 0, 0}, v{0, 0, 1};
};

std::vector<ObjectShading> prepare_objects(const scene::Scene& sc) {
  std::vector<ObjectShading> out;
  for (const scene::ObjectDesc& o : sc.objects) {
    ObjectShading s;
    s.material = o.material;
    if (o.type == scene::ObjectDesc::Type::Plane && o.checker) {
      s.checker_material = o.checker->material;
      s.checker_size = o.checker->size;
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

int material_at(const ObjectShading& o, const glm::dvec3& p) {
  if (o.checker_material < 0) return o.material;
  const glm::dvec3 q = p - o.origin;
  // Parity of floor(u) + floor(v) computed on doubles (fmod is exact), so that no cast
  // can overflow for far hits or tiny squares; non-finite cells count as even.
  auto odd = [](double x) { return std::isfinite(x) && std::fmod(std::floor(x), 2.0) != 0.0; };
  const bool a = odd(glm::dot(q, o.u) / o.checker_size), b = odd(glm::dot(q, o.v) / o.checker_size);
  return a != b ? o.checker_material : o.material;
}

struct Counters {
  std::uint64_t primary = 0, shadow = 0, aov = 0, nonfinite = 0;
};

// Everything one sample needs, shared read-only by all threads.
struct Integrator {
  const scene::Scene& sc;
  const RenderPlan& plan;
  const camera::Camera& cam;
  const geometry::SceneGeometry& geom;
  const ShadingModel& shading;
  const SpectralSensor& observer;
  const std::vector<ObjectShading>& objects;
  glm::dmat3 xyz_to_rgb;

  relativity::Aberration aberration;

  // World direction and D of an observer-frame direction, as the plan says.
  relativity::AberratedDirection to_world(const glm::dvec3& d_obs) const {
    if (plan.aberrate) return aberration.to_world(d_obs);
    // Aberration off or observer at rest: the world ray is the observer ray; D is still
    // that of the observer direction (docs/physics.md section 3).
    return {d_obs, plan.doppler_factor ? aberration.doppler_from_observer(d_obs) : 1.0};
  }

  glm::dvec3 radiance_xyz(const glm::dvec3& d_obs, Counters& c) const {
    const relativity::AberratedDirection w = to_world(d_obs);
    geometry::Ray ray{sc.camera.position, w.direction, 0.0, std::numeric_limits<double>::infinity()};
    ++c.primary;
    const geometry::Hit hit = geom.intersect(ray);
    if (!hit.hit)
      return shading.has_background ? observer.observe(shading.background, w.doppler) : glm::dvec3(0.0);
    const int mi = material_at(objects[size_t(hit.object)], hit.position);
    const PreparedMaterial& m = shading.materials[size_t(mi)];
    if (m.emitter) return observer.observe(m.emission, w.doppler);
    glm::dvec3 xyz(0.0);
    // Offset shadow-ray origins along the normal by ~64 float ulps of the largest
    // coordinate involved (hit point, ray origin, distance): the rounding of Embree's
    // single-precision hit, independent of the scene's scale.
    const double mag =
        std::max({std::abs(hit.position.x), std::abs(hit.position.y), std::abs(hit.position.z),
                  std::abs(ray.origin.x), std::abs(ray.origin.y), std::abs(ray.origin.z), hit.t});
    const double eps = 64.0 * 0x1.0p-24 * std::max(mag, 1e-30);
    for (size_t l = 0; l < shading.lights.size(); ++l) {
      const double cos_theta = glm::dot(hit.normal, shading.lights[l].to_light);
      if (cos_theta <= 0.0) continue;
      geometry::Ray sray{hit.position + eps * hit.normal, shading.lights[l].to_light, 0.0,
                         std::numeric_limits<double>::infinity()};
      ++c.shadow;
      if (geom.occluded(sray)) continue;
      xyz += cos_theta * observer.observe(m.per_light[l], w.doppler);
    }
    return xyz;
  }
};

float to_float(double v, std::uint64_t& clamped) {
  constexpr double fmax = double(std::numeric_limits<float>::max());
  if (v > fmax) {
    ++clamped;
    return std::numeric_limits<float>::max();
  }
  if (v < -fmax) {
    ++clamped;
    return -std::numeric_limits<float>::max();
  }
  return float(v);
}

constexpr size_t kNoChannel = size_t(-1);

// Per-pixel luminance and variance of its mean, reduced in pixel order after the
// parallel loop so that the estimate is the same on any thread count.
struct PixelNoise {
  std::vector<double> luminance, variance;
};

// Where each output lives in Image::channels; AOVs not asked for are kNoChannel.
struct ChannelLayout {
  size_t r = 0, g = 1, b = 2;
  size_t doppler = kNoChannel, depth = kNoChannel, world_dir = kNoChannel, normal = kNoChannel,
         object_id = kNoChannel, stderr_rgb = kNoChannel;

  ChannelLayout(Image& img, const AovFlags& aovs) {
    const size_t npix = size_t(img.width) * size_t(img.height);
    auto add = [&](std::initializer_list<const char*> names) {
      const size_t first = img.channels.size();
      for (const char* n : names)
        img.channels.push_back(Channel{n, std::vector<float>(npix, 0.0f)});
      return first;
    };
    r = add({"R"});
    g = add({"G"});
    b = add({"B"});
    if (aovs.doppler) doppler = add({"D"});
    if (aovs.depth) depth = add({"Z"});
    if (aovs.world_direction) world_dir = add({"world_dir.X", "world_dir.Y", "world_dir.Z"});
    if (aovs.normal) normal = add({"N.X", "N.Y", "N.Z"});
    if (aovs.object_id) object_id = add({"object_id"});
    if (aovs.stderr_rgb) stderr_rgb = add({"stderr.R", "stderr.G", "stderr.B"});
  }
};

// One pixel: the box-filtered mean of spp samples, its standard error, and the
// pixel-centre AOVs. Writes only this pixel's entries, so tiles can run in any order.
void render_pixel(const Integrator& in, int x, int y, std::uint64_t seed, std::uint32_t spp, Image& img,
                  const ChannelLayout& ch, Counters& c, std::uint64_t& clamped, PixelNoise& noise) {
  const size_t p = size_t(y) * size_t(img.width) + size_t(x);
  auto put = [&](size_t channel, size_t k, double v) {
    img.channels[channel + k].data[p] = to_float(v, clamped);
  };
  const std::uint32_t pattern = std::uint32_t(mix64(seed ^ mix64(p)));
  // Welford's running mean and variance of the sample RGB values.
  glm::dvec3 mean(0.0), m2(0.0);
  std::uint32_t n = 0;
  for (std::uint32_t s = 0; s < spp; ++s) {
    const glm::dvec2 u = cmj_sample(s, spp, pattern);
    const glm::dvec3 rgb = in.xyz_to_rgb * in.radiance_xyz(in.cam.direction(x + u.x, y + u.y), c);
    if (!std::isfinite(rgb.x) || !std::isfinite(rgb.y) || !std::isfinite(rgb.z)) {
      ++c.nonfinite; // dropped from the mean and reported, never written
      continue;
    }
    ++n;
    const glm::dvec3 delta = rgb - mean;
    mean += delta / double(n);
    m2 += delta * (rgb - mean);
  }
  put(ch.r, 0, mean.x);
  put(ch.g, 0, mean.y);
  put(ch.b, 0, mean.z);
  // Luminance (the Rec.709 Y row) and the variance of its pixel mean, for the image's noise
  // estimate; both are exact functions of this pixel's samples.
  const glm::dvec3 yrow(0.2126, 0.7152, 0.0722);
  noise.luminance[p] = glm::dot(yrow, mean);
  noise.variance[p] = n > 1 ? glm::dot(yrow * yrow, m2) / (double(n) * double(n - 1)) : 0.0;
  if (ch.stderr_rgb != kNoChannel) {
    const glm::dvec3 se = n > 1 ? glm::sqrt(m2 / (double(n) * double(n - 1))) : glm::dvec3(0.0);
    for (size_t k = 0; k < 3; ++k)
      put(ch.stderr_rgb, k, se[int(k)]);
  }

  const AovFlags& aovs = in.plan.aovs;
  if (!aovs.needs_centre_ray()) return;
  const glm::dvec3 dc = in.cam.direction(x + 0.5, y + 0.5);
  relativity::AberratedDirection wc = in.to_world(dc);
  // The D AOV is the physical Doppler factor even where the effect switches leave it unused.
  if (!in.plan.doppler_factor) wc.doppler = in.aberration.doppler_from_observer(dc);
  if (ch.doppler != kNoChannel) put(ch.doppler, 0, wc.doppler);
  if (ch.world_dir != kNoChannel)
    for (size_t k = 0; k < 3; ++k)
      put(ch.world_dir, k, wc.direction[int(k)]);
  if (!aovs.needs_centre_trace()) return;
  ++c.aov;
  const geometry::Hit h =
      in.geom.intersect({in.sc.camera.position, wc.direction, 0.0, std::numeric_limits<double>::infinity()});
  // Misses: depth 0, normal 0, object_id -1 (docs/outputs.md).
  if (ch.depth != kNoChannel) put(ch.depth, 0, h.hit ? h.t : 0.0);
  if (ch.normal != kNoChannel)
    for (size_t k = 0; k < 3; ++k)
      put(ch.normal, k, h.hit ? h.normal[int(k)] : 0.0);
  if (ch.object_id != kNoChannel) put(ch.object_id, 0, double(h.object));
}

// The rms standard error of pixel luminance over the mean pixel luminance (the error a
// viewer of the image sees, with the box filter's own sampling). Sums are scaled by the
// brightest pixel so that they cannot overflow; -1 where no estimate exists (spp < 2,
// a black image, or non-finite sums).
double relative_noise(const PixelNoise& noise, std::uint32_t spp) {
  if (spp < 2 || noise.luminance.empty()) return -1.0;
  double peak = 0.0;
  for (double y : noise.luminance)
    peak = std::max(peak, std::abs(y));
  if (!(peak > 0.0) || !std::isfinite(peak)) return -1.0;
  double sum_y = 0.0, sum_var = 0.0;
  for (size_t p = 0; p < noise.luminance.size(); ++p) {
    sum_y += noise.luminance[p] / peak;
    sum_var += noise.variance[p] / peak / peak;
  }
  const double n = double(noise.luminance.size());
  const double r = std::sqrt(sum_var / n) / (sum_y / n);
  return std::isfinite(r) && r >= 0.0 ? r : -1.0;
}

} // namespace

RenderResult render(const scene::Scene& sc, const RenderSettings& settings) {
  RenderResult result;
  result.plan = make_plan(sc);
  const RenderPlan& plan = result.plan;
  if (plan.aovs.stderr_rgb && sc.render.spp < 2)
    throw std::runtime_error((sc.file.empty() ? std::string("scene") : sc.file.string()) +
                             ": output.aovs: the stderr AOV needs render.spp >= 2 (the sample variance is "
                             "undefined for one sample)");

  const spectral::ColorMatchingFunctions cmf = spectral::ColorMatchingFunctions::load_cie1931();
  const SpectralSensor observer(cmf, sc.render.spectral.samples, sc.render.effects,
                          sc.render.spectral.method == "auto");
  ShadingModel shading = prepare_shading(sc, cmf);
  observer.bind(shading);
  const std::unique_ptr<camera::Camera> cam = camera::make_camera(sc.camera);
  const geometry::Device device;
  const geometry::SceneGeometry geom(device, sc);
  const std::vector<ObjectShading> objects = prepare_objects(sc);
  const Integrator in{sc,
                      plan,
                      *cam,
                      geom,
                      shading,
                      observer,
                      objects,
                      spectral::xyz_to_rec709_matrix(),
                      relativity::Aberration(sc.camera.velocity)};

  const int W = cam->width(), H = cam->height();
  Image& img = result.image;
  img.width = W;
  img.height = H;
  const ChannelLayout channels(img, plan.aovs);

  const int tiles_x = (W + kTile - 1) / kTile, tiles_y = (H + kTile - 1) / kTile;
  // More threads than cores only oversubscribe; TBB would refuse the extra workers anyway.
  const int cores = tbb::this_task_arena::max_concurrency();
  const int threads = settings.threads > 0 ? std::min(settings.threads, cores) : cores;
  std::atomic<std::uint64_t> primary{0}, shadow{0}, aov{0}, nonfinite{0}, clamped{0};
  const std::uint32_t spp = std::uint32_t(sc.render.spp);

  const size_t npix = size_t(W) * size_t(H);
  PixelNoise noise{std::vector<double>(npix, 0.0), std::vector<double>(npix, 0.0)};
  const auto t0 = std::chrono::steady_clock::now();
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y), [&](const tbb::blocked_range<int>& r) {
      const geometry::ScopedTraceFpMode fp;
      Counters c;
      std::uint64_t clamp_count = 0;
      for (int tile = r.begin(); tile != r.end(); ++tile) {
        const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
        for (int y = y0; y < std::min(y0 + kTile, H); ++y)
          for (int x = x0; x < std::min(x0 + kTile, W); ++x)
            render_pixel(in, x, y, sc.render.seed, spp, img, channels, c, clamp_count, noise);
      }
      // Integer sums: the totals do not depend on how TBB split the work.
      primary += c.primary;
      shadow += c.shadow;
      aov += c.aov;
      nonfinite += c.nonfinite;
      clamped += clamp_count;
    });
  });
  const auto t1 = std::chrono::steady_clock::now();

  RenderStats& st = result.stats;
  st.primary_rays = primary;
  st.shadow_rays = shadow;
  st.aov_rays = aov;
  st.nonfinite_samples = nonfinite;
  st.clamped_values = clamped;
  st.seconds = std::chrono::duration<double>(t1 - t0).count();
  st.threads = threads;
  st.relative_noise = relative_noise(noise, spp);
  img.attributes = make_metadata(sc, plan, st, settings, *cam);
  return result;
}

} // namespace relray::render
