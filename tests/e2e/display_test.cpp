// Display output as a user meets it: the real CLI run as a subprocess, its PNG read back
// with OpenImageIO and checked against the EXR it came from with the sRGB formula.
#include "e2e_util.h"

#include <algorithm>
#include <gtest/gtest.h>

namespace relray::e2e {
namespace {

std::string scene_text() {
  return R"({
  "format": "relray-scene/1",
  "camera": { "fov_deg": 70, "resolution": [64, 40], "position": [0, 1, -5],
              "velocity": { "beta": 0.6, "direction": [0, 0, 1] } },
  "lights": [ { "type": "directional", "direction_to_light": [0.3, 1, -0.4],
                "spectrum": { "planck": { "temperature_K": 3500 } }, "illuminance_lux": 2000 } ],
  "materials": { "a": { "type": "lambert", "reflectance": 0.7 },
                 "b": { "type": "lambert", "reflectance": { "lines_nm": [[900, 0.5], [1100, 0.8]] } },
                 "c": { "type": "lambert", "reflectance": 0.2 } },
  "objects": [ { "type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "a",
                 "checker": { "size": 1, "material": "c" } },
               { "type": "sphere", "center": [0, 1, 3], "radius": 1, "material": "b" } ],
  "render": { "spp": 2, "seed": 3, "spectral": { "samples": 32 } },
  "output": { "exr": "out.exr" }
})";
}

struct Png {
  int width = 0, height = 0, channels = 0;
  OIIO::TypeDesc format;
  std::vector<unsigned char> px;
};

Png read_png(const std::filesystem::path& p) {
  auto in = OIIO::ImageInput::open(p.string());
  if (!in) throw std::runtime_error("cannot open " + p.string() + ": " + OIIO::geterror());
  Png r;
  r.width = in->spec().width;
  r.height = in->spec().height;
  r.channels = in->spec().nchannels;
  r.format = in->spec().format;
  r.px.resize(size_t(r.width) * size_t(r.height) * size_t(r.channels));
  if (!in->read_image(0, 0, 0, r.channels, OIIO::TypeDesc::UINT8, r.px.data()))
    throw std::runtime_error("cannot read " + p.string());
  return r;
}

double srgb_code(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return 255.0 * (v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055);
}

// The EV a display line says to reuse.
double reuse_ev(const std::string& out) {
  const size_t at = out.find("--exposure ");
  if (at == std::string::npos) throw std::runtime_error("no '--exposure' in: " + out);
  return std::stod(out.substr(at + 11));
}

std::string display_line(const std::string& out) {
  const size_t at = out.find("display: ");
  if (at == std::string::npos) return "";
  return out.substr(at, out.find('\n', at) - at);
}

// The number before `what` in the display line.
long count_before(const std::string& line, const std::string& what) {
  const size_t at = line.find(what);
  if (at == std::string::npos) throw std::runtime_error("no '" + what + "' in: " + line);
  const size_t start = line.rfind(' ', at - 2) + 1;
  return std::stol(line.substr(start, at - start));
}

size_t files_in(const std::filesystem::path& dir) {
  size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    n += e.path().extension() != ".json";
  return n;
}

