// glTF files through the real CLI: the files a glTF names (buffers and images confined to
// its folder unless "allow_outside_folder", missing ones named with their resolved path,
// a .bin longer than byteLength read, images decoded only when a material uses them and
// refused before decoding when too large), the asset version, the declared extensions and
// the default scene. Every refusal: exit code 1, one line naming the glTF file and the
// glTF JSON path.
#include "e2e_util.h"
#include "support/gltf_builder.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <zlib.h>

namespace relray::e2e {
namespace {

// A scene placing `model` (relative to the scene's folder); `extra` adds object keys.
std::string scene_for(const std::string& model, const std::string& extra = "") {
  return R"({ "format": "relray-scene/1",
    "camera": { "resolution": [8, 8], "position": [0, 0, -3], "forward": [0, 0, 1], "up": [0, 1, 0] },
    "lights": [ { "type": "directional", "direction_to_light": [0, 0, -1],
                  "spectrum": { "rgb": [1, 1, 1] }, "illuminance_lux": 1000 } ],
    "objects": [ { "type": "gltf", "file": ")" +
         model + "\"" + extra + R"( } ],
    "render": { "spp": 1, "spectral": { "samples": 16 } }, "output": { "exr": "out.exr" } })";
}

relray::test::GltfBuilder triangle() {
  relray::test::GltfBuilder g;
  g.positions = {-1, -1, 0, 1, -1, 0, 0, 1, 0};
  g.uvs = {0, 0, 1, 0, 0, 1};
  g.indices = {0, 1, 2};
  return g;
}

struct ModelRun {
  RunResult r;
  std::filesystem::path dir;
};

// Writes `json` as <dir>/model/model.gltf (with `files` beside it) and renders it.
ModelRun render_model(const std::string& name, const nlohmann::json& json, const std::string& extra = "",
                      const std::string& env = "") {
  ModelRun run;
  run.dir = test_dir(name);
  std::filesystem::create_directories(run.dir / "model");
  write_text(run.dir / "model" / "model.gltf", json.dump());
  write_text(run.dir / "scene.json", scene_for("model/model.gltf", extra));
  run.r = run_command(env + std::string(RELRAY_CLI) + " render " + (run.dir / "scene.json").string() + " -q");
  return run;
}

void expect_refusal(const ModelRun& run, const std::string& where_what) {
  SCOPED_TRACE(run.r.output);
  EXPECT_EQ(run.r.exit_code, 1);
  EXPECT_EQ(std::count(run.r.output.begin(), run.r.output.end(), '\n'), 1);
  EXPECT_NE(run.r.output.find((run.dir / "model" / "model.gltf").string() + ": "), std::string::npos);
  EXPECT_NE(run.r.output.find(where_what), std::string::npos) << "expected: " << where_what;
}

TEST(GltfFiles, BufferUrisOutsideTheModelsFolderAreRefusedUnlessAllowed) {
  const relray::test::GltfBuilder g = triangle();
  const std::string bin = g.buffer();
  for (const char* kind : {"dotdot", "absolute", "symlink"}) {
    SCOPED_TRACE(kind);
    const auto dir = test_dir(std::string("gltf_outside_") + kind);
    std::filesystem::create_directories(dir / "model");
    relray::test::write_bytes(dir / "outside.bin", bin);
    std::string uri = "../outside.bin";
    if (std::string(kind) == "absolute") uri = (dir / "outside.bin").string();
    if (std::string(kind) == "symlink") {
      std::filesystem::create_symlink(dir / "outside.bin", dir / "model" / "link.bin");
      uri = "link.bin";
    }
    write_text(dir / "model" / "model.gltf", g.json(uri).dump());
    write_text(dir / "scene.json", scene_for("model/model.gltf"));
    const ModelRun refused{run_relray("render " + (dir / "scene.json").string() + " -q"), dir};
    expect_refusal(refused, "buffers[0].uri: \"" + uri + "\" lies outside the model's folder");
    EXPECT_NE(refused.r.output.find("allow_outside_folder"), std::string::npos);
    write_text(dir / "scene.json", scene_for("model/model.gltf", R"(, "allow_outside_folder": true)"));
    const RunResult allowed = run_relray("render " + (dir / "scene.json").string() + " -q");
    EXPECT_EQ(allowed.exit_code, 0) << allowed.output;
  }
  // Inside the folder, below it: read.
  const auto dir = test_dir("gltf_below");
  std::filesystem::create_directories(dir / "model" / "data");
  relray::test::write_bytes(dir / "model" / "data" / "in.bin", bin);
  write_text(dir / "model" / "model.gltf", g.json("data/./in.bin").dump());
  write_text(dir / "scene.json", scene_for("model/model.gltf"));
  const RunResult below = run_relray("render " + (dir / "scene.json").string() + " -q");
  EXPECT_EQ(below.exit_code, 0) << below.output;
  // A URI with a scheme is never read.
  expect_refusal(
      render_model("gltf_scheme", g.json("file:///etc/passwd"), R"(, "allow_outside_folder": true)"),
      "buffers[0].uri: \"file:///etc/passwd\": relray reads only files named relative to the model");
}

TEST(GltfFiles, MissingShortAndLongBinFiles) {
  const relray::test::GltfBuilder g = triangle();
  const std::string bin = g.buffer();
  const ModelRun missing = render_model("gltf_missing_bin", g.json("no%20such.bin"));
  expect_refusal(missing, "buffers[0].uri: \"no%20such.bin\" not found (resolved to " +
                              (missing.dir / "model" / "no such.bin").string() + ")");
  // Longer than byteLength: the spec allows it (the buffer is its first byteLength bytes).
  {
    const auto dir = test_dir("gltf_long_bin");
    std::filesystem::create_directories(dir / "model");
    relray::test::write_bytes(dir / "model" / "b.bin", bin + std::string(100, '\x7f'));
    write_text(dir / "model" / "model.gltf", g.json("b.bin").dump());
    write_text(dir / "scene.json", scene_for("model/model.gltf"));
    const RunResult r = run_relray("render " + (dir / "scene.json").string() + " -q");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    // Shorter: refused, naming both sizes.
    relray::test::write_bytes(dir / "model" / "b.bin", bin.substr(0, bin.size() - 4));
    const ModelRun shorter{run_relray("render " + (dir / "scene.json").string() + " -q"), dir};
    expect_refusal(shorter, "buffers[0]: \"b.bin\" (resolved to " + (dir / "model" / "b.bin").string() +
                                ") has " + std::to_string(bin.size() - 4) +
                                " bytes, fewer than the buffer's byteLength " + std::to_string(bin.size()));
  }
}

// A PNG of width x height one-bit grey pixels, all zero, with stored (uncompressed)
// deflate blocks, written byte by byte (PNG spec: signature, IHDR, IDAT, IEND).
std::string big_png(std::uint32_t width, std::uint32_t height) {
  auto be32 = [](std::string& s, std::uint32_t v) {
    for (int k = 3; k >= 0; --k)
      s += char((v >> (8 * k)) & 255);
  };
  auto chunk = [&](std::string& out, const char* type, const std::string& data) {
    be32(out, std::uint32_t(data.size()));
    const std::string td = std::string(type) + data;
    out += td;
    be32(out, std::uint32_t(crc32(0, reinterpret_cast<const Bytef*>(td.data()), uInt(td.size()))));
  };
  std::string out = "\x89PNG\r\n\x1a\n";
  std::string ihdr;
  be32(ihdr, width);
  be32(ihdr, height);
  ihdr += std::string("\x01\x00\x00\x00\x00", 5); // bit depth 1, grey, deflate, filter 0, no interlace
  chunk(out, "IHDR", ihdr);
  const std::string raw(std::size_t(height) * (1 + (width + 7) / 8), '\0'); // filter byte 0 per row
  std::string z = "\x78\x01";
  for (std::size_t at = 0; at < raw.size(); at += 65535) {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - at);
    z += char(at + n == raw.size() ? 1 : 0);
    z += char(n & 255);
    z += char(n >> 8);
    z += char(~n & 255);
    z += char((~n >> 8) & 255);
    z += raw.substr(at, n);
  }
  be32(z, std::uint32_t(adler32(1, reinterpret_cast<const Bytef*>(raw.data()), uInt(raw.size()))));
  chunk(out, "IDAT", z);
  chunk(out, "IEND", "");
  return out;
}

nlohmann::json textured(const std::string& image_uri) {
  relray::test::GltfBuilder g = triangle();
  g.material = {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}, {"metallicFactor", 0}}}};
  nlohmann::json j = g.json();
  j["images"] = nlohmann::json::array({{{"uri", image_uri}}});
  j["textures"] = nlohmann::json::array({{{"source", 0}}});
  return j;
}

