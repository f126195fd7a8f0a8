// `relray export` (docs/export.md), through the real CLI on real files: the .glb and .gltf
// it writes are read back by independent readers (tinygltf's loader, and Python's json and
// struct for the container), their contents checked (counts, accessor bounds, winding,
// extensions, extras); a relray scene that loads the exported file renders, at rest, the
// same image as the original within noise (`relray diff`, and the image means); bad
// names and unwritable places are one error line, exit 2, and leave no file.
#include "e2e/e2e_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unistd.h>

namespace {

using namespace relray::e2e;
using Json = nlohmann::json;

const std::string kSource = RELRAY_SOURCE_DIR;

std::string q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

tinygltf::Model load_model(const std::filesystem::path& p) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  const bool ok = p.extension() == ".glb" ? loader.LoadBinaryFromFile(&model, &err, &warn, p.string())
                                          : loader.LoadASCIIFromFile(&model, &err, &warn, p.string());
  EXPECT_TRUE(ok) << p << ": " << err;
  EXPECT_TRUE(err.empty()) << err;
  return model;
}

// Accessor `a`'s floats (tightly packed VEC3 floats, as the exporter writes them).
std::vector<float> floats(const tinygltf::Model& m, int a) {
  const tinygltf::Accessor& acc = m.accessors[std::size_t(a)];
  const tinygltf::BufferView& v = m.bufferViews[std::size_t(acc.bufferView)];
  const std::vector<unsigned char>& b = m.buffers[std::size_t(v.buffer)].data;
  EXPECT_EQ(acc.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  std::vector<float> out(acc.count * 3);
  std::memcpy(out.data(), b.data() + v.byteOffset + acc.byteOffset, out.size() * 4);
  return out;
}

std::vector<std::uint32_t> indices(const tinygltf::Model& m, int a) {
  const tinygltf::Accessor& acc = m.accessors[std::size_t(a)];
  const tinygltf::BufferView& v = m.bufferViews[std::size_t(acc.bufferView)];
  EXPECT_EQ(acc.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
  std::vector<std::uint32_t> out(acc.count);
  std::memcpy(out.data(), m.buffers[std::size_t(v.buffer)].data.data() + v.byteOffset + acc.byteOffset,
              out.size() * 4);
  return out;
}

const tinygltf::Node& node_named(const tinygltf::Model& m, const std::string& name) {
  for (const tinygltf::Node& n : m.nodes)
    if (n.name == name) return n;
  throw std::runtime_error("no node " + name);
}

// The round trip's image means: per channel mean and its standard error from stderr.*.
struct Means {
  double mean[3], se[3];
};
Means means(const Exr& e) {
  Means m{};
  const char* ch[3] = {"R", "G", "B"};
  const double n = double(e.width) * double(e.height);
  for (int c = 0; c < 3; ++c) {
    double s = 0, v = 0;
    const std::vector<float>& x = e.channels.at(ch[c]);
    const std::vector<float>& se = e.channels.at(std::string("stderr.") + ch[c]);
    for (std::size_t i = 0; i < x.size(); ++i) {
      s += x[i];
      v += double(se[i]) * se[i];
    }
    m.mean[c] = s / n;
    m.se[c] = std::sqrt(v) / n;
  }
  return m;
}

// Renders `scene` at rest (96x54, 16 spp, stderr AOV) and the scene that loads its export
// (lights, camera and relray extras), then diffs them; returns the diff's output.
std::string round_trip(const std::string& name, const std::filesystem::path& scene, bool moving = false,
                       bool relray_extras = true, int expect_diff = 0) {
  const std::filesystem::path d = test_dir("gltf_export_rt_" + name);
  const std::filesystem::path glb = d / "export.glb", a = d / "original.exr", b = d / "round_trip.exr";
  const RunResult ex = run_relray("export " + q(scene) + " -o " + q(glb));
  EXPECT_EQ(ex.exit_code, 0) << ex.output;
  const RunResult ra =
      run_relray("render " + q(scene) + (moving ? " -q" : " -q --set camera.velocity.beta=0") +
                 " --set 'camera.resolution=[96,54]' --spp 16 "
                 "--seed 1 --set 'output.aovs=[\"stderr\"]' -o " +
                 q(a));
  EXPECT_EQ(ra.exit_code, 0) << ra.output;
  // The background and render settings come from the export's asset.extras.relray.
  const tinygltf::Model m = load_model(glb);
  EXPECT_TRUE(m.asset.extras.Has("relray"));
  const std::string bytes = read_bytes(glb);
  std::uint32_t json_length = 0;
  std::memcpy(&json_length, bytes.data() + 12, 4);
  const Json x = Json::parse(bytes.substr(20, json_length))["asset"]["extras"]["relray"];
  Json rt = {{"format", "relray-scene/1"},
             {"camera", {{"model", x["camera"]["model"]}, {"resolution", {96, 54}}}},
             {"objects",
              {{{"type", "gltf"},
                {"name", "export"},
                {"file", "export.glb"},
                {"lights", true},
                {"camera", "camera"},
                {"relray_extras", relray_extras}}}},
             {"render", {{"spp", 16}, {"seed", 2}}},
             {"output", {{"exr", "round_trip.exr"}, {"aovs", {"stderr"}}}}};
  if (!x["background"].empty()) rt["background"] = x["background"];
  if (x["render"].contains("spectral")) rt["render"]["spectral"] = x["render"]["spectral"];
  // A moving observer: the exported velocity (asset.extras.relray.camera.velocity).
  if (moving) rt["camera"]["velocity"] = x["camera"]["velocity"];
  write_text(d / "round_trip.json", rt.dump(2));
  const RunResult rb = run_relray("render " + q(d / "round_trip.json") + " -q");
  EXPECT_EQ(rb.exit_code, 0) << rb.output;
  const RunResult diff = run_relray("diff " + q(a) + " " + q(b));
  EXPECT_EQ(diff.exit_code, expect_diff) << diff.output;
  if (expect_diff != 0) return diff.output;
  EXPECT_NE(diff.output.find("consistent with noise"), std::string::npos) << diff.output;
  const Means ma = means(read_exr(a)), mb = means(read_exr(b));
  for (int c = 0; c < 3; ++c) {
    const double z = (mb.mean[c] - ma.mean[c]) / std::hypot(ma.se[c], mb.se[c]);
    EXPECT_LT(std::abs(z), 4.0) << "channel " << c << ": " << ma.mean[c] << " vs " << mb.mean[c];
    EXPECT_LT(std::abs(mb.mean[c] - ma.mean[c]), 0.01 * ma.mean[c]) << "channel " << c;
    std::printf("round trip %s channel %d: mean %.6g vs %.6g (rel %.2e), z = %.3f\n", name.c_str(), c,
                ma.mean[c], mb.mean[c], (mb.mean[c] - ma.mean[c]) / ma.mean[c], z);
  }
  return diff.output;
}

// A scene with every kind of object: spheres, a plane without checker, boxes, an inline
// mesh, a glTF object (the Khronos Box, untextured) placed twice with transforms, an
// emitter, rgb and table reflectances, a Rayleigh-Jeans light and an rgb light, a grey
// background.
std::filesystem::path kinds_scene(const std::filesystem::path& d) {
  write_text(d / "refl.csv", "nm,value\n300,0.2\n500,0.7\n900,0.4\n");
  const std::string box = kSource + "/scenes/assets/Box/Box.gltf";
  return write_text(d / "kinds.json", R"({
  "format": "relray-scene/1",
  "camera": { "fov_deg": 70, "resolution": [320, 180], "position": [0.5, 2, -5],
              "forward": [0, -0.3, 1], "up": [0, 1, 0], "velocity": { "beta": 0.5, "direction": [0, 0, 1] } },
  "lights": [
    { "type": "directional", "direction_to_light": [0.5, 1, -0.4],
      "spectrum": { "rayleigh_jeans": { "temperature_K": 6000 } }, "illuminance_lux": 5000 },
    { "type": "directional", "direction_to_light": [-0.6, 0.8, -0.2],
      "spectrum": { "rgb": [1.0, 0.6, 0.3] }, "illuminance_lux": 2000 }
  ],
  "materials": {
    "grey": { "type": "lambert", "reflectance": 0.6 },
    "red": { "type": "lambert", "reflectance": { "rgb": [0.8, 0.2, 0.1] } },
    "table": { "type": "lambert", "reflectance": { "table": { "file": "refl.csv", "extrapolation": "clamp" } } },
    "glow": { "type": "emitter", "spectrum": { "planck": { "temperature_K": 3000 } }, "scale": 1e-4 }
  },
  "objects": [
    { "type": "plane", "name": "floor", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "grey" },
    { "type": "sphere", "name": "ball", "center": [-1.5, 1, 3], "radius": 1, "material": "red" },
    { "type": "sphere", "name": "lamp", "center": [2.2, 0.5, 2], "radius": 0.5, "material": "glow" },
    { "type": "box", "name": "crate", "min": [0.5, 0, 4], "max": [1.5, 1.2, 5], "material": "table" },
    { "type": "mesh", "name": "tri", "vertices": [[-3, 0, 6], [-1, 0, 6], [-2, 2.5, 6.5]],
      "triangles": [[0, 1, 2]], "material": "table" },
    { "type": "gltf", "name": "box a", "file": ")" +
                                          box + R"(", "translate": [0, 0.5, 1.5],
      "rotate": { "axis": [0, 1, 0], "angle_deg": 30 }, "scale": 0.8 },
    { "type": "gltf", "name": "box b", "file": ")" +
                                          box + R"(", "translate": [-2.5, 0.4, 1], "scale": [0.6, 0.8, 0.6] }
  ],
  "background": { "spectrum": { "rgb": [0.2, 0.3, 0.5] }, "scale": 30 },
  "render": { "spp": 4, "spectral": { "samples": 64 } },
  "output": { "exr": "kinds.exr" }
})");
}

TEST(GltfExport, DefaultSceneGlbAndGltfReadBack) {
  const std::filesystem::path d = test_dir("gltf_export_default");
  for (const char* ext : {".glb", ".gltf"}) {
    const std::filesystem::path out = d / (std::string("default") + ext);
    const RunResult r = run_relray("export " + q(kSource + "/scenes/default.json") + " -o " + q(out));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("exported"), std::string::npos) << r.output;
    const tinygltf::Model m = load_model(out);
    // 6 objects, 1 light, the camera; 4 materials; the floor has two primitives (checker).
    EXPECT_EQ(m.nodes.size(), 8u);
    EXPECT_EQ(m.meshes.size(), 6u);
    EXPECT_EQ(m.materials.size(), 4u);
    EXPECT_EQ(m.cameras.size(), 1u);
    EXPECT_EQ(m.scenes.size(), 1u);
    EXPECT_EQ(m.scenes[0].nodes.size(), 8u);
    EXPECT_NE(std::find(m.extensionsUsed.begin(), m.extensionsUsed.end(), "KHR_lights_punctual"),
              m.extensionsUsed.end());
    ASSERT_EQ(m.lights.size(), 1u);
    EXPECT_EQ(m.lights[0].type, "directional");
    EXPECT_DOUBLE_EQ(m.lights[0].intensity, 10000.0);
    EXPECT_NEAR(*std::max_element(m.lights[0].color.begin(), m.lights[0].color.end()), 1.0, 1e-12);
    // A 5800 K light is near white, a little warm: red >= green >= blue.
    EXPECT_GE(m.lights[0].color[0], m.lights[0].color[1]);
    EXPECT_GE(m.lights[0].color[1], m.lights[0].color[2]);
    EXPECT_GT(m.lights[0].color[2], 0.7);

    // The sphere ahead: centre (0, 1, 7), radius 1; bounds within the tolerance, triangles
    // wound counter-clockwise seen from outside, unit normals pointing out.
    const tinygltf::Node& sn = node_named(m, "sphere ahead");
    const tinygltf::Primitive& sp = m.meshes[std::size_t(sn.mesh)].primitives.at(0);
    const tinygltf::Accessor& pos = m.accessors[std::size_t(sp.attributes.at("POSITION"))];
    const double lo[3] = {-1, 0, 6}, hi[3] = {1, 2, 8};
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(pos.minValues[std::size_t(k)], lo[k], 1e-3);
      EXPECT_NEAR(pos.maxValues[std::size_t(k)], hi[k], 1e-3);
    }
    const std::vector<float> p = floats(m, sp.attributes.at("POSITION")),
                             nrm = floats(m, sp.attributes.at("NORMAL"));
    const std::vector<std::uint32_t> idx = indices(m, sp.indices);
    EXPECT_GT(idx.size() / 3, 10000u);
    std::size_t outward = 0;
    double worst = 0.0;
    for (std::size_t t = 0; t < idx.size(); t += 3) {
      double a[3], b[3], c[3], cen[3];
      for (int k = 0; k < 3; ++k) {
        a[k] = p[3 * idx[t] + k];
        b[k] = p[3 * idx[t + 1] + k] - a[k];
        c[k] = p[3 * idx[t + 2] + k] - a[k];
        cen[k] = (3 * a[k] + b[k] + c[k]) / 3.0 - (k == 1 ? 1.0 : k == 2 ? 7.0 : 0.0);
      }
      const double n[3] = {b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2], b[0] * c[1] - b[1] * c[0]};
      outward += n[0] * cen[0] + n[1] * cen[1] + n[2] * cen[2] > 0.0;
      // The triangle's centroid lies inside the sphere by less than the tolerance (5e-4 r).
      worst = std::max(worst, 1.0 - std::sqrt(cen[0] * cen[0] + cen[1] * cen[1] + cen[2] * cen[2]));
    }
    EXPECT_EQ(outward, idx.size() / 3);
    EXPECT_LT(worst, 5e-4);
    for (std::size_t v = 0; v < nrm.size(); v += 3)
      ASSERT_NEAR(std::sqrt(nrm[v] * nrm[v] + nrm[v + 1] * nrm[v + 1] + nrm[v + 2] * nrm[v + 2]), 1.0, 1e-6);

    // The box at +x: 24 vertices with flat normals, 12 triangles, exact bounds.
    const tinygltf::Primitive& bp = m.meshes[std::size_t(node_named(m, "box at +x").mesh)].primitives.at(0);
    const tinygltf::Accessor& bpos = m.accessors[std::size_t(bp.attributes.at("POSITION"))];
    EXPECT_EQ(bpos.count, 24u);
    EXPECT_EQ(m.accessors[std::size_t(bp.indices)].count, 36u);
    EXPECT_EQ(bpos.minValues, (std::vector<double>{2, 0, 5}));
    EXPECT_EQ(bpos.maxValues, (std::vector<double>{4, 2, 7}));

    // The floor: a checker of two materials ("white" and "dark"), a large square.
    const tinygltf::Mesh& floor = m.meshes[std::size_t(node_named(m, "floor").mesh)];
    ASSERT_EQ(floor.primitives.size(), 2u);
    EXPECT_EQ(m.materials[std::size_t(floor.primitives[0].material)].name, "white");
    EXPECT_EQ(m.materials[std::size_t(floor.primitives[1].material)].name, "dark");
    const tinygltf::Accessor& fpos = m.accessors[std::size_t(floor.primitives[0].attributes.at("POSITION"))];
    EXPECT_LE(fpos.minValues[0], -10000.0);
    EXPECT_GE(fpos.maxValues[2], 10000.0);
    EXPECT_EQ(fpos.minValues[1], 0.0);
    EXPECT_EQ(fpos.maxValues[1], 0.0);

    // Materials: grey albedo as equal RGB; the relray material in extras.relray.
    for (const tinygltf::Material& mat : m.materials) {
      ASSERT_TRUE(mat.extras.Has("relray")) << mat.name;
      EXPECT_TRUE(mat.doubleSided);
      if (mat.name == "white") {
        EXPECT_EQ(mat.pbrMetallicRoughness.baseColorFactor, (std::vector<double>{0.8, 0.8, 0.8, 1.0}));
      }
      if (mat.name == "hot") {
        EXPECT_EQ(mat.pbrMetallicRoughness.baseColorFactor, (std::vector<double>{0, 0, 0, 1.0}));
        EXPECT_NEAR(*std::max_element(mat.emissiveFactor.begin(), mat.emissiveFactor.end()), 1.0, 1e-12);
        EXPECT_TRUE(mat.extensions.count("KHR_materials_emissive_strength"));
      }
      if (mat.name == "lines") {
        EXPECT_TRUE(mat.extras.Get("relray").Get("material").Get("reflectance").Has("lines_nm"));
      }
    }

    // The camera: fov 100 degrees across 640 px, so yfov = 2 atan(tan(50 deg) 360 / 640).
    const tinygltf::Node& cn = node_named(m, "camera");
    ASSERT_GE(cn.camera, 0);
    const tinygltf::Camera& cam = m.cameras[std::size_t(cn.camera)];
    EXPECT_EQ(cam.type, "perspective");
    EXPECT_NEAR(cam.perspective.yfov, 2.0 * std::atan(std::tan(50.0 * M_PI / 180.0) * 360.0 / 640.0), 1e-12);
    EXPECT_NEAR(cam.perspective.aspectRatio, 640.0 / 360.0, 1e-12);
    EXPECT_EQ(cn.translation, (std::vector<double>{0, 1.2, 0}));
    // The velocity and camera model are kept in asset.extras.relray.
    const tinygltf::Value& x = m.asset.extras.Get("relray");
    EXPECT_EQ(x.Get("format").Get<std::string>(), "relray-export/1");
    EXPECT_NEAR(x.Get("camera").Get("velocity").Get("rapidity").GetNumberAsDouble(), std::atanh(0.7), 1e-12);
    EXPECT_EQ(x.Get("camera").Get("model").Get<std::string>(), "pinhole");
  }
  // Independent container checks in Python: the GLB header and chunks, and the .gltf as
  // plain JSON with its buffer as a base64 data URI of the stated length.
  const std::string py =
      "import json,struct,base64,sys\n"
      "b=open(sys.argv[1],'rb').read()\n"
      "magic,ver,length=struct.unpack('<III',b[:12])\n"
      "assert magic==0x46546C67 and ver==2 and length==len(b),(magic,ver,length,len(b))\n"
      "jl,jt=struct.unpack('<II',b[12:20]); assert jt==0x4E4F534A and jl%4==0\n"
      "j=json.loads(b[20:20+jl])\n"
      "bl,bt=struct.unpack('<II',b[20+jl:28+jl]); assert bt==0x004E4942\n"
      "assert j['buffers'][0]['byteLength']==bl and 28+jl+bl==len(b)\n"
      "g=json.load(open(sys.argv[2]))\n"
      "u=g['buffers'][0]['uri']; p='data:application/octet-stream;base64,'\n"
      "assert u.startswith(p) and len(base64.b64decode(u[len(p):]))==g['buffers'][0]['byteLength']\n"
      "assert len(g['nodes'])==len(j['nodes'])==8 and g['accessors']==j['accessors']\n"
      "print('ok')\n";
  write_text(d / "check.py", py);
  const RunResult r =
      run_command("python3 " + q(d / "check.py") + " " + q(d / "default.glb") + " " + q(d / "default.gltf"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("ok"), std::string::npos) << r.output;
}

