// The fast paths against the slow ones on every scene in scenes/, through the real CLI:
// - Embree packets (the default) against single rays (RELRAY_SINGLE_RAYS=1): the same
//   image to the float tolerance of Embree's packet kernels (below);
// - spectral method "auto" (the Planck table, the power laws, the ln D table, premodulated
//   lines, the per-hit reflectance kernel) against "exact" (direct quadrature everywhere): within the tables'
//   stated bounds. RGB = M XYZ with M the XYZ -> Rec.709 matrix, so |dRGB|_inf <= |M|_inf |dXYZ|_inf <=
//   |M|_inf B |XYZ|_inf <= |M|_inf |M^-1|_inf B |RGB|_inf ~ 5.8 B |RGB|_inf, for B the
//   largest relative error of one term (every term is positive, so a pixel's sum keeps it),
//   plus float32 rounding of both images.
#include "e2e_util.h"
#include "relray/spectral/cmf.h"
#include "relray/spectral/log_doppler_table.h"
#include "relray/spectral/planck_table.h"
#include "relray/spectral/quadrature.h"
#include "relray/spectral/reflected_kernel.h"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>

namespace relray::e2e {
namespace {

namespace fs = std::filesystem;

// The scene files of scenes/ (worldline and profile files are not scenes).
std::vector<fs::path> scene_files() {
  std::vector<fs::path> v;
  for (const auto& e : fs::directory_iterator(fs::path(RELRAY_SOURCE_DIR) / "scenes"))
    if (e.path().extension() == ".json" && read_bytes(e.path()).find("relray-scene/1") != std::string::npos)
      v.push_back(e.path());
  std::sort(v.begin(), v.end());
  return v;
}

Exr render(const fs::path& scene, const fs::path& out, const std::string& prefix, const std::string& extra) {
  const RunResult r =
      run_command(prefix + std::string(RELRAY_CLI) + " render " + scene.string() +
                  " --set 'camera.resolution=[32,16]' --spp 2 --threads 2 " + extra + " -o " + out.string());
  if (r.exit_code != 0) throw std::runtime_error(scene.string() + ": " + r.output);
  return read_exr(out);
}

// Embree's packet kernels round some hit distances differently from its single-ray kernels
// (a few float ulps of t), which moves a hit point by ~1e-7 of its distance and the
// shading (cos theta, a sphere's normal) by about that much relative: the images agree to
// kPacketTolerance of each pixel's largest RGB component, and nearly every pixel is
// bitwise equal (measured: at most 2e-7 on 6 of 512 pixels of the default scene, none on
// five of the seven scenes). Everything that is not traversal (which rays, which lights, the order
// of every sum) is the same code, so a pixel-level change (another object, a shadow)
// would exceed the tolerance by orders of magnitude.
constexpr double kPacketTolerance = 1e-5;

TEST(FastPaths, PacketsAndSingleRaysGiveTheSameImageOnEveryScene) {
  const auto dir = test_dir("packets");
  const auto scenes = scene_files();
  ASSERT_GE(scenes.size(), 5u);
  for (const fs::path& s : scenes) {
    const std::string name = s.stem().string();
    const Exr packets = render(s, dir / (name + "_packets.exr"), "RELRAY_SINGLE_RAYS=0 ", "");
    const Exr single = render(s, dir / (name + "_single.exr"), "RELRAY_SINGLE_RAYS=1 ", "");
    ASSERT_EQ(packets.channels.size(), single.channels.size()) << name;
    const size_t n = packets.channels.at("R").size();
    size_t identical = 0, lit = 0;
    double worst = 0.0;
    for (size_t i = 0; i < n; ++i) {
      double peak = 0.0;
      bool same = true;
      for (const char* ch : {"R", "G", "B"}) {
        peak = std::max(peak, double(std::abs(single.channels.at(ch)[i])));
        same = same && packets.channels.at(ch)[i] == single.channels.at(ch)[i];
      }
      identical += same;
      lit += peak > 0.0;
      for (const char* ch : {"R", "G", "B"}) {
        const double d = std::abs(double(packets.channels.at(ch)[i]) - double(single.channels.at(ch)[i]));
        ASSERT_LE(d, kPacketTolerance * peak) << name << " channel " << ch << " pixel " << i;
        if (peak > 0.0) worst = std::max(worst, d / peak);
      }
    }
    // The AOVs: the centre rays' first hits are traced in packets too, so their distance and
    // normal (Z, N.*) agree to the same tolerance as the shading; what does not depend on
    // traversal (D, ln D, the world direction) and the ids and Cryptomatte of the objects
    // hit are bitwise equal.
    size_t aovs = 0;
    for (const auto& [ch, v] : packets.channels) {
      if (ch == "R" || ch == "G" || ch == "B" || ch == "A" || ch.find("stderr") != std::string::npos)
        continue;
      ++aovs;
      const bool traced = ch == "Z" || ch.rfind("N.", 0) == 0;
      const auto& w = single.channels.at(ch);
      for (size_t i = 0; i < v.size(); ++i) {
        const bool equal = v[i] == w[i] || (std::isnan(v[i]) && std::isnan(w[i]));
        if (traced && !equal) {
          ASSERT_LE(std::abs(double(v[i]) - double(w[i])),
                    kPacketTolerance * std::max(1.0, std::abs(double(w[i]))))
              << name << " " << ch << " " << i;
        } else {
          ASSERT_TRUE(equal) << name << " " << ch << " " << i << ": " << v[i] << " vs " << w[i];
        }
      }
    }
    if (name == "default") {
      EXPECT_GE(aovs, 2u) << "its doppler and depth AOVs are compared";
    }
    EXPECT_GT(lit, 0u) << name << ": a black image would prove nothing";
    EXPECT_GE(double(identical), 0.5 * double(n)) << name;
    std::printf(
        "%s: packets vs single rays: %zu of %zu pixels bitwise equal, worst |dRGB| / |RGB|_inf %.3g\n",
        name.c_str(), identical, n, worst);
  }
}

TEST(FastPaths, SpectralAutoAgreesWithExactWithinTheTableBoundOnEveryScene) {
  const auto cmf = spectral::ColorMatchingFunctions::load(RELRAY_SOURCE_DIR "/data/cie1931_2deg_xyz_1nm.csv");
  // The largest table bound over the node ladder the scenes use (96.. and 128.., N -> 2N-1).
  double bound = 0.0;
  for (int n : {96, 191, 381, 128, 255, 509, 1017})
    bound = std::max(bound, spectral::SpectralQuadrature(cmf, n).planck_table().relative_error_bound());
  // The ln D table's bound (coloured terms) is at most 2 kTarget + kRounding by construction.
  bound = std::max(bound, 2.0 * spectral::LogDopplerTable::kTarget + spectral::LogDopplerTable::kRounding);
  // So is the per-hit reflectance kernel's (textured glTF materials and emission).
  bound = std::max(bound, 2.0 * spectral::ReflectedKernel::kTarget + spectral::ReflectedKernel::kRounding);
  ASSERT_LE(bound, 1e-5);
  const double tol = 5.8 * bound + 4.0 * 0x1.0p-24;
  const auto dir = test_dir("spectral_fast");
  for (const fs::path& s : scene_files()) {
    const std::string name = s.stem().string();
    const Exr fast = render(s, dir / (name + "_auto.exr"), "", "--set render.spectral.method=auto");
    const Exr exact = render(s, dir / (name + "_exact.exr"), "", "--set render.spectral.method=exact");
    EXPECT_EQ(exact.spec.get_string_attribute("relray:spectral_method"), "exact");
    const size_t n = fast.channels.at("R").size();
    double worst = 0.0;
    for (size_t i = 0; i < n; ++i) {
      double peak = 0.0;
      for (const char* ch : {"R", "G", "B"})
        peak = std::max(peak, double(std::abs(exact.channels.at(ch)[i])));
      for (const char* ch : {"R", "G", "B"}) {
        const double d = std::abs(double(fast.channels.at(ch)[i]) - double(exact.channels.at(ch)[i]));
        ASSERT_LE(d, tol * peak + 1e-38) << name << " channel " << ch << " pixel " << i;
        if (peak > 0.0) worst = std::max(worst, d / peak);
      }
    }
    std::printf("%s: auto vs exact, worst |dRGB| / |RGB|_inf %.3g (allowed %.3g)\n", name.c_str(), worst,
                tol);
  }
}

// The textured scenes at a size where the per-hit reflectance kernel pays (at 32 x 16 its
// build would cost more than the frame's direct sums, so the test above sees direct
// quadrature there), moving and at rest: auto, which then uses the kernel for every
// textured term (named in the metadata), against exact within the kernel's bound.
TEST(FastPaths, PerHitReflectanceKernelAgreesWithExactOnTheTexturedScenes) {
  const double tol = 5.8 * (2.0 * spectral::ReflectedKernel::kTarget + spectral::ReflectedKernel::kRounding) +
                     4.0 * 0x1.0p-24;
  const auto dir = test_dir("spectral_kernel");
  for (const char* scene : {"duck", "gltf_features"})
    for (const std::string v : {"--set camera.velocity.beta=0", "--set camera.velocity.beta=0.5"}) {
      const fs::path s = fs::path(RELRAY_SOURCE_DIR) / "scenes" / (std::string(scene) + ".json");
      Exr img[2];
      std::string plan;
      int k = 0;
      for (const char* method : {"auto", "exact"}) {
        const fs::path out = dir / (std::string(scene) + "_" + method + ".exr");
        const RunResult r = run_command(std::string(RELRAY_CLI) + " render " + s.string() +
                                        " --set 'camera.resolution=[160,120]' --spp 1 --threads 2 -v " + v +
                                        " --set render.spectral.method=" + method + " -o " + out.string());
        ASSERT_EQ(r.exit_code, 0) << r.output;
        if (k == 0) plan = r.output; // -v: the render plan names each term's method
        img[k++] = read_exr(out);
      }
      const std::string what = std::string(scene) + " " + v;
      EXPECT_NE(plan.find("per-hit reflectance: ln D kernel table"), std::string::npos)
          << what << ": the kernel was not used";
      const size_t n = img[0].channels.at("R").size();
      size_t lit = 0;
      for (size_t i = 0; i < n; ++i) {
        double peak = 0.0;
        for (const char* ch : {"R", "G", "B"})
          peak = std::max(peak, double(std::abs(img[1].channels.at(ch)[i])));
        lit += peak > 0.0;
        for (const char* ch : {"R", "G", "B"})
          ASSERT_LE(std::abs(double(img[0].channels.at(ch)[i]) - double(img[1].channels.at(ch)[i])),
                    tol * peak + 1e-38)
              << what << " channel " << ch << " pixel " << i;
      }
      EXPECT_GT(lit, n / 4) << what;
    }
}

} // namespace
} // namespace relray::e2e
