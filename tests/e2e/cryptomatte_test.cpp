// The Cryptomatte AOVs through the real CLI (docs/outputs.md, "Cryptomatte"), read back by
// third-party readers only: oiiotool's --info -v and OpenImageIO's Python binding running
// tests/support/cryptomatte_reference.py, whose MurmurHash3 is its own (not the C library
// relray links). Checked: channel names and types, the cryptomatte/<key>/ metadata and
// manifest against hashes computed in Python, coverage sums, ordering, rank 0 against the
// object_id and material_id AOVs; the same bytes on 1 and 2 threads and on the spectral
// path; a render without Cryptomatte has the same colour and does none of its work.
#include "e2e_util.h"

#include "relray/render/renderer.h"
#include "relray/scene/scene_loader.h"

#include <chrono>
#include <gtest/gtest.h>

namespace relray::e2e {
namespace {

// Five objects (the fourth unnamed: "objects[3]", the fifth with a UTF-8 name), a
// checkered floor of two materials, sky in the top rows.
const std::string kScene = R"({ "format": "relray-scene/1",
  "camera": { "position": [0, 1.2, -5], "forward": [0, -0.12, 1], "up": [0, 1, 0], "fov_deg": 60,
              "resolution": [48, 32], "velocity": { "beta": 0 } },
  "lights": [ { "type": "directional", "direction_to_light": [0.3, 1, -0.4],
                "spectrum": { "planck": { "temperature_K": 5000 } }, "illuminance_lux": 1000 } ],
  "materials": { "tile a": { "type": "lambert", "reflectance": 0.3 },
                 "tile b": { "type": "lambert", "reflectance": 0.7 },
                 "red": { "type": "lambert", "reflectance": 0.5 },
                 "wood": { "type": "lambert", "reflectance": 0.4 },
                 "gl\u00e4nzend": { "type": "lambert", "reflectance": 0.9 } },
  "objects": [
    { "type": "plane", "name": "floor", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "tile a",
      "checker": { "size": 1, "material": "tile b" } },
    { "type": "sphere", "name": "ball", "center": [-1.2, 0.8, 1.5], "radius": 0.8, "material": "red" },
    { "type": "box", "name": "crate", "min": [0.4, 0, 1], "max": [1.4, 1, 2], "material": "wood" },
    { "type": "sphere", "center": [0.1, 0.35, -0.5], "radius": 0.3, "material": "red" },
    { "type": "sphere", "name": "m\u00e4dchen", "center": [2.2, 1.5, 4], "radius": 0.7, "material": "gl\u00e4nzend" } ],
  "render": { "spp": 16, "seed": 3, "spectral": { "samples": 8 } },
  "output": { "exr": "out.exr",
              "aovs": ["object_id", "material_id", "cryptomatte_object", "cryptomatte_material"] } })";

const std::string kReference = std::string(RELRAY_SOURCE_DIR) + "/tests/support/cryptomatte_reference.py";

std::filesystem::path render(const std::string& name, const std::string& args = "",
                             const std::string& scene = kScene) {
  const auto dir = test_dir(name);
  const RunResult r =
      run_relray("render " + write_text(dir / "s.json", scene).string() + " --reproducible -q " + args);
  if (r.exit_code != 0) throw std::runtime_error(r.output);
  return dir / "out.exr";
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  s.replace(s.find(from), from.size(), to);
  return s;
}

