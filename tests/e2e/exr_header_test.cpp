// The EXR conventions other tools rely on (issue 8 point 4, issue 10 point 4), checked on
// real renders with the OpenEXR library and with a byte-level reading of the header
// written here from the OpenEXR file layout (magic, version, then name\0 type\0 size
// value ... \0): typed vectors and matrices, names of at most 31 bytes and no long-names
// flag, a valid capDate and utcOffset, whiteLuminance, the standard chromaticities, ids
// as UINT-representable values, and a header that does not grow with inline meshes.
#include "e2e_util.h"

#include "relray/util/sha256.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfChromaticitiesAttribute.h>
#include <OpenEXR/ImfDoubleAttribute.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfMatrixAttribute.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfVecAttribute.h>
#include <OpenEXR/ImfVersion.h>
#include <cstdint>
#include <ctime>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <regex>

namespace relray::e2e {
namespace {

struct RawAttribute {
  std::string name, type;
  std::uint32_t size = 0;
};
struct RawHeader {
  std::uint32_t version = 0; // version and flags field
  std::vector<RawAttribute> attributes;
  std::size_t bytes = 0; // through the header's terminating null byte
};

// Reads the header of a single-part scanline file byte by byte.
RawHeader raw_header(const std::filesystem::path& p) {
  const std::string b = read_bytes(p);
  auto u32 = [&](std::size_t at) {
    if (at + 4 > b.size()) throw std::runtime_error("truncated header");
    return std::uint32_t(std::uint8_t(b[at])) | std::uint32_t(std::uint8_t(b[at + 1])) << 8 |
           std::uint32_t(std::uint8_t(b[at + 2])) << 16 | std::uint32_t(std::uint8_t(b[at + 3])) << 24;
  };
  if (u32(0) != 20000630u) throw std::runtime_error("not an OpenEXR file");
  RawHeader h;
  h.version = u32(4);
  std::size_t at = 8;
  auto cstr = [&]() {
    const std::size_t end = b.find('\0', at);
    if (end == std::string::npos) throw std::runtime_error("unterminated name");
    std::string s = b.substr(at, end - at);
    at = end + 1;
    return s;
  };
  for (;;) {
    RawAttribute a;
    a.name = cstr();
    if (a.name.empty()) break;
    a.type = cstr();
    a.size = u32(at);
    at += 4 + a.size;
    h.attributes.push_back(a);
  }
  h.bytes = at;
  return h;
}

const std::string kScene = R"({
  "format": "relray-scene/1",
  "camera": { "fov_deg": 70, "resolution": [24, 16], "position": [0, 1, -5],
              "velocity": { "beta": 0.8, "direction": [0.3, 0.1, 1] } },
  "lights": [ { "type": "directional", "direction_to_light": [0.3, 1, -0.4],
                "spectrum": { "planck": { "temperature_K": 3500 } }, "illuminance_lux": 2000 } ],
  "materials": { "a": { "type": "lambert", "reflectance": 0.7 } },
  "objects": [ { "type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "a" },
               { "type": "sphere", "center": [0, 1, 3], "radius": 1, "material": "a" } ],
  "render": { "spp": 2, "spectral": { "samples": 16 } },
  "output": { "exr": "out.exr",
              "aovs": ["doppler", "log_doppler", "depth", "world_direction", "normal", "object_id", "stderr"] }
})";

TEST(ExrHeader, ConventionsOtherToolsRelyOn) {
  const auto dir = test_dir("exr_header");
  const auto scene = write_text(dir / "s.json", kScene);
  const std::time_t before = std::time(nullptr);
  const RunResult r = run_relray("render " + scene.string() + " -o " + (dir / "out.exr").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::time_t after = std::time(nullptr);

  // No long-names flag, and every attribute and channel name fits 31 bytes.
  const RawHeader raw = raw_header(dir / "out.exr");
  EXPECT_EQ(raw.version & 0xffu, 2u);
  EXPECT_EQ(raw.version & 0x400u, 0u) << "long-names flag set";
  ASSERT_GT(raw.attributes.size(), 30u);
  for (const RawAttribute& a : raw.attributes)
    EXPECT_LE(a.name.size(), 31u) << a.name;
  Imf::InputFile in((dir / "out.exr").c_str());
  EXPECT_FALSE(in.version() & Imf::LONG_NAMES_FLAG);
  const Imf::Header& h = in.header();
  for (auto it = h.channels().begin(); it != h.channels().end(); ++it)
    EXPECT_LE(std::string(it.name()).size(), 31u) << it.name();

  // capDate: local time "YYYY:MM:DD HH:MM:SS" of the render; UTC = local + utcOffset.
  const std::string cap = h.typedAttribute<Imf::StringAttribute>("capDate").value();
  std::smatch m;
  ASSERT_TRUE(std::regex_match(cap, m, std::regex(R"((\d{4}):(\d{2}):(\d{2}) (\d{2}):(\d{2}):(\d{2}))")))
      << cap;
  std::tm t{};
  t.tm_year = std::stoi(m[1]) - 1900;
  t.tm_mon = std::stoi(m[2]) - 1;
  t.tm_mday = std::stoi(m[3]);
  t.tm_hour = std::stoi(m[4]);
  t.tm_min = std::stoi(m[5]);
  t.tm_sec = std::stoi(m[6]);
  EXPECT_TRUE(t.tm_mon >= 0 && t.tm_mon < 12 && t.tm_mday >= 1 && t.tm_mday <= 31 && t.tm_hour < 24 &&
              t.tm_min < 60 && t.tm_sec < 61)
      << cap;
  const double utc = double(timegm(&t)) + h.typedAttribute<Imf::FloatAttribute>("utcOffset").value();
  EXPECT_GE(utc, double(before) - 1.0) << cap;
  EXPECT_LE(utc, double(after) + 1.0) << cap;

  // Absolute pixels: RGB (1, 1, 1) is 1 cd/m^2; Rec.709 primaries and D65 white.
  EXPECT_EQ(h.typedAttribute<Imf::FloatAttribute>("whiteLuminance").value(), 1.0f);
  const Imf::Chromaticities c = h.typedAttribute<Imf::ChromaticitiesAttribute>("chromaticities").value();
  EXPECT_NEAR(c.red.x, 0.64, 1e-6);
  EXPECT_NEAR(c.green.y, 0.60, 1e-6);
  EXPECT_NEAR(c.blue.x, 0.15, 1e-6);
  EXPECT_NEAR(c.white.x, 0.3127, 1e-6);
  EXPECT_NEAR(c.white.y, 0.3290, 1e-6);

  // The velocity as vectors: beta 0.8 along (0.3, 0.1, 1).
  const double len = std::sqrt(0.09 + 0.01 + 1.0);
  const Imath::V3d n(0.3 / len, 0.1 / len, 1.0 / len);
  const Imath::V3d beta = h.typedAttribute<Imf::V3dAttribute>("relray:beta").value();
  const Imath::V3d dir_v = h.typedAttribute<Imf::V3dAttribute>("relray:velocity_direction").value();
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(beta[k], 0.8 * n[k], 1e-15);
    EXPECT_NEAR(dir_v[k], n[k], 1e-15);
  }
  const Imath::V3d pos = h.typedAttribute<Imf::V3dAttribute>("relray:camera_position").value();
  EXPECT_EQ(pos, Imath::V3d(0, 1, -5));
  EXPECT_EQ(h.typedAttribute<Imf::DoubleAttribute>("relray:camera_ct").value(), 0.0);

  // The boost S -> S' is a Lorentz transformation (L^T eta L = eta, signature -+++) that
  // takes the observer's four-velocity gamma (1, beta) to (1, 0, 0, 0).
  const Imath::M44d L = h.typedAttribute<Imf::M44dAttribute>("relray:boost").value();
  const double eta[4] = {-1, 1, 1, 1};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      double s = 0.0;
      for (int k = 0; k < 4; ++k)
        s += L[k][i] * eta[k] * L[k][j];
      EXPECT_NEAR(s, i == j ? eta[i] : 0.0, 1e-12) << i << "," << j;
    }
  const double gamma = 1.0 / std::sqrt(1.0 - 0.64);
  const double u[4] = {gamma, gamma * 0.8 * n.x, gamma * 0.8 * n.y, gamma * 0.8 * n.z};
  for (int i = 0; i < 4; ++i) {
    double s = 0.0;
    for (int k = 0; k < 4; ++k)
      s += L[i][k] * u[k];
    EXPECT_NEAR(s, i == 0 ? 1.0 : 0.0, 1e-12) << i;
  }