TEST(GltfFiles, ImagesAreReadAndDecodedOnlyWhenUsedAndRefusedBeforeDecodingWhenTooLarge) {
  // A missing image that no material uses is never read; a used one is named.
  nlohmann::json unused = triangle().json();
  unused["images"] = nlohmann::json::array({{{"uri", "absent.png"}}});
  EXPECT_EQ(render_model("gltf_unused_image", unused).r.exit_code, 0);
  const ModelRun missing = render_model("gltf_missing_image", textured("absent.png"));
  expect_refusal(missing, "images[0].uri: \"absent.png\" not found (resolved to " +
                              (missing.dir / "model" / "absent.png").string() + ")");
  // 12000 x 12000 (a valid 18 MB PNG): refused from its header, before decoding, whatever
  // the memory.
  {
    const auto dir = test_dir("gltf_huge_png");
    std::filesystem::create_directories(dir / "model");
    relray::test::write_bytes(dir / "model" / "huge.png", big_png(12000, 12000));
    write_text(dir / "model" / "model.gltf", textured("huge.png").dump());
    write_text(dir / "scene.json", scene_for("model/model.gltf"));
    // Under ulimit -v: 1 GiB of address space cannot hold the 1.9 GiB the decode would
    // need, so the refusal comes before it (not under AddressSanitizer, whose shadow
    // memory needs far more address space).
    const ModelRun huge{run_command(std::string(kAsan ? "" : "ulimit -v 1048576; ") + RELRAY_CLI +
                                    " render " + (dir / "scene.json").string() + " -q"),
                        dir};
    expect_refusal(huge,
                   "images[0]: the image 'huge.png' is a 12000x12000 PNG, more than the 8192x8192 texels");
  }
  // 2048 x 2048 under a 20 MB memory limit: its decode needs about 2048^2 x 14 bytes.
  {
    const auto dir = test_dir("gltf_png_memory");
    std::filesystem::create_directories(dir / "model");
    relray::test::write_bytes(dir / "model" / "big.png", big_png(2048, 2048));
    write_text(dir / "model" / "model.gltf", textured("big.png").dump());
    write_text(dir / "scene.json", scene_for("model/model.gltf"));
    const ModelRun low{run_command("RELRAY_MEMORY_LIMIT=20000000 " + std::string(RELRAY_CLI) + " render " +
                                   (dir / "scene.json").string() + " -q"),
                       dir};
    expect_refusal(low,
                   "images[0]: the image 'big.png' (2048x2048, 1 channel of 8 bits) needs about 56.0 MiB to "
                   "decode, more than the");
    EXPECT_NE(low.r.output.find("RELRAY_MEMORY_LIMIT"), std::string::npos) << low.r.output;
    EXPECT_EQ(run_relray("render " + (dir / "scene.json").string() + " -q").exit_code, 0);
  }
}

