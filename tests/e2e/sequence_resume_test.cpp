// `render --worldline --resume` through the real CLI (issue 27 item 2): a frame file is kept
// only when it is complete, not partial, and its metadata says it is this frame of this
// job; anything else is rendered again, with a line saying why, and then equals the frame
// of an uninterrupted run byte for byte. And the frame count's bound (item 3): refused
// above the documented limit, naming the span and the fps, before anything is written.
#include "e2e_util.h"

#include <gtest/gtest.h>
#include <regex>

namespace relray::e2e {
namespace {

const std::string kScene = std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json";
const std::string kWorldline = std::string(RELRAY_SOURCE_DIR) + "/scenes/worldline_hyperbolic.csv";
const std::string kSmall =
    " --spp 2 --reproducible --set 'camera.resolution=[40,24]' --set 'output.aovs=[\"doppler\"]'";

std::string seq(const std::filesystem::path& dir, const std::string& worldline, const std::string& extra) {
  return "render " + kScene + " --worldline " + worldline + " -o " + (dir / "f.%03d.exr").string() + kSmall +
         " " + extra;
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1))
    ++n;
  return n;
}

// Copies an EXR through OIIO with one string attribute added (as another program would).
void copy_with_attribute(const std::filesystem::path& from, const std::filesystem::path& to,
                         const std::string& name, const std::string& value) {
  auto in = OIIO::ImageInput::open(from.string());
  ASSERT_TRUE(in);
  OIIO::ImageSpec spec = in->spec();
  std::vector<float> px(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
  ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data()));
  in->close();
  spec.attribute(name, value);
  spec.set_format(OIIO::TypeDesc::FLOAT);
  auto out = OIIO::ImageOutput::create(to.string());
  ASSERT_TRUE(out);
  ASSERT_TRUE(out->open(to.string(), spec));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
  out->close();
}