  // Camera axes to S' (Imath row vectors): orthonormal rows, forward and up as recorded.
  const Imath::M44d R = h.typedAttribute<Imf::M44dAttribute>("relray:camera_to_frame").value();
  const Imath::V3d fwd = h.typedAttribute<Imf::V3dAttribute>("relray:camera_forward").value();
  const Imath::V3d up = h.typedAttribute<Imf::V3dAttribute>("relray:camera_up").value();
  const Imath::V3d rows[3] = {
      {R[0][0], R[0][1], R[0][2]}, {R[1][0], R[1][1], R[1][2]}, {R[2][0], R[2][1], R[2][2]}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(rows[i].dot(rows[j]), i == j ? 1.0 : 0.0, 1e-15);
  EXPECT_EQ(rows[2], fwd);
  EXPECT_EQ(rows[1], up);
  EXPECT_NEAR((rows[2].cross(rows[1]) - rows[0]).length(), 0.0, 1e-15); // right = forward x up
  EXPECT_EQ(Imath::V3d(0, 0, 1) * R, fwd);

  // object_id: 0 where nothing is hit, index + 1 otherwise (the plane is object 0, the
  // sphere object 1); whole numbers a UINT channel holds.
  const Exr e = read_exr(dir / "out.exr");
  for (const float id : e.channels.at("object_id"))
    EXPECT_TRUE(id == 0.0f || id == 1.0f || id == 2.0f) << id;
  EXPECT_EQ(e.at("object_id", 12, 0), 0.0f); // sky above the horizon
  EXPECT_EQ(e.at("object_id", 0, 15), 1.0f); // floor in the bottom corner
}

TEST(ExrHeader, ReproducibleFilesCarryTheEpochAsTheirDate) {
  const auto dir = test_dir("exr_header_reproducible");
  const auto scene = write_text(dir / "s.json", kScene);
  const RunResult r =
      run_relray("render " + scene.string() + " --reproducible -o " + (dir / "out.exr").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  Imf::InputFile in((dir / "out.exr").c_str());
  EXPECT_EQ(in.header().typedAttribute<Imf::StringAttribute>("capDate").value(), "1970:01:01 00:00:00");
  EXPECT_EQ(in.header().typedAttribute<Imf::FloatAttribute>("utcOffset").value(), 0.0f);
}

// A grid of 2 n^2 triangles over [0, 1]^2 at z = 3, inline.
nlohmann::json grid_mesh(int n, nlohmann::json& vertices, nlohmann::json& triangles) {
  vertices = nlohmann::json::array();
  triangles = nlohmann::json::array();
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      vertices.push_back({double(i) / n - 0.5, double(j) / n, 3.0});
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      triangles.push_back({a, b, d});
      triangles.push_back({a, d, c});
    }
  return {{"type", "mesh"}, {"material", "a"}, {"vertices", vertices}, {"triangles", triangles}};
}

// Issue 10 point 4: a 1M-triangle inline mesh leaves a small header: the mesh arrays are
// summarised by count and SHA-256, and the header has no pretty-printing.
TEST(ExrHeader, InlineMeshesAreSummarisedNotCopied) {
  const auto dir = test_dir("exr_header_mesh");
  nlohmann::json scene = nlohmann::json::parse(kScene);
  nlohmann::json vertices, triangles;
  const int n = 708; // 2 * 708^2 = 1,002,528 triangles
  scene["objects"].push_back(grid_mesh(n, vertices, triangles));
  scene["camera"]["resolution"] = {4, 4};
  scene["render"]["spp"] = 1;
  scene["output"]["aovs"] = nlohmann::json::array();
  const auto file = write_text(dir / "s.json", scene.dump());
  ASSERT_GT(std::filesystem::file_size(file), 20'000'000u);
  const RunResult r = run_relray("render " + file.string() + " -o " + (dir / "out.exr").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const RawHeader raw = raw_header(dir / "out.exr");
  EXPECT_LT(raw.bytes, 64u * 1024u);
  EXPECT_LT(std::filesystem::file_size(dir / "out.exr"), 1'000'000u);

  Imf::InputFile in((dir / "out.exr").c_str());
  const std::string text = in.header().typedAttribute<Imf::StringAttribute>("relray:scene_json").value();
  EXPECT_EQ(text.find('\n'), std::string::npos) << "not compact";
  const nlohmann::json got = nlohmann::json::parse(text);
  const nlohmann::json& mesh = got["objects"][2];
  EXPECT_EQ(mesh["type"], "mesh");
  EXPECT_EQ(mesh["vertices"]["elided"], "numeric array");
  EXPECT_EQ(mesh["vertices"]["length"], (n + 1) * (n + 1));
  EXPECT_EQ(mesh["vertices"]["numbers"], 3 * (n + 1) * (n + 1));
  EXPECT_EQ(mesh["vertices"]["sha256"], util::sha256_hex(vertices.dump()));
  EXPECT_EQ(mesh["triangles"]["length"], 2 * n * n);
  EXPECT_EQ(mesh["triangles"]["sha256"], util::sha256_hex(triangles.dump()));
  // Short arrays stay inline.
  EXPECT_EQ(got["objects"][1]["center"], nlohmann::json({0, 1, 3}));
  EXPECT_EQ(in.header().typedAttribute<Imf::StringAttribute>("relray:scene_sha256").value(),
            util::sha256_hex(read_bytes(file)));
}

// A scene whose compact JSON passes 64 KiB (thousands of objects) is stored compressed,
// and the decoding command of docs/outputs.md gives it back.
TEST(ExrHeader, LargeSceneJsonIsStoredCompressed) {
  const auto dir = test_dir("exr_header_z");
  nlohmann::json scene = nlohmann::json::parse(kScene);
  for (int i = 0; i < 2000; ++i)
    scene["objects"].push_back(
        {{"type", "sphere"}, {"center", {i % 50, 1 + i / 50, 30}}, {"radius", 0.3}, {"material", "a"}});
  scene["camera"]["resolution"] = {4, 4};
  scene["render"]["spp"] = 1;
  scene["output"]["aovs"] = nlohmann::json::array();
  const auto file = write_text(dir / "s.json", scene.dump());
  const RunResult r = run_relray("render " + file.string() + " -o " + (dir / "out.exr").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  Imf::InputFile in((dir / "out.exr").c_str());
  const std::string note = in.header().typedAttribute<Imf::StringAttribute>("relray:scene_json").value();
  EXPECT_EQ(note.rfind("compressed: ", 0), 0u) << note;
  const std::string z = in.header().typedAttribute<Imf::StringAttribute>("relray:scene_json_z").value();
  write_text(dir / "z.txt", z);
  const RunResult py =
      run_command("python3 -c \"import base64,zlib,sys; "
                  "sys.stdout.write(zlib.decompress(base64.b64decode(sys.stdin.read())).decode())\" < " +
                  (dir / "z.txt").string());
  ASSERT_EQ(py.exit_code, 0) << py.output.substr(0, 500);
  const nlohmann::json got = nlohmann::json::parse(py.output);
  ASSERT_EQ(got["objects"].size(), 2002u);
  EXPECT_EQ(got["objects"][2001]["center"], nlohmann::json({49, 40, 30}));
  EXPECT_GT(py.output.size(), 64u * 1024u);
  EXPECT_EQ(py.output.find('\n'), std::string::npos);
}

} // namespace
} // namespace relray::e2e
