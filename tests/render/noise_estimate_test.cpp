// Issue 9 item 1: the reported Monte Carlo error (relray:relative_noise, Film::relative_noise)
// against the actual error of the same render, measured against a 4096-spp reference of
// the same scene with another seed (docs/outputs.md, "Error estimate"). The estimate is
// built from the spread of each pixel's independent replica means (render.replicas), in
// luminance, so correlated channels (grey scenes: R, G and B move together) are counted
// with their covariance. The replicas make it unbiased whatever the stratification does
// (a per-sample variance overstated the error 1.4-6x, so --target-noise over-rendered).
// Stated: averaged over seeds, reported / actual lies in [0.8, 1.25] for every texture
// scale and spp here, and on the default scene.
#include "relray/camera/observer.h"
#include "relray/camera/projection.h"
#include "relray/render/prepared_scene.h"
#include "relray/render/render_frame.h"
#include "relray/render/renderer.h"
#include "relray/scene/scene_loader.h"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <sstream>
#include <string>

namespace relray::render {
namespace {

// A checkered floor of grey 0.2 and 0.8 squares of side `size`, lit from above and seen
// at a slant, so that the squares' size in pixels changes across the image (from finer
// than a pixel to several pixels for the smallest size).
scene::Scene floor_scene(double size, int spp, std::uint64_t seed) {
  std::ostringstream s;
  s.precision(17);
  s << R"({ "format": "relray-scene/1",
    "camera": { "fov_deg": 50, "resolution": [12, 12], "position": [0, 2, 0], "forward": [0, -0.6, 1] },
    "lights": [ { "type": "directional", "direction_to_light": [0.3, 1, -0.2],
                  "spectrum": { "planck": { "temperature_K": 5000 } }, "illuminance_lux": 1000 } ],
    "materials": { "a": { "type": "lambert", "reflectance": 0.8 }, "b": { "type": "lambert", "reflectance": 0.2 } },
    "objects": [ { "type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "a",
                   "checker": { "size": )"
    << size << R"(, "material": "b" } },
                 { "type": "sphere", "center": [0.5, 0.7, 4], "radius": 0.7, "material": "b" } ],
    "render": { "spp": )"
    << spp << R"(, "seed": )" << seed << R"( } })";
  return scene::load_scene_string(s.str(), "noise.json", ".");
}

std::vector<double> luminance(const Image& im) {
  const auto& r = im.find("R")->data;
  const auto& g = im.find("G")->data;
  const auto& b = im.find("B")->data;
  std::vector<double> y(r.size());
  for (size_t i = 0; i < y.size(); ++i)
    y[i] = 0.2126 * r[i] + 0.7152 * g[i] + 0.0722 * b[i];
  return y;
}

// Reported over actual relative error at `spp`, each as the rms over `seeds` renders of
// scene_at(spp, seed) (seeds 1, 2, ...), the actual one against `ref`'s luminance. The
// reference's own error (1/64 of the variance at 64 spp against 4096) is left in: it only
// makes the actual error look larger, by <= 1 %.
template <class SceneAt>
double reported_over_actual(const SceneAt& scene_at, const std::vector<double>& ref, int spp, int seeds,
                            const char* what) {
  double mean_ref = 0.0;
  for (double v : ref)
    mean_ref += v / double(ref.size());
  double actual2 = 0.0, reported2 = 0.0;
  for (int seed = 1; seed <= seeds; ++seed) {
    const RenderResult r = render(scene_at(spp, std::uint64_t(seed)), RenderSettings{});
    const std::vector<double> y = luminance(r.image);
    double e2 = 0.0;
    for (size_t i = 0; i < y.size(); ++i)
      e2 += (y[i] - ref[i]) * (y[i] - ref[i]) / double(y.size());
    actual2 += e2 / (mean_ref * mean_ref) / seeds;
    EXPECT_GT(r.stats.relative_noise, 0.0);
    reported2 += r.stats.relative_noise * r.stats.relative_noise / seeds;
  }
  const double ratio = std::sqrt(reported2 / actual2);
  std::printf("%s, %d spp: reported %.4g, actual %.4g, ratio %.3g\n", what, spp, std::sqrt(reported2),
              std::sqrt(actual2), ratio);
  return ratio;
}

TEST(NoiseEstimate, ReportedErrorTracksTheActualErrorAcrossSppAndTextureScales) {
  for (double size : {0.01, 0.1, 1.0}) {
    const auto scene_at = [size](int spp, std::uint64_t seed) { return floor_scene(size, spp, seed); };
    const std::vector<double> ref = luminance(render(scene_at(4096, 999), RenderSettings{}).image);
    const std::string what = "checker " + std::to_string(size);
    for (int spp : {4, 16, 64}) {
      const double ratio = reported_over_actual(scene_at, ref, spp, 4, what.c_str());
      EXPECT_GE(ratio, 0.8) << what << " spp " << spp;
      EXPECT_LE(ratio, 1.25) << what << " spp " << spp;
    }
  }
}

// The README's default scene (beta 0.7: aberration, Doppler, the searchlight, spheres,
// boxes, a checker floor, an emitter) at 96x54: the figure --target-noise stops on.
TEST(NoiseEstimate, ReportedErrorIsTheActualErrorOnTheDefaultScene) {
  const auto scene_at = [](int spp, std::uint64_t seed) {
    scene::Scene sc =
        scene::load_scene_file(std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json",
                               {"camera.resolution=[96,54]", "render.spp=" + std::to_string(spp),
                                "render.seed=" + std::to_string(seed)});
    sc.output.aovs.clear();
    return sc;
  };
  const std::vector<double> ref = luminance(render(scene_at(1024, 999), RenderSettings{}).image);
  for (int spp : {4, 16}) {
    const double ratio = reported_over_actual(scene_at, ref, spp, 4, "default scene");
    EXPECT_GE(ratio, 0.8) << spp;
    EXPECT_LE(ratio, 1.25) << spp;
  }
}

// A grey scene, where R, G and B of each sample move together: the variance of the
// luminance is then (sum_k w_k sigma_k)^2, not sum_k w_k^2 sigma_k^2 (which leaves out the
// covariances and reads ~25 % low for grey). The per-sample luminance gets it right:
// check it against the same pixel's RGB standard errors, which for perfectly correlated
// channels (a grey reflectance under one light) give sigma_Y = sum_k w_k sigma_k.
TEST(NoiseEstimate, CorrelatedChannelsAreCountedWithTheirCovariance) {
  Film film(1, 1, {scene::Aov::Stderr});
  PixelEstimate e;
  for (int s = 0; s < 64; ++s) {
    const double k = 1.0 + 0.5 * std::sin(0.7 * s); // one brightness for every channel
    ASSERT_EQ(film.add_sample(e, glm::dvec3(0.9505, 1.0, 1.089) * k), SampleFate::Added);
    film.end_replica(e); // 64 replicas of one sample each
  }
  const glm::dvec3 se = e.standard_error();
  const double correlated = 0.2126 * se.x + 0.7152 * se.y + 0.0722 * se.z;
  const double independent = std::sqrt(0.2126 * 0.2126 * se.x * se.x + 0.7152 * 0.7152 * se.y * se.y +
                                       0.0722 * 0.0722 * se.z * se.z);
  EXPECT_NEAR(std::sqrt(e.luminance_variance()) / correlated, 1.0, 1e-9);
  EXPECT_GT(correlated / independent, 1.2); // the old sum of variances read this much low
}

// The per-pixel figure behind the image's: relative_noise = sqrt(mean stderr.Y^2) / mean Y.
TEST(NoiseEstimate, TheImageFigureIsMadeOfThePerPixelLuminanceErrors) {
  scene::Scene sc = floor_scene(0.1, 8, 3);
  sc.output.aovs = {scene::Aov::Stderr};
  const RenderResult r = render(sc, RenderSettings{});
  const std::vector<double> y = luminance(r.image);
  const auto& se = r.image.find("stderr.Y")->data;
  double mean = 0.0, v = 0.0;
  for (size_t i = 0; i < y.size(); ++i) {
    mean += y[i] / double(y.size());
    v += double(se[i]) * double(se[i]) / double(y.size());
  }
  EXPECT_NEAR(std::sqrt(v) / mean / r.stats.relative_noise, 1.0, 1e-5);
}

// A 1-spp render leaves the noise estimate's arrays out of its film (Film's
// noise_estimate = false): its pixels are those of a film that keeps them, bit for bit,
// its figure is still "none" (-1), and such a film refuses a render of more samples.
TEST(NoiseEstimate, AFilmWithoutTheEstimateHasTheSamePixelsAndRefusesMoreSamples) {
  const scene::Scene sc = floor_scene(0.1, 1, 5);
  const PreparedScene prepared(sc);
  const camera::Observer observer = camera::Observer::from_camera(sc.camera);
  const auto projection = camera::make_projection(sc.camera);
  Film with(sc.camera.width, sc.camera.height, {}),
      without(sc.camera.width, sc.camera.height, {}, scene::OutputColourSpace::Rec709, false);
  EXPECT_TRUE(with.noise_estimate());
  EXPECT_FALSE(without.noise_estimate());
  render_frame(prepared, observer, *projection, with, {1, 5, 1});
  render_frame(prepared, observer, *projection, without, {1, 5, 2});
  EXPECT_THROW(render_frame(prepared, observer, *projection, without, {2, 5, 1}), std::invalid_argument);
  const FilmOutput a = std::move(with).develop(), b = std::move(without).develop();
  EXPECT_EQ(a.relative_noise, -1.0);
  EXPECT_EQ(b.relative_noise, -1.0);
  ASSERT_EQ(a.image.channels.size(), b.image.channels.size());
  double sum = 0.0;
  for (size_t c = 0; c < a.image.channels.size(); ++c) {
    EXPECT_EQ(a.image.channels[c].data, b.image.channels[c].data) << a.image.channels[c].name;
    for (float v : a.image.channels[c].data)
      sum += v;
  }
  EXPECT_GT(sum, 0.0); // a lit image, not two black ones
}

} // namespace
} // namespace relray::render
