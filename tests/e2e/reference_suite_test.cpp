// The reference suite (scenes/reference, docs/reference-suite.md): every scene rendered
// by the real CLI meets the analytic expectations of scenes/reference/manifest.json, which
// tools/reference-expectations.py computes in Python, independently of relray, within
// tolerances tools/reference-noise.py derived from relray's noise over 40 seeds. The
// manifest's expected images and glTF exports are the files it names (sha256 by
// coreutils' sha256sum), a render today is consistent with the expected image within
// noise (relray diff), and exporting a scene again gives the same glTF bytes.
#include "e2e_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace relray::e2e {
namespace {

TEST(ReferenceSuite, EveryManifestCheckHolds) {
  const std::filesystem::path dir = std::string(RELRAY_SOURCE_DIR) + "/scenes/reference";
  const auto manifest = nlohmann::json::parse(read_bytes(dir / "manifest.json"));
  ASSERT_EQ(manifest.at("format"), "relray-reference-suite/1");
  const auto out = test_dir("reference_suite");
  int checks = 0;
  for (const auto& e : manifest.at("entries")) {
    const std::string scene = e.at("scene");
    const auto exr = out / (scene + ".exr");
    const RunResult r = run_relray("render " + (dir / scene).string() + " --reproducible -o " + exr.string());
    ASSERT_EQ(r.exit_code, 0) << scene << ": " << r.output;
    const Exr img = read_exr(exr);
    for (const auto& c : e.at("checks")) {
      const int i = c.at("pixel")[0], j = c.at("pixel")[1];
      const double R = img.at("R", i, j), G = img.at("G", i, j), B = img.at("B", i, j);
      // Linear Rec.709 (D65) to XYZ.
      const double X = 0.4124564 * R + 0.3575761 * G + 0.1804375 * B;
      const double Y = 0.2126729 * R + 0.7151522 * G + 0.0721750 * B;
      const double Z = 0.0193339 * R + 0.1191920 * G + 0.9503041 * B;
      const std::string q = c.at("quantity");
      const double got = q == "Y"   ? Y
                         : q == "x" ? X / (X + Y + Z)
                         : q == "y" ? Y / (X + Y + Z)
                                    : img.at("doppler.D", i, j);
      const double want = c.at("expected");
      if (c.contains("rel_tol"))
        EXPECT_NEAR(got, want, double(c.at("rel_tol")) * std::abs(want))
            << scene << " " << q << ": " << c.at("why");
      else
        EXPECT_NEAR(got, want, double(c.at("abs_tol"))) << scene << " " << q << ": " << c.at("why");
      ++checks;
    }
  }
  EXPECT_EQ(checks, 32);
}

std::string sha256sum(const std::filesystem::path& p) {
  const RunResult r = run_command("sha256sum " + p.string());
  return r.exit_code == 0 ? r.output.substr(0, 64) : "sha256sum failed: " + r.output;
}

TEST(ReferenceSuite, ExpectedImagesAndGltfExportsAreTheFilesTheManifestNames) {
  const std::filesystem::path dir = std::string(RELRAY_SOURCE_DIR) + "/scenes/reference";
  const auto manifest = nlohmann::json::parse(read_bytes(dir / "manifest.json"));
  const auto out = test_dir("reference_suite_files");
  for (const auto& e : manifest.at("entries")) {
    const std::string scene = e.at("scene");
    for (const auto& c : e.at("checks")) {
      EXPECT_TRUE(c.contains("noise_sd")) << scene;
      EXPECT_TRUE(c.contains("model_rel_tol") || c.contains("model_abs_tol")) << scene;
    }
    EXPECT_EQ(e.at("validation").at("failures"), 0) << scene;
    const std::filesystem::path expected = dir / std::string(e.at("expected_image").at("file"));
    EXPECT_EQ(sha256sum(expected), e.at("expected_image").at("sha256")) << expected;
    const std::filesystem::path glb = dir / std::string(e.at("gltf").at("file"));
    EXPECT_EQ(sha256sum(glb), e.at("gltf").at("sha256")) << glb;
    // Exported again today: the same bytes (run tools/reference-noise.py after changing
    // the exporter or a scene).
    const auto again = out / (scene + ".glb");
    const RunResult x = run_relray("export " + (dir / scene).string() + " -o " + again.string());
    ASSERT_EQ(x.exit_code, 0) << x.output;
    EXPECT_EQ(sha256sum(again), e.at("gltf").at("sha256")) << scene << ": the exporter or the scene changed";
    // A render at 16 spp with stderr, against the expected image: within noise.
    const auto mine = out / (scene + ".exr");
    const RunResult r = run_relray(
        "render " + (dir / scene).string() +
        " -q --spp 16 --seed 7 --set 'output.aovs=[\"doppler\",\"stderr\",\"sample_stderr\"]' -o " +
        mine.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const RunResult d = run_relray("diff " + expected.string() + " " + mine.string());
    EXPECT_EQ(d.exit_code, 0) << scene << ": " << d.output;
  }
}

} // namespace
} // namespace relray::e2e
