// Renders of the Duck's encoder variants (scenes/assets/Duck/variants: Draco, quantised,
// meshopt) through the real CLI against the plain Duck's: the same picture to within what
// quantising the vertices and UVs moves (edge pixels of the silhouette, texels at seams).
#include "e2e_util.h"

#include <gtest/gtest.h>

namespace relray::e2e {
namespace {

Exr render_duck(const std::string& name, const std::string& model) {
  const auto dir = test_dir("gltf_variant_" + name);
  write_text(dir / "scene.json", R"({ "format": "relray-scene/1",
    "camera": { "model": "pinhole", "fov_deg": 32, "resolution": [64, 64], "position": [0.15, 0.9, 4.2],
                "forward": [0, 0, -1], "up": [0, 1, 0] },
    "lights": [ { "type": "directional", "direction_to_light": [0.3, 0.5, 1],
                  "spectrum": { "rgb": [1, 1, 1] }, "illuminance_lux": 1000 } ],
    "objects": [ { "type": "gltf", "file": ")" +
                                     model + R"(" } ],
    "render": { "spp": 4, "seed": 7, "spectral": { "samples": 32 } },
    "output": { "exr": "out.exr", "aovs": ["object_id"] } })");
  const RunResult r = run_relray("render " + (dir / "scene.json").string() + " -q");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return read_exr(dir / "out.exr");
}

TEST(GltfCompressionRender, EachVariantRendersLikeThePlainDuck) {
  const std::string assets = std::string(RELRAY_SOURCE_DIR) + "/scenes/assets/Duck/";
  const Exr plain = render_duck("plain", assets + "Duck.gltf");
  double mean = 0.0;
  std::size_t hits = 0;
  for (std::size_t i = 0; i < plain.channels.at("G").size(); ++i) {
    mean += plain.channels.at("G")[i];
    hits += plain.channels.at("object_id")[i] != 0.0f;
  }
  mean /= double(plain.channels.at("G").size());
  // The duck fills a good part of the frame, so the comparison sees it.
  ASSERT_GT(hits, 64u * 64u / 5);
  ASSERT_GT(mean, 0.0);
  for (const char* v : {"Duck_draco.glb", "Duck_quantized.glb", "Duck_quantized_vpn.glb", "Duck_meshopt.glb",
                        "Duck_meshopt_cc.gltf", "Duck_meshopt_khr.glb"}) {
    SCOPED_TRACE(v);
    const Exr e = render_duck(v, assets + "variants/" + v);
    double diff = 0.0;
    std::size_t id_differs = 0;
    for (const char* c : {"R", "G", "B"})
      for (std::size_t i = 0; i < e.channels.at(c).size(); ++i)
        diff += std::abs(double(e.channels.at(c)[i]) - double(plain.channels.at(c)[i]));
    for (std::size_t i = 0; i < e.channels.at("object_id").size(); ++i)
      id_differs += e.channels.at("object_id")[i] != plain.channels.at("object_id")[i];
    diff /= 3.0 * double(e.channels.at("G").size());
    std::printf("[ measured ] %s: mean |difference| %.4g of a mean %.4g (%.2f%%), %zu of %zu pixels hit "
                "differently\n",
                v, diff, mean, 100.0 * diff / mean, id_differs, e.channels.at("G").size());
    EXPECT_LT(diff / mean, 0.02);
    EXPECT_LE(id_differs, 8u);
  }
}

} // namespace
} // namespace relray::e2e
