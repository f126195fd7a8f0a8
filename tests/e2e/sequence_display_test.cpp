// `render --worldline ... --display d.%03d.png` through the real CLI (issue 27 item 4): a
// display image per frame, all at one exposure (given, or chosen once on a key frame of
// the whole sequence, so that jobs splitting the sequence choose the same), recorded in
// each PNG and in a sidecar, each image equal to what `relray display` makes of the frame's
// EXR at that exposure. Images are read back with OpenImageIO.
#include "e2e_util.h"

#include <gtest/gtest.h>
#include <regex>

namespace relray::e2e {
namespace {

const std::string kScene = std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json";
const std::string kWorldline = std::string(RELRAY_SOURCE_DIR) + "/scenes/worldline_hyperbolic.csv";
const std::string kSmall =
    " --spp 2 --reproducible --set 'camera.resolution=[40,24]' --set 'output.aovs=[\"doppler\"]'";

std::string seq(const std::filesystem::path& dir, const std::string& extra) {
  return "render " + kScene + " --worldline " + kWorldline + " --fps 0.25 -o " +
         (dir / "f.%03d.exr").string() + " --display " + (dir / "d.%03d.png").string() + kSmall + " " + extra;
}

std::string png(int k) { return "d.00" + std::to_string(k) + ".png"; }

struct Png {
  OIIO::ImageSpec spec;
  std::vector<unsigned char> px;
};

Png read_png(const std::filesystem::path& p) {
  Png r;
  auto in = OIIO::ImageInput::open(p.string());
  if (!in) throw std::runtime_error("cannot open " + p.string());
  r.spec = in->spec();
  r.px.resize(size_t(r.spec.width) * size_t(r.spec.height) * size_t(r.spec.nchannels));
  if (!in->read_image(0, 0, 0, r.spec.nchannels, OIIO::TypeDesc::UINT8, r.px.data()))
    throw std::runtime_error("cannot read " + p.string());
  return r;
}

double ev_in(const std::string& output) {
  std::smatch m;
  const std::regex re(R"(exposure EV (-?[0-9.]+) \(automatic on key frame (\d+))");
  if (!std::regex_search(output, m, re)) return NAN;
  return std::stod(m[1]);
}

TEST(SequenceDisplay, OneExposureFromTheKeyFrameForEveryFrameAndEveryJob) {
  const auto one = test_dir("seqdisp_one"), split = test_dir("seqdisp_split"), key = test_dir("seqdisp_key");
  // Key frame 3 (frame 5, the default, is inside the sphere ahead: black).
  const RunResult a = run_relray(seq(one, "--frames 0:2 --key-frame 3"));
  ASSERT_EQ(a.exit_code, 0) << a.output;
  EXPECT_NE(a.output.find("automatic on key frame 3: Y at percentile 99"), std::string::npos) << a.output;
  const double ev = ev_in(a.output);
  ASSERT_TRUE(std::isfinite(ev)) << a.output;
  // The key frame's own EXR, shown by `relray display` with its automatic exposure: the
  // same EV.
  ASSERT_EQ(run_relray("render " + kScene + " --worldline " + kWorldline + " --fps 0.25 --frames 3:3 -o " +
                       (key / "f.%03d.exr").string() + kSmall)
                .exit_code,
            0);
  const RunResult k = run_relray("display " + (key / "f.003.exr").string() + " " + (key / "k.png").string());
  ASSERT_EQ(k.exit_code, 0) << k.output;
  char want[64];
  std::snprintf(want, sizeof want, "exposure EV %.4f (auto", ev);
  EXPECT_NE(k.output.find(want), std::string::npos) << k.output << " vs " << ev;
  char evt[32];
  std::snprintf(evt, sizeof evt, "%.4f", ev);
  for (int f = 0; f <= 2; ++f) {
    // Each image: recorded at that EV, equal to `relray display f.exr --exposure EV`.
    const Png p = read_png(one / png(f));
    EXPECT_EQ(std::string(p.spec.get_string_attribute("relray:display_exposure")), evt) << f;
    EXPECT_EQ(std::string(p.spec.get_string_attribute("relray:frame")), std::to_string(f));
    EXPECT_NE(std::string(p.spec.get_string_attribute("relray:display_exposure_source"))
                  .find("automatic on key frame 3"),
              std::string::npos);
    char e[32];
    std::snprintf(e, sizeof e, "%.4f", ev);
    const auto mine = one / ("mine" + std::to_string(f) + ".png");
    ASSERT_EQ(run_relray("display " + (one / ("f.00" + std::to_string(f) + ".exr")).string() + " " +
                         mine.string() + " --exposure " + e)
                  .exit_code,
              0);
    EXPECT_EQ(read_png(mine).px, p.px) << f;
  }
  // The frames' brightness changes (the searchlight effect), not the exposure.
  EXPECT_NE(read_png(one / png(0)).px, read_png(one / png(2)).px);
  // The sidecar records the choice.
  const std::string side = read_bytes(one / "d.display.json");
  EXPECT_NE(side.find("\"key_frame\": 3"), std::string::npos) << side;
  EXPECT_NE(side.find("\"exposure\": \"automatic\""), std::string::npos) << side;
  EXPECT_NE(side.find("\"exposure_ev\": " + std::to_string(ev).substr(0, 4)), std::string::npos) << side;
  // Two jobs (one of them with the key frame inside its range) choose the same exposure
  // and write the same images.
  const RunResult b1 = run_relray(seq(split, "--frames 0:1 --key-frame 3 --threads 1"));
  const RunResult b2 = run_relray(seq(split, "--frames 2:4 --key-frame 3 --threads 2"));
  ASSERT_EQ(b1.exit_code, 0) << b1.output;
  ASSERT_EQ(b2.exit_code, 0) << b2.output;
  EXPECT_EQ(ev_in(b1.output), ev);
  EXPECT_EQ(ev_in(b2.output), ev);
  for (int f = 0; f <= 2; ++f) {
    EXPECT_EQ(read_bytes(one / png(f)), read_bytes(split / png(f))) << f;
    EXPECT_EQ(read_bytes(one / ("f.00" + std::to_string(f) + ".exr")),
              read_bytes(split / ("f.00" + std::to_string(f) + ".exr")))
        << f;
  }
  // The same sidecar but for the folder in the display name.
  EXPECT_EQ(std::regex_replace(read_bytes(one / "d.display.json"), std::regex("seqdisp_one"), "X"),
            std::regex_replace(read_bytes(split / "d.display.json"), std::regex("seqdisp_split"), "X"));
  // --resume keeps the frames and remakes a missing display image from the kept EXR.
  std::filesystem::remove(split / png(1));
  const RunResult r = run_relray(seq(split, "--frames 0:2 --key-frame 3 --resume"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("skipped (--resume)"), std::string::npos) << r.output;
  EXPECT_EQ(read_bytes(one / png(1)), read_bytes(split / png(1)));
}

TEST(SequenceDisplay, AGivenExposureAndBadOptions) {
  const auto dir = test_dir("seqdisp_given");
  const RunResult a = run_relray(seq(dir, "--frames 0:1 --exposure -3.25"));
  ASSERT_EQ(a.exit_code, 0) << a.output;
  EXPECT_NE(a.output.find("exposure EV -3.2500 (given: --exposure -3.2500) for every frame"),
            std::string::npos)
      << a.output;
  for (int f = 0; f <= 1; ++f)
    EXPECT_EQ(std::string(read_png(dir / png(f)).spec.get_string_attribute("relray:display_exposure")),
              "-3.2500");
  EXPECT_NE(read_bytes(dir / "d.display.json").find("\"exposure\": \"given\""), std::string::npos);
  // Without --exposure or --key-frame: the worldline's middle frame (0 to 10: frame 5).
  const RunResult m = run_relray(seq(dir, "--frames 0:0"));
  ASSERT_EQ(m.exit_code, 0) << m.output;
  EXPECT_NE(m.output.find("(automatic on key frame 5: Y at percentile 99"), std::string::npos) << m.output;

  const auto bad = test_dir("seqdisp_bad");
  struct Case {
    std::string args, expect;
    int code;
  };
  const std::string base = "render " + kScene + " --worldline " + kWorldline +
                           " --fps 0.25 --frames 0:1 -o " + (bad / "f.%03d.exr").string() + kSmall;
  const std::vector<Case> cases = {
      {base + " --display " + (bad / "d.png").string(), "one frame number field", 2},
      {base + " --display " + (bad / "d.%03d.txt").string(), "expected a display image name ending in .png",
       1},
      {base + " --display " + (bad / "d.%03d.png").string() + " --key-frame 11", "has frames 0 to 10", 2},
      {base + " --key-frame 2", "--key-frame chooses the automatic exposure of --display", 2},
      {base + " --display " + (bad / "d.%03d.png").string() + " --view nosuch", "no view 'nosuch'", 1},
  };
  for (const Case& c : cases) {
    const RunResult r = run_relray(c.args);
    EXPECT_EQ(r.exit_code, c.code) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
  EXPECT_TRUE(std::filesystem::is_empty(bad)) << "nothing is written on an error";
}

} // namespace
} // namespace relray::e2e
