// Display output through OpenColorIO with relray's real config (data/config.ocio):
// ociocheck, the views against their formulas, the exposure and auto-exposure math, the
// counts, and 8-bit files read back with OpenImageIO.
#include "relray/io/display.h"
#include "relray/spectral/colour.h"

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/imageio.h>
#include <array>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <string>
#include <sys/wait.h>

namespace relray::io {
namespace {

namespace OCIO = OCIO_NAMESPACE;

const std::filesystem::path kConfig = std::filesystem::path(RELRAY_SOURCE_DIR) / "data" / "config.ocio";

// IEC 61966-2-1 sRGB encoding, written out here independently of the config.
double srgb_encode(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

// The filmic curve of docs/display.md, from its definition: y = A x^1.2 / (x^1.2 + k),
// y(0.18) = 0.18, y(0.18 * 2^6.5) = 1.
double filmic_linear(double x) {
  const double n = 1.2, g = 0.18, w = 0.18 * std::exp2(6.5);
  const double k = (1.0 - g) / (std::pow(g, 1.0 - n) - std::pow(w, -n));
  const double a = (std::pow(w, n) + k) / std::pow(w, n);
  if (x >= w) return 1.0;
  return a * std::pow(x, n) / (std::pow(x, n) + k);
}

float shown(const DisplayTransform& t, double v) {
  float p[3] = {float(v), float(v), float(v)};
  t.apply(p, 1);
  return p[1];
}

render::Image grey_image(const std::vector<float>& values) {
  render::Image img;
  img.width = int(values.size());
  img.height = 1;
  for (const char* c : {"R", "G", "B"})
    img.channels.push_back({c, values});
  return img;
}

std::string run(const std::string& cmd, int& code) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return "popen failed";
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0)
    out.append(buf.data(), n);
  const int st = pclose(p);
  code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return out;
}

TEST(DisplayConfig, PassesOciocheckWithoutWarnings) {
  int code = -1;
  const std::string out = run("ociocheck --iconfig " + kConfig.string(), code);
  ASSERT_NE(code, 127) << "ociocheck not found: install opencolorio-tools (tools/install-deps.sh)";
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("passed"), std::string::npos) << out;
  EXPECT_EQ(out.find("WARNING"), std::string::npos) << out;
  EXPECT_EQ(out.find("ERROR"), std::string::npos) << out;
  EXPECT_EQ(out.find("failed"), std::string::npos) << out;
  for (const char* cs : {"lin_rec709", "ACEScg", "CIE-XYZ-D65", "raw", "srgb_standard", "srgb_filmic"})
    EXPECT_NE(out.find(cs), std::string::npos) << cs;
}

TEST(DisplayConfig, ListsTheThreeViews) {
  EXPECT_EQ(display_views(), (std::vector<std::string>{"standard", "filmic", "raw"}));
}

TEST(DisplayConfig, XyzMatchesRelraysMatrixAndAcescgTheAcesMatrix) {
  const OCIO::ConstConfigRcPtr c = OCIO::Config::CreateFromFile(kConfig.c_str());
  const auto xyz = c->getProcessor("CIE-XYZ-D65", "lin_rec709")->getDefaultCPUProcessor();
  for (const glm::dvec3 v :
       {glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1), glm::dvec3(0.3, 0.5, 0.2)}) {
    float p[3] = {float(v.x), float(v.y), float(v.z)};
    xyz->applyRGB(p);
    const glm::dvec3 e = spectral::xyz_to_rec709(v);
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(p[i], e[i], 1e-6);
  }
  // ACEScg -> linear Rec.709 (Bradford), the published matrix (e.g. the ACES 1.x OCIO
  // configs' "Utility - Linear - sRGB" from ACEScg) to 5 digits.
  const double m[3][3] = {
      {1.70505, -0.62179, -0.08326}, {-0.13026, 1.14080, -0.01055}, {-0.02400, -0.12897, 1.15297}};
  const auto ap1 = c->getProcessor("ACEScg", "lin_rec709")->getDefaultCPUProcessor();
  for (int col = 0; col < 3; ++col) {
    float p[3] = {0, 0, 0};
    p[col] = 1.0f;
    ap1->applyRGB(p);
    for (int row = 0; row < 3; ++row)
      EXPECT_NEAR(p[row], m[row][col], 2e-5) << row << "," << col;
  }
}

