// Four Khronos glTF sample models (KhronosGroup/glTF-Sample-Models, copied into scenes/assets/
// with their licences: scenes/assets/LICENSES.md), each rendered through the real CLI from its
// scene in scenes/khronos/. The models are built so that a correct renderer shows known
// colours at known places: a clean coloured mark where a feature works, and an "X", a yellow
// "not supported" sign or a line of text where it does not (each model's screenshot/ folder
// shows the correct picture). The tests project world points on those marks into pixels with
// the scene's own pinhole camera (docs/camera.md) and check the colour there:
//
// - VertexColorTest: COLOR_0 multiplying the base colour;
// - TextureTransformTest: KHR_texture_transform's offset, rotation and scale;
// - MultiUVTest: an emissive texture read through TEXCOORD_1, added to the reflected base colour;
// - TextureSettingsTest: the sampler wrap modes (repeat, mirrored repeat, clamp to edge) and a
//   double-sided face seen from behind.
//
// The points come from each file's mesh data (positions, UVs and vertex colours in the .bin,
// the node transforms) and its textures; each check says what lies there. Every point is at
// least 1.5 pixels inside a region of one colour, both for the correct mapping and for the one
// that ignores the feature, so that neither the pixel's footprint nor the bilinear filter
// reaches an edge. Colours are checked by channel ratios, or by ratios between two points of the
// same render (or to the white of the scene's light), never by absolute values alone.
#include "e2e_util.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <gtest/gtest.h>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

namespace relray::e2e {
namespace {

struct Rgb {
  double r = 0, g = 0, b = 0;
  double channel(int k) const { return k == 0 ? r : k == 1 ? g : b; }
  double max() const { return std::max({r, g, b}); }
  double max_abs() const { return std::max({std::abs(r), std::abs(g), std::abs(b)}); }
  // Rec.709 luminance: the EXR's R, G, B are scene-linear Rec.709 in cd/m^2.
  double lum() const { return 0.2126 * r + 0.7152 * g + 0.0722 * b; }
};

std::string str(const Rgb& c) {
  std::ostringstream s;
  s << "(" << c.r << ", " << c.g << ", " << c.b << ")";
  return s.str();
}

struct Point {
  double x, y, z;
};

const char* const channel_name[3] = {"R", "G", "B"};

// A scene of scenes/khronos/ rendered into a test folder, its camera read from the same file.
struct KhronosRender {
  bool ok = false;
  std::string log;
  nlohmann::json scene;
  Exr exr;

  // The pixel whose footprint holds the image of world point p: the camera is at rest (no
  // aberration), so the film point (x, y) is the one whose pinhole direction
  // normalize(f + sx r + sy u) of docs/camera.md points from the camera position at p.
  std::array<int, 2> pixel_of(const Point& p) const {
    const auto& c = scene.at("camera");
    const auto pos = c.at("position").get<std::array<double, 3>>();
    const PinholeConvention cam(c.at("forward").get<std::array<double, 3>>(),
                                c.at("up").get<std::array<double, 3>>(), c.at("fov_deg").get<double>(),
                                exr.width, exr.height);
    const double d[3] = {p.x - pos[0], p.y - pos[1], p.z - pos[2]};
    auto dot = [&](const std::array<double, 3>& a) { return d[0] * a[0] + d[1] * a[1] + d[2] * a[2]; };
    const double sx = dot(cam.r) / dot(cam.f), sy = dot(cam.u) / dot(cam.f);
    const double x = (sx / cam.tx + 1.0) * exr.width / 2.0, y = (1.0 - sy / cam.ty) * exr.height / 2.0;
    return {int(std::floor(x)), int(std::floor(y))};
  }

  Rgb at(const Point& p) const {
    const auto [i, j] = pixel_of(p);
    if (i < 0 || j < 0 || i >= exr.width || j >= exr.height) {
      ADD_FAILURE() << where(p) << " is outside the " << exr.width << "x" << exr.height << " image";
      return {};
    }
    return {exr.at("R", i, j), exr.at("G", i, j), exr.at("B", i, j)};
  }

  std::string where(const Point& p) const {
    const auto [i, j] = pixel_of(p);
    std::ostringstream s;
    s << "world (" << p.x << ", " << p.y << ", " << p.z << ") at pixel (" << i << ", " << j << ")";
    return s.str();
  }