TEST(GltfExport, GltfObjectsAndEveryKindReadBack) {
  const std::filesystem::path d = test_dir("gltf_export_kinds");
  const std::filesystem::path scene = kinds_scene(d);
  const RunResult r = run_relray("export " + q(scene) + " -o " + q(d / "kinds.gltf"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const tinygltf::Model m = load_model(d / "kinds.gltf");
  // 5 objects + the Box's one mesh node per placement (2), 2 lights, the camera.
  EXPECT_EQ(m.nodes.size(), 10u);
  EXPECT_EQ(m.lights.size(), 2u);
  // Each gltf object loaded the Box on its own: two meshes of the same triangles, each
  // placed by a node with its world matrix.
  const tinygltf::Node &a = m.nodes[5], &b = m.nodes[6];
  ASSERT_GE(a.mesh, 0);
  ASSERT_GE(b.mesh, 0);
  EXPECT_EQ(m.accessors[std::size_t(m.meshes[std::size_t(a.mesh)].primitives.at(0).indices)].count,
            m.accessors[std::size_t(m.meshes[std::size_t(b.mesh)].primitives.at(0).indices)].count);
  EXPECT_EQ(a.matrix.size(), 16u);
  EXPECT_NEAR(a.matrix[13], 0.5, 1e-12); // translation y of "box a"
  // The rgb light's colour is its own rgb (divided by its largest component).
  EXPECT_NEAR(m.lights[1].color[1], 0.6, 2e-3);
  EXPECT_NEAR(m.lights[1].color[2], 0.3, 2e-3);
  // The rgb reflectance's base colour is its rgb; the table's file is absolute in extras.
  for (const tinygltf::Material& mat : m.materials) {
    if (mat.name == "red") {
      EXPECT_NEAR(mat.pbrMetallicRoughness.baseColorFactor[0], 0.8, 3e-3);
      EXPECT_NEAR(mat.pbrMetallicRoughness.baseColorFactor[2], 0.1, 3e-3);
    }
    if (mat.name == "table") {
      const std::string f = mat.extras.Get("relray")
                                .Get("material")
                                .Get("reflectance")
                                .Get("table")
                                .Get("file")
                                .Get<std::string>();
      EXPECT_EQ(std::filesystem::path(f), d / "refl.csv");
    }
  }
  // The inline mesh keeps its vertices and has no NORMAL (flat shading, as relray's).
  const tinygltf::Primitive& tp = m.meshes[std::size_t(node_named(m, "tri").mesh)].primitives.at(0);
  EXPECT_FALSE(tp.attributes.count("NORMAL"));
  EXPECT_EQ(m.accessors[std::size_t(tp.attributes.at("POSITION"))].maxValues,
            (std::vector<double>{-1, 2.5, 6.5}));
}

TEST(GltfExport, RoundTripDefaultSceneRendersTheSame) {
  const std::string out = round_trip("default", kSource + "/scenes/default.json");
  std::printf("%s", out.c_str());
}

// At beta = 0.7 the Doppler shift moves every spectrum: the relray extras keep the line
// reflector and the Planck light exact, so the moving round trip agrees too; the glTF
// colours alone (upsampled RGB) do not.
TEST(GltfExport, RoundTripMovingNeedsTheRelraySpectra) {
  std::printf("%s", round_trip("default_moving", kSource + "/scenes/default.json", true).c_str());
  const std::string plain =
      round_trip("default_moving_plain", kSource + "/scenes/default.json", true, false, 1);
  EXPECT_NE(plain.find("DIFFERENT"), std::string::npos) << plain;
}

TEST(GltfExport, RoundTripEveryKindRendersTheSame) {
  const std::filesystem::path d = test_dir("gltf_export_kinds_scene");
  const std::string out = round_trip("kinds", kinds_scene(d));
  std::printf("%s", out.c_str());
}

// glTF objects (the features file with its own lights and camera, Draco- and
// meshopt-compressed Ducks, vertex colours) with their textures embedded as PNG.
TEST(GltfExport, RoundTripGltfObjectsWithTexturesRendersTheSame) {
  const std::string out = round_trip("features", kSource + "/scenes/gltf_features.json");
  std::printf("%s", out.c_str());
  const tinygltf::Model m =
      load_model(std::filesystem::path(RELRAY_TEST_TMP) / "e2e" / "gltf_export_rt_features" / "export.glb");
  EXPECT_FALSE(m.textures.empty());
  for (const tinygltf::Image& im : m.images) {
    EXPECT_EQ(im.mimeType, "image/png");
    EXPECT_GT(im.width, 0) << im.name; // decoded by tinygltf's stb_image
  }
}

TEST(GltfExport, RelrayExtrasAreCheckedLikeTheSceneFile) {
  const std::filesystem::path d = test_dir("gltf_export_bad_extras");
  ASSERT_EQ(run_relray("export " + q(kSource + "/scenes/default.json") + " -o " + q(d / "e.gltf")).exit_code,
            0);
  Json g = Json::parse(read_bytes(d / "e.gltf"));
  g["materials"][0]["extras"]["relray"]["material"]["reflectance"] = 2;
  write_text(d / "bad.gltf", g.dump());
  write_text(d / "s.json", R"({"format": "relray-scene/1", "camera": {"resolution": [8, 8]},
    "objects": [{"type": "gltf", "file": "bad.gltf", "relray_extras": true}]})");
  const RunResult r = run_relray("info " + q(d / "s.json"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("bad.gltf: materials[0].extras.relray.material.reflectance"), std::string::npos)
      << r.output;
  // Without "relray_extras" the extras are not read: the base colour renders.
  write_text(d / "s2.json", R"({"format": "relray-scene/1", "camera": {"resolution": [8, 8]},
    "objects": [{"type": "gltf", "file": "bad.gltf"}]})");
  EXPECT_EQ(run_relray("info " + q(d / "s2.json")).exit_code, 0);
}

TEST(GltfExport, ErrorsAreOneLineAndLeaveNoFile) {
  const std::filesystem::path d = test_dir("gltf_export_errors");
  const std::string scene = q(kSource + "/scenes/default.json");
  // A wrong extension is a command-line error (exit 2); a missing scene or a folder that
  // cannot be written an input or runtime error (exit 1).
  const auto one_line = [](const RunResult& r, const std::string& names) {
    EXPECT_EQ(r.exit_code, names == "scene.obj" ? 2 : 1) << r.output;
    EXPECT_EQ(r.output.rfind("relray: error: ", 0), 0u) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_NE(r.output.find(names), std::string::npos) << r.output;
  };
  one_line(run_relray("export " + scene + " -o " + q(d / "scene.obj")), "scene.obj");
  write_text(d / "file", "x");
  one_line(run_relray("export " + scene + " -o " + q(d / "file" / "x.glb")), "x.glb");
  one_line(run_relray("export " + q(d / "missing.json") + " -o " + q(d / "m.glb")), "missing.json");
  std::filesystem::create_directories(d / "ro");
  std::filesystem::permissions(d / "ro",
                               std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  if (::geteuid() != 0) one_line(run_relray("export " + scene + " -o " + q(d / "ro" / "x.glb")), "x.glb");
  std::filesystem::permissions(d / "ro", std::filesystem::perms::owner_all);
  // Nothing was left behind: only the two files the test made.
  std::size_t entries = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(d)) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 2u); // file, ro, and nothing else
  // A missing -o is a usage error.
  EXPECT_EQ(run_relray("export " + scene).exit_code, 2);
}

} // namespace