TEST(DisplayView, StandardIsTheSrgbFormulaClipped) {
  const DisplayTransform t(kConfig, "standard");
  // OCIO's ExponentWithLinearTransform derives the linear segment from gamma and offset
  // (slope 12.923, continuous with the power segment) where IEC 61966-2-1 rounds it to
  // 12.92: they differ by up to 4e-6 below 0.0031308 (1e-3 of a code value).
  for (double v : {0.0, 0.001, 0.0031308, 0.01, 0.05, 0.18, 0.5, 0.9, 1.0})
    EXPECT_NEAR(shown(t, v), srgb_encode(v), 4.5e-6) << v;
  EXPECT_NEAR(shown(t, 4.0), 1.0f, 1e-6);
  EXPECT_EQ(shown(t, -0.5), 0.0f);
  EXPECT_NEAR(t.white(), 1.0, 1e-5);
  // 8-bit code values: 0.18 -> 1.055 * 0.18^(1/2.4) - 0.055 = 0.46135 -> 117.6 -> 118.
  const DisplayImage d = make_display(grey_image({0.0f, 0.18f, 1.0f}), t, {"standard", 0.0, 99});
  EXPECT_EQ(d.rgb, (std::vector<std::uint8_t>{0, 0, 0, 118, 118, 118, 255, 255, 255}));
}

TEST(DisplayView, FilmicIsTheShaperAndCurveOfItsDefinition) {
  const DisplayTransform t(kConfig, "filmic");
  const DisplayTransform s(kConfig, "standard");
  // Mid grey shows as in the standard view; the LUT has 4096 entries over 16.5 stops.
  EXPECT_NEAR(shown(t, 0.18), shown(s, 0.18), 2e-5);
  for (double x : {0.001, 0.01, 0.05, 0.18, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0})
    EXPECT_NEAR(shown(t, x), srgb_encode(filmic_linear(x)), 2e-5) << x;
  EXPECT_NEAR(t.white(), 0.18 * std::exp2(6.5), 1e-3 * 0.18 * std::exp2(6.5));
  EXPECT_NEAR(shown(t, 100.0), 1.0f, 1e-6);
  // At and below the shaper's floor (10 stops under grey) the toe value y(0.18 / 1024) =
  // 5.3e-5, display 6.9e-4, code 0; zero and negative values land there too.
  const double floor = srgb_encode(filmic_linear(0.18 / 1024.0));
  EXPECT_LT(floor, 0.5 / 255.0);
  EXPECT_NEAR(shown(t, 0.0), floor, 2e-6);
  EXPECT_NEAR(shown(t, -3.0), floor, 2e-6);
  EXPECT_NEAR(shown(t, 0.18 / 2048.0), floor, 2e-6);
  float prev = -1.0f;
  for (double e = -12; e <= 8; e += 0.05) {
    const float v = shown(t, 0.18 * std::exp2(e));
    EXPECT_GE(v, prev) << e;
    prev = v;
  }
  // It compresses highlights that the standard view clips: 1.0 and 4.0 differ.
  EXPECT_LT(shown(t, 1.0), shown(t, 4.0));
  EXPECT_LT(shown(t, 4.0), 1.0f);
}

TEST(DisplayView, RawPassesValuesThrough) {
  const DisplayTransform t(kConfig, "raw");
  for (double v : {0.0, 0.25, 0.5, 1.0})
    EXPECT_FLOAT_EQ(shown(t, v), float(v));
  EXPECT_NEAR(t.white(), 1.0, 1e-5);
}

TEST(DisplayView, UnknownViewNamesTheConfigAndTheViews) {
  try {
    DisplayTransform t(kConfig, "fancy");
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()),
              kConfig.string() + ": no view 'fancy' on display sRGB; expected one of: standard, filmic, raw");
  }
}

TEST(DisplayExposure, MultipliesByTwoToTheEv) {
  const DisplayTransform t(kConfig, "standard");
  const std::vector<float> base = {0.02f, 0.18f, 0.3f};
  const DisplayImage ref = make_display(grey_image(base), t, {"standard", 0.0, 99});
  for (double ev : {1.0, -2.0, 3.5}) {
    std::vector<float> v;
    for (float x : base)
      v.push_back(float(x * std::exp2(-ev)));
    const DisplayImage d = make_display(grey_image(v), t, {"standard", ev, 99});
    EXPECT_EQ(d.rgb, ref.rgb) << ev;
    EXPECT_EQ(d.stats.exposure_ev, ev);
    EXPECT_FALSE(d.stats.automatic);
  }
}