TEST(GltfFiles, VersionsExtensionsAndTheDefaultSceneAreChecked) {
  const nlohmann::json base = triangle().json();
  auto edited = [&](const std::function<void(nlohmann::json&)>& f) {
    nlohmann::json j = base;
    f(j);
    return j;
  };
  expect_refusal(render_model("gltf_v1", edited([](nlohmann::json& j) { j["asset"]["version"] = "1.0"; })),
                 "asset.version: glTF 1.0 is not supported: relray reads glTF 2.0");
  expect_refusal(render_model("gltf_v3", edited([](nlohmann::json& j) { j["asset"]["version"] = "3.0"; })),
                 "asset.version: glTF 3.0 is not supported: relray reads glTF 2.0");
  expect_refusal(
      render_model("gltf_noversion", edited([](nlohmann::json& j) { j["asset"].erase("version"); })),
      "asset: expected an object with the glTF \"version\"");
  expect_refusal(render_model("gltf_minversion", edited([](nlohmann::json& j) {
                                j["asset"] = {{"version", "2.1"}, {"minVersion", "2.1"}};
                              })),
                 "asset.minVersion: the file needs glTF 2.1 or later: relray reads glTF 2.0");
  const ModelRun later =
      render_model("gltf_v21", edited([](nlohmann::json& j) { j["asset"]["version"] = "2.1"; }));
  EXPECT_EQ(later.r.exit_code, 0) << later.r.output;
  EXPECT_NE(later.r.output.find("glTF 2.1 is read as glTF 2.0"), std::string::npos) << later.r.output;
  expect_refusal(
      render_model("gltf_required", edited([](nlohmann::json& j) {
                     j["extensionsUsed"] = {"KHR_materials_clearcoat", "EXT_frobnicate"};
                     j["extensionsRequired"] = {"EXT_frobnicate"};
                   })),
      "extensionsRequired[0]: the file requires the extension EXT_frobnicate, which relray does not "
      "implement");
  const ModelRun used = render_model(
      "gltf_used", edited([](nlohmann::json& j) {
        j["extensionsUsed"] = {"KHR_materials_clearcoat", "KHR_texture_transform", "EXT_frobnicate"};
      }));
  EXPECT_EQ(used.r.exit_code, 0) << used.r.output;
  EXPECT_NE(used.r.output.find("model.gltf: extensions relray does not implement are ignored (2: "
                               "KHR_materials_clearcoat, EXT_frobnicate)"),
            std::string::npos)
      << used.r.output;
  expect_refusal(render_model("gltf_basisu", edited([](nlohmann::json& j) {
                                j["extensionsUsed"] = j["extensionsRequired"] = {"KHR_texture_basisu"};
                                j["images"] = nlohmann::json::array({{{"uri", "t.ktx2"}}});
                                j["textures"] = nlohmann::json::array(
                                    {{{"extensions", {{"KHR_texture_basisu", {{"source", 0}}}}}}});
                              })),
                 "textures[0]: the file requires KHR_texture_basisu and this texture has only a KTX2 image");
  // Required basisu with a fallback source on every texture: read (the fallback is used).
  const ModelRun basisu =
      render_model("gltf_basisu_ok", edited([](nlohmann::json& j) {
                     j["extensionsUsed"] = j["extensionsRequired"] = {"KHR_texture_basisu"};
                     j["images"] = nlohmann::json::array({{{"uri", "t.ktx2"}}, {{"uri", "t.png"}}});
                     j["textures"] = nlohmann::json::array(
                         {{{"source", 1}, {"extensions", {{"KHR_texture_basisu", {{"source", 0}}}}}}});
                   }));
  EXPECT_EQ(basisu.r.exit_code, 0) << basisu.r.output;
  expect_refusal(render_model("gltf_scene", edited([](nlohmann::json& j) { j["scene"] = 3; })),
                 "scene: scene index 3 out of range (the file has 1 scenes)");
}