  // The luminance of a white Lambert surface facing the scene's one light: E / pi cd/m^2.
  double white() const { return scene.at("lights").at(0).at("illuminance_lux").get<double>() / M_PI; }
};

KhronosRender render_khronos(const std::string& name) {
  KhronosRender k;
  const std::filesystem::path scene_file =
      std::filesystem::path(RELRAY_SOURCE_DIR) / "scenes" / "khronos" / (name + ".json");
  k.scene = nlohmann::json::parse(read_bytes(scene_file));
  const auto& cam = k.scene.at("camera");
  if (cam.contains("velocity") || cam.value("model", "") != "pinhole" || cam.contains("fov_axis")) {
    k.log = name + ".json: the test projects points with a pinhole at rest whose fov spans the width";
    return k;
  }
  // A folder per test, not per model: ctest runs tests of the same model in parallel.
  const auto dir = test_dir("gltf_khronos_" + name + "_" +
                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
  const auto out = dir / (name + ".exr");
  // -o keeps the render in the test folder; the scene's own output is for people.
  const RunResult r = run_relray("render " + scene_file.string() + " -q -o " + out.string());
  k.log = r.output;
  if (r.exit_code != 0) return k;
  k.exr = read_exr(out);
  k.ok = true;
  return k;
}

// Channel k is positive and at least `factor` times each of the other two.
::testing::AssertionResult has_hue(const Rgb& c, int k, double factor = 4.0) {
  const double v = c.channel(k);
  for (int o = 0; o < 3; ++o)
    if (o != k && !(v > 0 && v >= factor * c.channel(o)))
      return ::testing::AssertionFailure()
             << str(c) << " is not " << channel_name[k] << "-dominant (" << factor << "x the other channels)";
  return ::testing::AssertionSuccess() << str(c);
}

// Cyan: G and B, each at least `factor` times R, within 1.5x of each other.
::testing::AssertionResult is_cyan(const Rgb& c, double factor = 4.0) {
  if (c.g > 0 && c.b > 0 && c.g >= factor * c.r && c.b >= factor * c.r && c.g < 1.5 * c.b && c.b < 1.5 * c.g)
    return ::testing::AssertionSuccess() << str(c);
  return ::testing::AssertionFailure() << str(c) << " is not cyan";
}

// Every channel of c within `fraction` of the brightest channel of the reference `ref`.
::testing::AssertionResult is_dark(const Rgb& c, const Rgb& ref, double fraction = 0.05) {
  if (ref.max() > 0 && c.max_abs() < fraction * ref.max()) return ::testing::AssertionSuccess() << str(c);
  return ::testing::AssertionFailure() << str(c) << " is not dark beside " << str(ref);
}

TEST(GltfKhronos, VertexColorTestMultipliesTheBaseColourByColor0) {
  const KhronosRender k = render_khronos("vertex_color_test");
  ASSERT_TRUE(k.ok) << k.log;
  // The mesh "VertexColorTestMesh" (node scale z 0.0741) is a 2x2 slab facing +z with six
  // quads in front of it; the camera looks along -z, so image +x is world +x.
  const double zq = 0.48742246627807617 * 0.07413393259048462; // the quads' plane
  const double zs = 0.1718665361404419 * 0.07413393259048462;  // the slab's front face
  // The top row's quads (y 0.11 to 0.57) have COLOR_0 red (x -0.78 to -0.32), green (-0.23 to
  // 0.23) and blue (0.36 to 0.82), and show the top half of VertexColorChecks.png: a check mark
  // drawn partly in white and partly in the quad's colour, crossed by an X in the complementary
  // colour (cyan, magenta, yellow). Times the vertex colour, the white turns into the quad's
  // colour and the X into black (the screenshot: three clean check marks); a renderer that
  // ignores COLOR_0 shows white in the check and the coloured X.
  struct Quad {
    const char* name;
    int channel;
    Point white_part; // the check's white part (texel (255, 255, 255))
    Point x_mark;     // the X's arm, away from the check
    Point coloured;   // the check's part drawn in the quad's own colour: the same either way
  };
  const Quad quads[] = {
      {"red", 0, {-0.646, 0.256, zq}, {-0.653, 0.474, zq}, {-0.597, 0.186, zq}},
      {"green", 1, {0.070, 0.404, zq}, {-0.092, 0.460, zq}, {-0.155, 0.326, zq}},
      {"blue", 2, {0.494, 0.256, zq}, {0.529, 0.432, zq}, {0.444, 0.326, zq}},
  };
  for (const Quad& q : quads) {
    SCOPED_TRACE(q.name);
    const Rgb coloured = k.at(q.coloured);
    EXPECT_TRUE(has_hue(coloured, q.channel)) << k.where(q.coloured);
    EXPECT_TRUE(has_hue(k.at(q.white_part), q.channel))
        << k.where(q.white_part) << ": the check's white part times COLOR_0 " << q.name;
    EXPECT_TRUE(is_dark(k.at(q.x_mark), coloured))
        << k.where(q.x_mark) << ": the X, in the complementary colour of COLOR_0 " << q.name
        << ", should vanish into black";
  }
  // The bottom row ("Sample pass", y -0.76 to -0.30) shows the three check marks drawn in their
  // colours with COLOR_0 white: right with or without vertex colours, so they test the points.
  const Point pass[3] = {{-0.618, -0.648, zq}, {-0.084, -0.634, zq}, {0.501, -0.613, zq}};
  for (int c = 0; c < 3; ++c)
    EXPECT_TRUE(has_hue(k.at(pass[c]), c)) << k.where(pass[c]) << ": sample pass " << channel_name[c];
  // The slab's front face has COLOR_0 0.5 and UVs on a pure blue texel (0, 0, 255): half the
  // blue of the sample pass's blue check (texel (0, 0, 255), COLOR_0 1), both lit face-on.
  const Point slab{-0.9, 0.0, zs};
  const Rgb bg = k.at(slab), blue_pass = k.at(pass[2]);
  ASSERT_GT(blue_pass.b, 0) << k.where(pass[2]);
  EXPECT_NEAR(bg.b / blue_pass.b, 0.5, 0.03)
      << k.where(slab) << ": the slab " << str(bg) << " against the blue check " << str(blue_pass)
      << " (COLOR_0 0.5 against 1)";
}

TEST(GltfKhronos, TextureTransformTestAppliesOffsetRotationAndScale) {
  const KhronosRender k = render_khronos("texture_transform_test");
  ASSERT_TRUE(k.ok) << k.log;
  // Six 1x1 quads in the plane z = 0, facing +z, centred at their nodes' translations
  // (x -1.1, 0, 1.1; y 0.55 and -0.55); UV (0, 0) is each quad's top-left corner (world -x,
  // +y). The sampler clamps to edge.
  //
  // Top row: UVs (0, 0) to (0.5, 0.5) of UV.png, whose quadrants are a yellow "not supported"
  // sign (top left), a green check "U" (top right), a blue check "V" (bottom left) and a cyan
  // check "UV" (bottom right). The offsets (0.5, 0), (0, 0.5) and (0.5, 0.5) move the quads onto
  // the green, blue and cyan quadrants; without them all three show the yellow sign. Each point
  // is at the quad's local (-0.384, -0.384), UV (0.058, 0.442) before the offset: plain
  // background of the quadrant, away from the marks and letters.
  const Point offset_u{-1.484, 0.166, 0}, offset_v{-0.384, 0.166, 0}, offset_uv{0.716, 0.166, 0};
  EXPECT_TRUE(has_hue(k.at(offset_u), 1))
      << k.where(offset_u) << ": offset (0.5, 0) shows the green quadrant";
  EXPECT_TRUE(has_hue(k.at(offset_v), 2)) << k.where(offset_v) << ": offset (0, 0.5) shows the blue quadrant";
  EXPECT_TRUE(is_cyan(k.at(offset_uv)))
      << k.where(offset_uv) << ": offset (0.5, 0.5) shows the cyan quadrant";

  // Bottom row: UVs (0, 0) to (1, 1) of Arrow.png, a black arrow on white from the top-left
  // toward the bottom-right, inside a one-texel grey border (sRGB 225, linear 0.745). The
  // transform uv' = offset + R(rotation) diag(scale) uv, R = [[cos, sin], [-sin, cos]] (the
  // arrow then points at the quad's green "Correct" marker; turned the other way, at the red
  // "Error" marker; untransformed, at the yellow "not supported" one). For each quad:
  // - `arrow` lies on the transformed arrow and is white without the transform;
  // - `gone` lies on the untransformed arrow and is white with the transform;
  // - `border` is where uv' leaves [0, 1] and the clamp repeats the grey border (white without);
  // - `white` is white either way: the reference.
  struct ArrowQuad {
    const char* name;
    Point arrow, gone, border, white;
  };
  const ArrowQuad arrows[] = {
      // rotation 22.5 degrees: arrow at UV (0.324, 0.772) -> uv' (0.595, 0.589) on the shaft;
      // gone at UV (0.596, 0.596) on the untransformed shaft -> uv' (0.779, 0.323);
      // border at UV (0.532, 0.116) -> uv' (0.536, -0.097).
      {"rotation", {-1.276, -0.822, 0}, {-1.004, -0.646, 0}, {-1.068, -0.166, 0}, {-1.484, -0.934, 0}},
      // scale 1.5: arrow at UV (0.084, 0.084) -> uv' (0.126, 0.126), the arrow's tail, just
      // past the untransformed tail; gone at UV (0.612, 0.612) -> uv' (0.918, 0.918);
      // border at UV (0.116, 0.884) -> uv' (0.174, 1.326).
      {"scale", {-0.416, -0.134, 0}, {0.112, -0.662, 0}, {-0.384, -0.934, 0}, {-0.384, -0.614, 0}},
      // offset (-0.2, -0.1), rotation 0.3, scale 1.5: arrow at UV (0.372, 0.596) -> uv' (0.597,
      // 0.589); gone at UV (0.58, 0.596) -> uv' (0.895, 0.497); border at UV (0.468, 0.116) ->
      // uv' (0.522, -0.141).
      {"all", {0.972, -0.646, 0}, {1.18, -0.646, 0}, {1.068, -0.166, 0}, {0.716, -0.742, 0}},
  };
  for (const ArrowQuad& q : arrows) {
    SCOPED_TRACE(q.name);
    const Rgb white = k.at(q.white);
    ASSERT_GT(white.lum(), 0) << k.where(q.white);
    EXPECT_TRUE(is_dark(k.at(q.arrow), white)) << k.where(q.arrow) << ": on the transformed arrow";
    EXPECT_NEAR(k.at(q.gone).lum() / white.lum(), 1.0, 0.03)
        << k.where(q.gone) << ": the untransformed arrow should not be here, " << str(k.at(q.gone));
    EXPECT_NEAR(k.at(q.border).lum() / white.lum(), 0.745, 0.03)
        << k.where(q.border) << ": the clamped grey border, " << str(k.at(q.border));
  }
}

TEST(GltfKhronos, MultiUVTestAddsTheTexcoord1EmissiveLogoToTheLitBaseColour) {
  const KhronosRender k = render_khronos("multi_uv_test");
  ASSERT_TRUE(k.ok) << k.log;
  // The camera looks along -z at the cube's +z face (z = 1, x and y in [-1, 1], image +x =
  // world +x). Its one material has the base colour uv0.png through TEXCOORD_0, which maps the
  // face to UV [0.25, 0.5] x [0, 0.25]: uniform yellow, sRGB (255, 246, 153), linear (1, 0.930,
  // 0.319), Y 0.9006. Its emissive texture uv1.png (emissiveFactor 1) goes through TEXCOORD_1,
  // which maps the face to UV [0, 0.25]^2: the green glTF logo on black. Read through
  // TEXCOORD_0 instead, uv1.png shows the text "Multiple UVs not supported in this viewer".
  // The scene sets emissive_luminance to E / pi, so that emission 1 is as bright as a white
  // surface lit face-on: the logo adds 0.4545 x E / pi to the reflected yellow (its texel,
  // linear (0.242, 0.558, 0.051), has Y 0.4545).
  const double white = k.white();
  const double emissive = k.scene.at("objects").at(0).at("emissive_luminance").get<double>();
  ASSERT_NEAR(emissive, white, 1e-6 * white) << "the checks below assume emissive_luminance = E / pi";
  // Black in both textures' readings: the lit base colour alone.
  const Point base{-0.87, -0.87, 1};
  const Rgb b = k.at(base);
  EXPECT_TRUE(b.g > 0 && b.r > 0.8 * b.g && b.b < 0.5 * b.g)
      << k.where(base) << ": the reflected yellow base colour, " << str(b);
  EXPECT_NEAR(b.lum() / white, 0.9006, 0.04)
      << k.where(base) << ": yellow base colour lit face-on, " << str(b);
  // On the logo by TEXCOORD_1 (black by TEXCOORD_0): the base colour plus the logo's emission.
  const Point logo{-0.55, -0.13, 1};
  EXPECT_NEAR((k.at(logo).lum() - b.lum()) / emissive, 0.4545, 0.03)
      << k.where(logo) << ": the emissive logo " << str(k.at(logo)) << " over the base colour " << str(b);
  // In the "M" of "Multiple" by TEXCOORD_0, black by TEXCOORD_1: the base colour alone again.
  const Point text{-0.61, 0.40, 1};
  const Rgb t = k.at(text);
  EXPECT_TRUE(t.g > 0 && t.b < 0.5 * t.g) << k.where(text) << ": no white text, only the yellow, " << str(t);
  EXPECT_NEAR(t.lum() / white, 0.9006, 0.04) << k.where(text) << ": " << str(t);
}

// The world point and expected mark of TextureSettingsTest's cases. Its root node's matrix
// turns the model's +y into world -z and +z into world +y: the faces lie in the plane z = 0,
// facing +z, and the camera looks along -z (image +x = world +x). Column "Test" spans x 0.005
// to 0.905, column "Sample pass" x 2.151 to 3.051.
struct SettingsCase {
  const char* name;
  Point test, sample_pass;
};

TEST(GltfKhronos, TextureSettingsTestWrapModesShowTheGreenMarks) {
  const KhronosRender k = render_khronos("texture_settings_test");
  ASSERT_TRUE(k.ok) << k.log;
  // Each test quad's UVs run outside [0, 1] along the tested axis, so that only the right wrap
  // mode lands on the green check of CheckAndX.png (CheckAndX_V.png for t), or, for clamp, on
  // the green bar at the texture's edge, which clamping stretches over the whole quad; the
  // other modes land on a red X, a red bar or the white background. The sample pass quad beside
  // it shows the same mark with UVs inside [0, 1].
  const SettingsCase cases[] = {
      // u 1.39 to 1.61, clamped to the last column: the green bar (repeat or mirror: the red X).
      {"clamp s", {0.455, 0.467, 0}, {2.601, 0.467, 0}},
      // v -0.61 to -0.40, clamped to the top row: the green bar (repeat or mirror: the red X).
      {"clamp t", {0.455, -0.57, 0}, {2.601, -0.57, 0}},
      // u 1.22 to 1.47, repeated to 0.22 to 0.47: the check (clamp: the red bar; mirror: white).
      {"repeat s", {0.375, -1.812, 0}, {2.537, -1.844, 0}},
      // v -0.46 to -0.2, repeated to 0.54 to 0.8: the check (clamp: the red bar; mirror: white).
      {"repeat t", {0.375, -2.833, 0}, {2.537, -2.849, 0}},
      // u 1.53 to 1.78, mirrored to 0.22 to 0.47: the check (repeat: white; clamp: the red bar).
      {"mirror s", {0.359, -3.870, 0}, {2.537, -3.918, 0}},
      // v -0.79 to -0.53, mirrored to 0.53 to 0.79: the check (repeat: white; clamp: red bar).
      {"mirror t", {0.375, -4.939, 0}, {2.537, -4.923, 0}},
      // A quad at z = 0.1 that faces away from the camera (-z) shows the check; behind it, at
      // z = 0 and facing the camera, a red X. The material is double-sided: the check is seen.
      {"double-sided", {0.391, 1.312, 0.1}, {2.537, 1.28, 0}},
  };
  for (const SettingsCase& c : cases) {
    SCOPED_TRACE(c.name);
    EXPECT_TRUE(has_hue(k.at(c.test), 1)) << k.where(c.test) << ": test column";
    EXPECT_TRUE(has_hue(k.at(c.sample_pass), 1)) << k.where(c.sample_pass) << ": sample pass column";
  }
}

// glTF's doubleSided false: camera rays do not see the back of a single-sided face.
TEST(GltfKhronos, TextureSettingsTestCullsTheBackOfASingleSidedFace) {
  const KhronosRender k = render_khronos("texture_settings_test");
  ASSERT_TRUE(k.ok) << k.log;
  // Row "single-sided" (y 2.1 to 3.0): a quad at z = 0.1 that faces away from the camera,
  // single-sided, showing a red X on white; behind it, at z = 0 and facing the camera, the green
  // check. Culled, the front quad lets the check through; drawn, it shows white here.
  const Point check{0.397, 2.283, 0};
  EXPECT_TRUE(has_hue(k.at(check), 1)) << k.where(check);
}

} // namespace
} // namespace relray::e2e