TEST(DisplayCli, RenderWritesPngBesideTheUnchangedExr) {
  const auto dir = test_dir("display_render");
  const auto scene = write_text(dir / "s.json", scene_text());
  const RunResult plain =
      run_relray("render " + scene.string() + " --reproducible -o " + (dir / "plain.exr").string());
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_EQ(plain.output.find("display:"), std::string::npos) << plain.output;
  const RunResult r = run_relray("render " + scene.string() + " --reproducible -o " +
                                 (dir / "d.exr").string() + " --display " + (dir / "d.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The EXR is the same with and without --display.
  EXPECT_TRUE(read_bytes(dir / "plain.exr") == read_bytes(dir / "d.exr"));
  const std::string line = display_line(r.output);
  ASSERT_FALSE(line.empty()) << r.output;
  EXPECT_NE(line.find("display: view standard, exposure EV "), std::string::npos) << line;
  EXPECT_NE(line.find("(auto: Y at percentile 99 = "), std::string::npos) << line;
  EXPECT_NE(line.find(" of 2560 pixels out of gamut (negative component), "), std::string::npos) << line;
  EXPECT_NE(line.find(" -> " + (dir / "d.png").string()), std::string::npos) << line;
  const double ev = reuse_ev(line);
  EXPECT_LT(ev, -5.0) << "absolute units (cd/m^2 in the thousands) need a negative EV: " << line;

  const Png png = read_png(dir / "d.png");
  EXPECT_EQ(png.width, 64);
  EXPECT_EQ(png.height, 40);
  EXPECT_EQ(png.channels, 3);
  EXPECT_EQ(png.format, OIIO::TypeDesc::UINT8);
  // Every pixel against the EXR through the sRGB formula of the standard view, within one
  // code value (the EV is printed to 4 decimals).
  const Exr e = read_exr(dir / "d.exr");
  const char* names[3] = {"R", "G", "B"};
  int worst = 0, white = 0, black_floor = 0, black_sky = 0;
  for (int y = 0; y < e.height; ++y)
    for (int x = 0; x < e.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const int code = png.px[(size_t(y) * size_t(png.width) + size_t(x)) * 3 + size_t(c)];
        const double expect = srgb_code(double(e.at(names[c], x, y)) * std::exp2(ev));
        worst = std::max(worst, int(std::abs(code - expect) + 0.5));
        white += code == 255;
        if (y < 10) black_sky += code == 0;
        if (y >= 24) black_floor += code == 0;
      }
  EXPECT_LE(worst, 1);
  // The counts, recomputed from the EXR: the sphere's lines (900 and 1100 nm, seen at
  // D = 0.5 as 450-550 nm) are outside the Rec.709 gamut.
  long negative = 0, above = 0;
  for (int y = 0; y < e.height; ++y)
    for (int x = 0; x < e.width; ++x) {
      bool neg = false, clip = false;
      for (const char* c : names) {
        neg |= e.at(c, x, y) < 0.0f;
        clip |= double(e.at(c, x, y)) * std::exp2(ev) > 1.0;
      }
      negative += neg;
      above += clip;
    }
  EXPECT_GT(negative, 0) << line;
  EXPECT_EQ(count_before(line, " of 2560 pixels out of gamut"), negative) << line;
  EXPECT_NEAR(double(count_before(line, " clipped")), double(above), 1.0) << line;
  EXPECT_GT(above, 0) << line;
  // The top rows look at the black sky, the bottom 16 at the lit checker floor.
  EXPECT_EQ(black_sky, 3 * 64 * 10) << "the sky should be black";
  EXPECT_LT(black_floor, 3 * 64 * 16 / 10) << "the floor is mostly black";
  EXPECT_LT(white, 3 * 2560 / 10) << "mostly blown out";
}

TEST(DisplayCli, DisplaySubcommandOnAnExr) {
  const auto dir = test_dir("display_sub");
  const auto scene = write_text(dir / "s.json", scene_text());
  const RunResult r = run_relray("render " + scene.string() + " --display " + (dir / "auto.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const double ev = reuse_ev(display_line(r.output));
  // The EV it printed, reused on the EXR, gives the same picture.
  char evs[32];
  std::snprintf(evs, sizeof evs, "%.4f", ev);
  const RunResult d = run_relray("display " + (dir / "out.exr").string() + " " +
                                 (dir / "again.png").string() + " --exposure " + evs);
  ASSERT_EQ(d.exit_code, 0) << d.output;
  EXPECT_EQ(std::count(d.output.begin(), d.output.end(), '\n'), 1) << d.output;
  EXPECT_NE(d.output.find(std::string("display: view standard, exposure EV ") + evs + ", "),
            std::string::npos)
      << d.output;
  EXPECT_TRUE(read_png(dir / "auto.png").px == read_png(dir / "again.png").px);
  // The filmic view, as TIFF: same size, darker highlights than standard at the same EV
  // is not guaranteed, but it must be a different, sane picture.
  const RunResult f = run_relray("display " + (dir / "out.exr").string() + " " + (dir / "f.tif").string() +
                                 " --view filmic --exposure " + evs);
  ASSERT_EQ(f.exit_code, 0) << f.output;
  EXPECT_NE(f.output.find("display: view filmic"), std::string::npos) << f.output;
  const Png ft = read_png(dir / "f.tif");
  EXPECT_EQ(ft.channels, 3);
  EXPECT_EQ(ft.format, OIIO::TypeDesc::UINT8);
  EXPECT_FALSE(ft.px == read_png(dir / "auto.png").px);
  // Auto exposure takes the 99th percentile to 1 in every view: the same EV for filmic.
  const RunResult fa = run_relray("display " + (dir / "out.exr").string() + " " + (dir / "fa.png").string() +
                                  " --view filmic");
  ASSERT_EQ(fa.exit_code, 0) << fa.output;
  EXPECT_EQ(reuse_ev(fa.output), ev) << fa.output;
}

TEST(DisplayCli, BadNamesAndViewsAreOneLineErrorsAndWriteNothing) {
  const auto dir = test_dir("display_bad");
  const auto scene = write_text(dir / "s.json", scene_text());
  for (const char* name : {"x.bmp", "x.exr", "x"}) {
    const RunResult r = run_relray("render " + scene.string() + " --display " + (dir / name).string());
    EXPECT_EQ(r.exit_code, 1) << name << ": " << r.output;
    EXPECT_EQ(r.output.rfind("relray: error: " + (dir / name).string() +
                                 ": expected a display image name ending in .png, .jpg, .jpeg, .tif or .tiff",
                             0),
              0u)
        << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
  const RunResult v =
      run_relray("render " + scene.string() + " --display " + (dir / "v.png").string() + " --view vivid");
  EXPECT_EQ(v.exit_code, 1) << v.output;
  EXPECT_NE(v.output.find("no view 'vivid' on display sRGB; expected one of: standard, filmic, raw"),
            std::string::npos)
      << v.output;
  EXPECT_EQ(std::count(v.output.begin(), v.output.end(), '\n'), 1) << v.output;
  EXPECT_EQ(files_in(dir), 0u) << "a refused display name left files (the EXR is not rendered either)";

  // `relray display`: a missing EXR, a bad output name.
  const RunResult m = run_relray("display " + (dir / "none.exr").string() + " " + (dir / "m.png").string());
  EXPECT_EQ(m.exit_code, 1) << m.output;
  EXPECT_NE(m.output.find("relray: error: " + (dir / "none.exr").string() + ": cannot read"),
            std::string::npos)
      << m.output;
  EXPECT_EQ(std::count(m.output.begin(), m.output.end(), '\n'), 1) << m.output;
  const RunResult g = run_relray("display " + (dir / "none.exr").string() + " " + (dir / "m.gif").string());
  EXPECT_EQ(g.exit_code, 1) << g.output;
  EXPECT_NE(g.output.find("m.gif: expected a display image name"), std::string::npos) << g.output;
  EXPECT_EQ(files_in(dir), 0u);

  // Display options without --display are command-line errors.
  const RunResult x = run_relray("render " + scene.string() + " --exposure 2");
  EXPECT_EQ(x.exit_code, 2) << x.output;
  EXPECT_EQ(files_in(dir), 0u);
}

} // namespace
} // namespace relray::e2e