TEST(Cryptomatte, OiiotoolListsTheLayersAndTheirMetadata) {
  const auto exr = render("crypto_info");
  const RunResult info = run_command("oiiotool --info -v " + exr.string());
  ASSERT_EQ(info.exit_code, 0) << info.output;
  // 3 RGBA layers per AOV (depth 6), float.
  for (const char* layer : {"CryptoObject", "CryptoMaterial"})
    for (const char* l : {"00", "01", "02"})
      for (const char* c : {".R", ".G", ".B", ".A"})
        EXPECT_NE(info.output.find(std::string(layer) + l + c), std::string::npos) << layer << l << c;
  EXPECT_EQ(info.output.find("CryptoObject03"), std::string::npos);
  EXPECT_EQ(info.output.find("half"), std::string::npos) << info.output;
  // The keys: the first 7 hex digits of the layer names' ids, from the Python reference.
  const RunResult keys = run_command("/usr/bin/python3 " + kReference + " hash CryptoObject CryptoMaterial");
  ASSERT_EQ(keys.exit_code, 0) << keys.output;
  EXPECT_EQ(keys.output, "3ae39a58 3ae39a58\nbe359d67 be359d67\n");
  for (const char* key : {"3ae39a5", "be359d6"})
    for (const char* what : {"name", "hash", "conversion", "manifest"})
      EXPECT_NE(info.output.find(std::string("cryptomatte/") + key + "/" + what), std::string::npos)
          << key << "/" << what << "\n"
          << info.output;
  EXPECT_NE(info.output.find("cryptomatte/3ae39a5/name: \"CryptoObject\""), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("cryptomatte/be359d6/hash: \"MurmurHash3_32\""), std::string::npos);
  EXPECT_NE(info.output.find("cryptomatte/be359d6/conversion: \"uint32_to_float32\""), std::string::npos);
}

TEST(Cryptomatte, PythonReaderChecksIdsManifestsAndCoverage) {
  const auto exr = render("crypto_python");
  const RunResult py = run_command("/usr/bin/python3 " + kReference + " check " + exr.string() + " 16");
  ASSERT_EQ(py.exit_code, 0) << py.output;
  EXPECT_EQ(py.output, "ok\n");
  // Every object and material is in its manifest, the unnamed one as "objects[3]", and the
  // image has partial coverage somewhere (silhouettes: more than one rank).
  const Exr e = read_exr(exr);
  const std::string om = e.spec.get_string_attribute("cryptomatte/3ae39a5/manifest");
  for (const char* n : {"\"floor\"", "\"ball\"", "\"crate\"", "\"objects[3]\"",
                        "\"m\xc3\xa4"
                        "dchen\""})
    EXPECT_NE(om.find(n), std::string::npos) << n << " in " << om;
  const std::string mm = e.spec.get_string_attribute("cryptomatte/be359d6/manifest");
  for (const char* n : {"\"tile a\"", "\"tile b\"", "\"red\"", "\"wood\"", "\"gl\xc3\xa4nzend\""})
    EXPECT_NE(mm.find(n), std::string::npos) << n << " in " << mm;
  int partial = 0, sky = 0;
  for (size_t p = 0; p < e.channels.at("CryptoObject00.G").size(); ++p) {
    const float c0 = e.channels.at("CryptoObject00.G")[p], c1 = e.channels.at("CryptoObject00.A")[p];
    partial += c1 > 0.0f;
    sky += c0 == 0.0f;
    EXPECT_GE(c0, c1);
  }
  EXPECT_GT(partial, 20);
  EXPECT_GT(sky, 48); // the top rows
}

TEST(Cryptomatte, SameBytesOnAnyThreadCountAndOnTheSpectralPath) {
  // The same scene file (its path is in the metadata), written to two files.
  const auto one = render("crypto_threads", "--threads 1");
  const auto two = one.parent_path() / "two.exr";
  const RunResult r2 = run_relray("render " + (one.parent_path() / "s.json").string() +
                                  " --reproducible -q --threads 2 -o " + two.string());
  ASSERT_EQ(r2.exit_code, 0) << r2.output;
  EXPECT_TRUE(read_bytes(one) == read_bytes(two)) << "the bytes differ between 1 and 2 threads";
  // The spectral EXR renders one ray at a time (render_frame's pixel()), through the same
  // film points: the Cryptomatte channels are the same.
  const auto spec = render("crypto_spectral", "--spectral-exr " + (one.parent_path() / "sp.exr").string());
  const Exr a = read_exr(one), b = read_exr(spec);
  for (const auto& [name, v] : a.channels) {
    if (name.rfind("Crypto", 0) == 0) {
      EXPECT_EQ(v, b.channels.at(name)) << name;
    }
  }
}