TEST(GltfFiles, DecodingRefusalsNameTheExtensionOrTheAccessor) {
  // gltfpack -ce khr's meshopt file with its first stream's header byte made 0xa2 (a
  // version that does not exist), and with that stream cut short.
  const std::string khr =
      read_bytes(std::string(RELRAY_SOURCE_DIR) + "/scenes/assets/Duck/variants/Duck_meshopt_khr.glb");
  std::uint32_t json_len = 0;
  std::memcpy(&json_len, khr.data() + 12, 4); // the JSON chunk's length (little-endian)
  const std::size_t bin = 20 + json_len + 8;
  const nlohmann::json kj = nlohmann::json::parse(khr.substr(20, json_len));
  const nlohmann::json& e = kj["bufferViews"][1]["extensions"]["KHR_meshopt_compression"];
  ASSERT_EQ(khr[bin + e["byteOffset"].get<std::size_t>()], '\xa1');
  for (int variant = 0; variant < 2; ++variant) {
    std::string bad = khr;
    if (variant == 0)
      bad[bin + e["byteOffset"].get<std::size_t>()] = '\xa2';
    else // the stream's last 100 bytes, its tail with them, overwritten by the next stream's start
      bad.replace(bin + e["byteOffset"].get<std::size_t>() + e["byteLength"].get<std::size_t>() - 100, 100,
                  100, '\x55');
    const auto dir = test_dir("gltf_khr_meshopt_" + std::to_string(variant));
    std::filesystem::create_directories(dir / "model");
    relray::test::write_bytes(dir / "model" / "model.glb", bad);
    write_text(dir / "scene.json", scene_for("model/model.glb"));
    const RunResult r = run_relray("render " + (dir / "scene.json").string() + " -q");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_NE(
        r.output.find("model.glb: bufferViews[1].extensions.KHR_meshopt_compression: " +
                      std::string(variant == 0 ? "the attribute bitstream is version 2 (header byte 0xa2), "
                                                 "expected version 0 or 1"
                                               : "the version-1 ATTRIBUTES bitstream does not decode: ")),
        std::string::npos)
        << r.output;
  }
  // A buffer without a URI in a .gltf that uses no meshopt extension.
  nlohmann::json j = triangle().json();
  j["buffers"][0].erase("uri");
  expect_refusal(render_model("gltf_no_uri", j), "buffers[0]: expected a \"uri\"");
  // A normal of unsigned shorts: not a type NORMAL allows.
  j = triangle().json();
  j["accessors"].push_back(
      {{"bufferView", 0}, {"componentType", 5123}, {"normalized", true}, {"count", 3}, {"type", "VEC3"}});
  j["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = j["accessors"].size() - 1;
  expect_refusal(render_model("gltf_normal_type", j),
                 "accessors[3].componentType: expected FLOAT, BYTE normalized, SHORT normalized for "
                 "meshes[0].primitives[0].attributes.NORMAL, got UNSIGNED_SHORT normalized (5123)");
}

TEST(GltfFiles, GltfOneBinaryContainersAreRefusedAsSuch) {
  std::string glb = triangle().glb();
  glb[4] = 1; // container version 1: glTF 1.0's KHR_binary_glTF
  const auto dir = test_dir("gltf_glb_v1");
  std::filesystem::create_directories(dir / "model");
  relray::test::write_bytes(dir / "model" / "model.glb", glb);
  write_text(dir / "scene.json", scene_for("model/model.glb"));
  const RunResult r = run_relray("render " + (dir / "scene.json").string() + " -q");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_NE(r.output.find("model.glb: glTF 1.0 is not supported: relray reads glTF 2.0"), std::string::npos)
      << r.output;
}

} // namespace
} // namespace relray::e2e