TEST(SequenceResume, KeepsOnlyThisFrameOfThisJob) {
  const auto ref = test_dir("resume_ref"), dir = test_dir("resume_job");
  ASSERT_EQ(run_relray(seq(ref, kWorldline, "--fps 0.25 --frames 0:4")).exit_code, 0);
  for (int k = 0; k <= 4; ++k) {
    const std::string f = "f.00" + std::to_string(k) + ".exr";
    std::filesystem::copy_file(ref / f, dir / f);
  }
  // Frame 1: another frame's file of the same size. Frame 2: marked partial. Frame 3: cut
  // short. Frame 0 and 4: this job's, kept.
  std::filesystem::copy_file(ref / "f.000.exr", dir / "f.001.exr",
                             std::filesystem::copy_options::overwrite_existing);
  copy_with_attribute(ref / "f.002.exr", dir / "f.002.exr", "relray:partial", "stopped early: test");
  {
    const std::string bytes = read_bytes(ref / "f.003.exr");
    write_text(dir / "f.003.exr", bytes.substr(0, bytes.size() / 2));
  }
  const RunResult r = run_relray(seq(dir, kWorldline, "--fps 0.25 --frames 0:4 --resume"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(count(r.output, "skipped (--resume)"), 2u) << r.output;
  EXPECT_NE(r.output.find("frame 1: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("relray:frame is '0', this job's is '1'; rendering it again"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("marked relray:partial"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("does not read back complete"), std::string::npos) << r.output;
  for (int k = 0; k <= 4; ++k) {
    const std::string f = "f.00" + std::to_string(k) + ".exr";
    EXPECT_EQ(read_bytes(ref / f), read_bytes(dir / f)) << f;
  }
  // Each frame records the worldline's sha256 (of its bytes, sha256sum's digest).
  const RunResult sum = run_command("sha256sum " + kWorldline + " | cut -c1-64");
  ASSERT_EQ(sum.exit_code, 0);
  EXPECT_EQ(std::string(read_exr(dir / "f.004.exr").spec.get_string_attribute("relray:worldline_sha256")) +
                "\n",
            sum.output);
}

TEST(SequenceResume, AnotherJobsFramesAreRenderedAgain) {
  const auto dir = test_dir("resume_other");
  ASSERT_EQ(run_relray(seq(dir, kWorldline, "--fps 0.25 --frames 0:1")).exit_code, 0);
  const std::string f1 = read_bytes(dir / "f.001.exr");
  // The same rows with a comment added: another file (its sha256), the same frames.
  const auto copy = write_text(dir / "copy.csv", read_bytes(kWorldline) + "# a comment\n");
  struct Case {
    std::string args, why;
  };
  const std::vector<Case> cases = {
      {seq(dir, kWorldline, "--fps 0.25 --frames 0:1 --resume --seed 7"),
       "relray:seed is '1', this job's is '7'"},
      {std::regex_replace(seq(dir, kWorldline, "--fps 0.25 --frames 0:1 --resume"), std::regex(" --spp 2 "),
                          " --spp 4 "),
       "relray:spp is '2', this job's is '4'"},
      {seq(dir, kWorldline, "--fps 0.5 --frames 0:1 --resume"), "relray:tau is '4', this job's is '2'"},
      {seq(dir, copy.string(), "--fps 0.25 --frames 0:1 --resume"),
       "relray:worldline_sha256 differs from this job's"},
      {seq(dir, kWorldline, "--fps 0.25 --frames 0:1 --resume --set render.effects.searchlight=false"),
       "relray:overrides differs from this job's"},
  };
  for (const Case& c : cases) {
    // Back to the first job's frames, then the other job resumes on them.
    ASSERT_EQ(run_relray(seq(dir, kWorldline, "--fps 0.25 --frames 0:1")).exit_code, 0);
    const RunResult r = run_relray(c.args);
    ASSERT_EQ(r.exit_code, 0) << c.args << "\n" << r.output;
    EXPECT_EQ(count(r.output, "skipped (--resume)"), c.why.find("tau") != std::string::npos ? 1u : 0u)
        << c.args << "\n"
        << r.output; // frame 0 has tau 0 at any fps: it is the same frame
    EXPECT_NE(r.output.find(c.why), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_NE(read_bytes(dir / "f.001.exr"), f1) << c.args;
  }
  // And the first job's own frames are kept.
  ASSERT_EQ(run_relray(seq(dir, kWorldline, "--fps 0.25 --frames 0:1")).exit_code, 0);
  const RunResult same = run_relray(seq(dir, kWorldline, "--fps 0.25 --frames 0:1 --resume"));
  EXPECT_EQ(count(same.output, "skipped (--resume)"), 2u) << same.output;
  EXPECT_EQ(read_bytes(dir / "f.001.exr"), f1);
}

// A worldline at rest from tau 0 to `end` (two rows: an inertial step is exact).
std::filesystem::path rest_worldline(const std::filesystem::path& dir, const std::string& end) {
  return write_text(
      dir / ("rest_" + end + ".csv"),
      "# relray-worldline/1 units: c = 1, lengths in scene units, tau and t in scene units / c\n"
      "tau,t,x,y,z,ux,uy,uz\n0,0,0,1.2,0,0,0,0\n" +
          end + "," + end + ",0,1.2,0,0,0,0\n");
}

TEST(SequenceFrameCount, RefusedAboveTheLimitNamingSpanAndFps) {
  const auto dir = test_dir("seq_count");
  struct Case {
    std::string end, fps, expect;
  };
  const std::vector<Case> cases = {
      // The cases: 1e8 long at fps 1 (out of memory before), and span x fps >= 2^63
      // (exit 0 and nothing before).
      {"1e8", "1",
       "--fps 1: the worldline " + (dir / "rest_1e8.csv").string() +
           " spans 1e+08 of proper time (tau 0 to 1e+08), which at 1 frames per unit of "
           "proper time makes 100000001 frames, more than the 1000000"},
      {"1e8", "1e20", "makes about 1e+28 frames, more than the 1000000"},
      {"1e300", "1e300", "makes about inf frames"},
      {"1000000", "1", "makes 1000001 frames, more than the 1000000"},
  };
  for (const Case& c : cases) {
    const RunResult r = run_relray(seq(dir, rest_worldline(dir, c.end).string(), "--fps " + c.fps));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
  // At the limit: 1000000 frames (0 to 999999), listed lazily; the last one renders.
  const RunResult r =
      run_relray(seq(dir, rest_worldline(dir, "999999").string(), "--fps 1 --frames 999999:999999"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("frame 999999 (1/1), tau 999999"), std::string::npos) << r.output;
  EXPECT_EQ(read_exr(dir / "f.999999.exr").spec.get_int_attribute("relray:frame"), 999999);
  size_t exr = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    exr += e.path().extension() == ".exr";
  EXPECT_EQ(exr, 1u);
}

} // namespace
} // namespace relray::e2e