TEST(DisplayExposure, PercentileIsNearestRank) {
  std::vector<float> v;
  for (int i = 100; i >= 1; --i) // luminance of grey R = G = B = i is i (the Y row sums to 1)
    v.push_back(float(i));
  const render::Image img = grey_image(v);
  EXPECT_NEAR(luminance(1, 1, 1), 1.0, 1e-12);
  EXPECT_NEAR(luminance_percentile(img, 99), 99.0, 1e-9);
  EXPECT_NEAR(luminance_percentile(img, 50), 50.0, 1e-9);
  EXPECT_NEAR(luminance_percentile(img, 50.5), 51.0, 1e-9);
  EXPECT_NEAR(luminance_percentile(img, 100), 100.0, 1e-9);
  EXPECT_NEAR(luminance_percentile(img, 0.1), 1.0, 1e-9);
  // Non-finite pixels are left out of the ranking.
  v.push_back(NAN);
  EXPECT_NEAR(luminance_percentile(grey_image(v), 100), 100.0, 1e-9);
  EXPECT_DOUBLE_EQ(auto_exposure_ev(8.0, 1.0), -3.0);
  EXPECT_DOUBLE_EQ(auto_exposure_ev(0.25, 16.0), 6.0);
  EXPECT_DOUBLE_EQ(auto_exposure_ev(0.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(auto_exposure_ev(-1.0, 1.0), 0.0);
}

TEST(DisplayExposure, AutoTakesThePercentileToOne) {
  std::vector<float> v;
  for (int i = 1; i <= 100; ++i)
    v.push_back(float(i) * 1000.0f); // cd/m^2-like magnitudes
  for (const char* view : {"standard", "filmic"}) {
    const DisplayTransform t(kConfig, view);
    const DisplayImage d = make_display(grey_image(v), t, {view, std::nullopt, 90});
    EXPECT_TRUE(d.stats.automatic);
    EXPECT_NEAR(d.stats.percentile_luminance, 90000.0, 1e-6);
    // EV = log2(1 / Y_P) in every view, rounded to the 4 decimals it is printed with.
    EXPECT_NEAR(d.stats.exposure_ev, std::log2(1.0 / 90000.0), 0.5e-4 + 1e-12) << view;
    EXPECT_EQ(d.stats.exposure_ev, std::round(d.stats.exposure_ev * 1e4) / 1e4);
    if (std::string(view) == "standard") {
      EXPECT_EQ(d.rgb[3 * 89], 255);   // the 90th percentile pixel is white
      EXPECT_LT(d.rgb[3 * 59], 255);   // 2/3 of it is not
      EXPECT_GE(d.stats.clipped, 10u); // 91..100 are above white
      EXPECT_LE(d.stats.clipped, 11u); // (90 sits on it, to rounding)
    } else {
      // The filmic view shows 1 as y(1) = 0.639, sRGB 0.820, code 209, and rolls off the
      // brighter pixels (up to 1.11) instead of clipping them.
      EXPECT_NEAR(d.rgb[3 * 89], std::lround(255.0 * srgb_encode(filmic_linear(1.0))), 1);
      EXPECT_NEAR(d.rgb[3 * 89], 209, 1);
      EXPECT_GT(d.rgb[3 * 99], d.rgb[3 * 89]);
      EXPECT_LT(d.rgb[3 * 99], 255);
      EXPECT_EQ(d.stats.clipped, 0u);
    }
  }
  const DisplayImage black = make_display(grey_image({0, 0, 0}), DisplayTransform(kConfig, "standard"), {});
  EXPECT_EQ(black.stats.exposure_ev, 0.0);
}

TEST(DisplayCounts, OutOfGamutClippedAndNonFinite) {
  render::Image img;
  img.width = 5;
  img.height = 1;
  img.channels = {{"R", {0.5f, -0.1f, 2.0f, NAN, 0.2f}},
                  {"G", {0.5f, 0.3f, 0.1f, 0.1f, 0.2f}},
                  {"B", {0.5f, 0.3f, -1.0f, 0.1f, INFINITY}}};
  const DisplayTransform t(kConfig, "standard");
  const DisplayImage d = make_display(img, t, {"standard", 0.0, 99});
  EXPECT_EQ(d.stats.pixels, 5u);
  EXPECT_EQ(d.stats.out_of_gamut, 2u); // pixels 1 and 2
  EXPECT_EQ(d.stats.clipped, 1u);      // pixel 2 (R = 2 > 1)
  EXPECT_EQ(d.stats.nonfinite, 2u);    // pixels 3 and 4, shown black
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(d.rgb[9 + size_t(c)], 0);
    EXPECT_EQ(d.rgb[12 + size_t(c)], 0);
  }
  EXPECT_EQ(d.rgb[3], 0); // negative R clipped to 0
  const std::string line = d.stats.summary("x.png");
  EXPECT_EQ(line,
            "display: view standard, exposure EV 0.0000, 2 of 5 pixels out of gamut (negative component), "
            "1 clipped (> 1 after the view), 2 not finite (shown black) -> x.png");
  // Half a stop down, pixel 2's R = 2 * 2^-1.5 = 0.71 is no longer clipped.
  EXPECT_EQ(make_display(img, t, {"standard", -1.5, 99}).stats.clipped, 0u);
}

TEST(DisplayCounts, MissingChannelsNameTheSource) {
  render::Image img;
  img.width = 1;
  img.height = 1;
  img.channels = {{"Y", {1.0f}}};
  try {
    make_display(img, DisplayTransform(kConfig, "standard"), {}, "in.exr");
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()), "in.exr: expected channels R, G, B for a display image (found: Y)");
  }
}