TEST(Cryptomatte, DepthSetsTheRanks) {
  const auto exr = render("crypto_depth", "--set output.cryptomatte_depth=3");
  const Exr e = read_exr(exr);
  EXPECT_TRUE(e.has("CryptoObject01.A"));
  EXPECT_FALSE(e.has("CryptoObject02.R"));
  // Rank 3 does not exist: layer 01's second pair stays 0.
  for (float v : e.channels.at("CryptoMaterial01.B"))
    EXPECT_EQ(v, 0.0f);
  for (float v : e.channels.at("CryptoMaterial01.A"))
    EXPECT_EQ(v, 0.0f);
  // The first three ranks are those of the depth-6 render.
  const Exr six = read_exr(render("crypto_depth6"));
  for (const char* c : {"CryptoObject00.R", "CryptoObject00.G", "CryptoObject00.B", "CryptoObject00.A",
                        "CryptoObject01.R", "CryptoObject01.G"})
    EXPECT_EQ(e.channels.at(c), six.channels.at(c)) << c;
  // Refused: a depth without a Cryptomatte AOV, and 0 ranks.
  const auto dir = test_dir("crypto_refused");
  const std::string s = write_text(dir / "s.json", kScene).string();
  const RunResult none =
      run_relray("render " + s + " --set 'output.aovs=[\"object_id\"]' --set output.cryptomatte_depth=2");
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.output.find("output.cryptomatte_depth: needs a Cryptomatte AOV in output.aovs"),
            std::string::npos)
      << none.output;
  const RunResult zero = run_relray("render " + s + " --set output.cryptomatte_depth=0");
  EXPECT_EQ(zero.exit_code, 1);
  EXPECT_NE(zero.output.find("expected an integer in [1, 32], got 0"), std::string::npos) << zero.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.exr"));
}

// Without Cryptomatte the colour is the same bytes and the loop does none of its work
// (RenderStats::cryptomatte_samples, the render plan's test hook for it); the time of both
// is printed for the record.
TEST(Cryptomatte, RenderWithoutItIsUnchangedAndPaysNothing) {
  const auto with = render("crypto_with");
  const std::string plain_scene = replaced(kScene, R"(, "cryptomatte_object", "cryptomatte_material")", "");
  const auto without = render("crypto_without", "", plain_scene);
  const Exr a = read_exr(with), b = read_exr(without);
  for (const char* c : {"R", "G", "B", "A", "object_id", "material_id"})
    EXPECT_EQ(a.channels.at(c), b.channels.at(c)) << c;
  EXPECT_FALSE(b.has("CryptoObject00.R"));
  EXPECT_EQ(b.spec.find_attribute("cryptomatte/3ae39a5/manifest"), nullptr);

  auto stats = [](const std::string& json, int spp) {
    scene::Scene sc = scene::load_scene_string(json, "test.json", test_dir("crypto_cost"));
    sc.render.spp = spp;
    sc.camera.width = 192;
    sc.camera.height = 128;
    const auto t0 = std::chrono::steady_clock::now();
    const render::RenderResult r = render::render(sc, render::RenderSettings{});
    return std::make_pair(r.stats,
                          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  };
  for (int spp : {1, 16}) {
    const auto [sw, tw] = stats(kScene, spp);
    const auto [so, to] = stats(plain_scene, spp);
    EXPECT_EQ(so.cryptomatte_samples, 0u);
    EXPECT_EQ(sw.cryptomatte_samples, 192u * 128u * unsigned(spp));
    EXPECT_EQ(sw.primary_rays, so.primary_rays); // no extra rays: the samples' own hits
    EXPECT_EQ(sw.aov_rays, so.aov_rays);
    std::printf("cryptomatte: %d spp at 192x128: %.3f s with, %.3f s without\n", spp, tw, to);
  }
}

} // namespace
} // namespace relray::e2e