TEST(DisplayFile, NamesAreCheckedByExtension) {
  const auto dir = std::filesystem::path(RELRAY_TEST_TMP) / "io" / "display_names";
  std::filesystem::create_directories(dir);
  for (const char* ok : {"a.png", "a.PNG", "a.jpg", "a.jpeg", "a.tif", "a.TIFF", "new/sub/a.png"})
    EXPECT_NO_THROW(check_display_name(dir / ok)) << ok;
  for (const char* bad : {"a.exr", "a.bmp", "a", "a.png.gif"}) {
    try {
      check_display_name(dir / bad);
      ADD_FAILURE() << bad << ": no error";
    } catch (const IoError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind((dir / bad).string() + ": expected a display image name ending in .png", 0), 0u) << m;
    }
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "new")) << "checking a name created a folder";
}

TEST(DisplayFile, PngJpegTiffReadBackWithOiio) {
  const auto dir = std::filesystem::path(RELRAY_TEST_TMP) / "io" / "display_files";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  render::Image img;
  img.width = 16;
  img.height = 8;
  for (const char* c : {"R", "G", "B"}) {
    std::vector<float> v;
    for (int i = 0; i < 128; ++i)
      v.push_back(float(i) / 127.0f * (c[0] == 'R' ? 1.0f : c[0] == 'G' ? 0.5f : 0.25f));
    img.channels.push_back({c, v});
  }
  img.attributes.push_back(render::Attribute::str("relray:scene_sha256", "abc"));
  const DisplayImage d = make_display(img, DisplayTransform(kConfig, "standard"), {"standard", 0.0, 99});
  for (const char* name : {"a.png", "a.tif", "a.jpg"}) {
    write_display(d, dir / name, &img);
    auto in = OIIO::ImageInput::open((dir / name).string());
    ASSERT_TRUE(in) << name << ": " << OIIO::geterror();
    const OIIO::ImageSpec& spec = in->spec();
    EXPECT_EQ(spec.width, 16);
    EXPECT_EQ(spec.height, 8);
    EXPECT_EQ(spec.nchannels, 3) << name;
    EXPECT_EQ(spec.format, OIIO::TypeDesc::UINT8) << name;
    std::vector<std::uint8_t> px(16 * 8 * 3);
    ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data()));
    if (std::string(name) == "a.jpg") { // lossy: the mean error only
      double sum = 0;
      for (size_t i = 0; i < px.size(); ++i)
        sum += std::abs(int(px[i]) - int(d.rgb[i]));
      EXPECT_LT(sum / double(px.size()), 4.0);
    } else {
      EXPECT_TRUE(px == d.rgb) << name;
    }
    if (std::string(name) == "a.png") {
      EXPECT_EQ(spec.get_string_attribute("relray:display_view"), "standard") << name;
      EXPECT_EQ(spec.get_string_attribute("relray:scene_sha256"), "abc") << name;
    }
  }
  // Atomic writes: only the three files, no temporaries.
  size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir))
    ++n;
  EXPECT_EQ(n, 3u);
}

} // namespace
} // namespace relray::io
