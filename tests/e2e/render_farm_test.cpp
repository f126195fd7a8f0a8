// The render-farm and video tools of tools/ run as a user runs them: the Slurm array script
// (its tasks simulated by setting the variables Slurm sets), the GNU parallel line of
// docs/worldlines.md with tools/frame-ranges.sh, and tools/frames-to-video.sh (ffmpeg,
// oiiotool). The frames of the split runs must equal those of one run byte for byte.
#include "e2e_util.h"

#include <algorithm>
#include <gtest/gtest.h>

namespace relray::e2e {
namespace {

const std::string kSource = RELRAY_SOURCE_DIR;
const std::string kScene = kSource + "/scenes/default.json";
const std::string kWorldline = kSource + "/scenes/worldline_hyperbolic.csv";
const std::string kArgs =
    kScene + " --worldline " + kWorldline +
    " --fps 0.25 --spp 2 --set 'camera.resolution=[40,24]' --set 'output.aovs=[\"doppler\"]'";

bool have(const std::string& program) { return run_command("command -v " + program).exit_code == 0; }

std::string frame(int k) {
  char b[32];
  std::snprintf(b, sizeof b, "f.%04d.exr", k);
  return b;
}

// The reference: frames 0:6 in one run, in a folder of the calling test's own (ctest runs
// tests in parallel).
std::filesystem::path one_run(const std::string& name) {
  const auto dir = test_dir(name + "_one");
  const RunResult r =
      run_relray("render " + kArgs + " --frames 0:6 --reproducible -o " + (dir / "f.%04d.exr").string());
  if (r.exit_code != 0) throw std::runtime_error(r.output);
  return dir;
}

TEST(RenderFarm, SlurmArrayTasksEqualOneRun) {
  const auto ref = one_run("farm_slurm");
  const auto dir = test_dir("farm_slurm");
  // Three tasks of an array 4-6 (not starting at 0), as Slurm would run them, 7 frames.
  for (int id = 4; id <= 6; ++id) {
    const RunResult r = run_command("cd " + dir.string() + " && RELRAY=" + RELRAY_CLI +
                                    " SLURM_ARRAY_TASK_ID=" + std::to_string(id) +
                                    " SLURM_ARRAY_TASK_MIN=4 SLURM_ARRAY_TASK_COUNT=3 " +
                                    "SLURM_CPUS_PER_TASK=" + std::to_string(id - 3) + " bash " + kSource +
                                    "/tools/slurm-frames.sh --frames 0:6 " + kArgs + " -o f.%04d.exr");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("task " + std::to_string(id) + " of 3"), std::string::npos) << r.output;
  }
  for (int k = 0; k <= 6; ++k)
    EXPECT_EQ(read_bytes(ref / frame(k)), read_bytes(dir / frame(k))) << frame(k);
  // A re-submitted task skips what is complete.
  const RunResult again = run_command("cd " + dir.string() + " && RELRAY=" + RELRAY_CLI +
                                      " SLURM_ARRAY_TASK_ID=0 SLURM_ARRAY_TASK_COUNT=3 bash " + kSource +
                                      "/tools/slurm-frames.sh --frames 0:6 " + kArgs + " -o f.%04d.exr");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("skipped (--resume)"), std::string::npos) << again.output;
  // Outside an array it says so, in one line.
  const RunResult bare = run_command("bash " + kSource + "/tools/slurm-frames.sh --frames 0:6 " + kArgs);
  EXPECT_EQ(bare.exit_code, 1);
  EXPECT_NE(bare.output.find("not a Slurm array task"), std::string::npos) << bare.output;
}

// A job of one frame prepares only what its frame needs (the Planck tables over its own
// Doppler factors, node counts from the whole worldline: issue 27 item 1), and its bytes
// are the whole run's frame, at every speed along the worldline.
TEST(RenderFarm, AOneFrameJobEqualsTheWholeRunsFrame) {
  const auto ref = one_run("farm_single");
  const auto dir = test_dir("farm_single");
  for (int k : {0, 3, 6}) {
    const RunResult r =
        run_relray("render " + kArgs + " --frames " + std::to_string(k) + ":" + std::to_string(k) +
                   " --reproducible --threads 1 -o " + (dir / "f.%04d.exr").string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(read_bytes(ref / frame(k)), read_bytes(dir / frame(k))) << frame(k);
  }
}

TEST(RenderFarm, FrameRangesSplitsContiguously) {
  const RunResult r = run_command("bash " + kSource + "/tools/frame-ranges.sh 3:12 4");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "3:6\n7:10\n11:12\n");
  for (const char* bad : {"12:3 4", "0:9 0", "a:b 2", "0:9"})
    EXPECT_EQ(run_command("bash " + kSource + "/tools/frame-ranges.sh " + bad).exit_code, 1) << bad;
}

// docs/worldlines.md's GNU parallel line, with this test's scene arguments.
TEST(RenderFarm, GnuParallelChunksEqualOneRun) {
  if (!have("parallel")) GTEST_SKIP() << "GNU parallel is not installed (tools/install-deps.sh installs it)";
  const auto ref = one_run("farm_parallel");
  const auto dir = test_dir("farm_parallel");
  const RunResult r = run_command(
      "cd " + dir.string() + " && bash " + kSource + "/tools/frame-ranges.sh 0:6 3 | parallel -q -j 2 " +
      RELRAY_CLI + " render " + kArgs + " --reproducible --threads 1 -o 'f.%04d.exr' --frames {}");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (int k = 0; k <= 6; ++k)
    EXPECT_EQ(read_bytes(ref / frame(k)), read_bytes(dir / frame(k))) << frame(k);
}

TEST(FramesToVideo, WritesAnMp4WithEveryFrameAndAContactSheet) {
  if (!have("ffmpeg")) GTEST_SKIP() << "ffmpeg is not installed (tools/install-deps.sh installs it)";
  const auto ref = one_run("farm_video");
  const auto dir = test_dir("farm_video");
  const std::string tool = "bash " + kSource + "/tools/frames-to-video.sh --relray " + RELRAY_CLI;
  const RunResult r = run_command(tool + " --fps 12 -o " + (dir / "v.mp4").string() + " --sheet " +
                                  (dir / "sheet.png").string() + " --sheet-count 4 --sheet-columns 2 " +
                                  (ref / "f.*.exr").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // One exposure for all frames, chosen on the middle frame and printed for reuse.
  EXPECT_NE(r.output.find("automatic on key frame 3"), std::string::npos) << r.output;
  // ffprobe counts the decoded frames: all seven, at the frame size padded to even.
  const RunResult probe = run_command("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                                      "stream=nb_read_frames,width,height,r_frame_rate -of csv=p=0 " +
                                      (dir / "v.mp4").string());
  ASSERT_EQ(probe.exit_code, 0) << probe.output;
  EXPECT_EQ(probe.output, "40,24,12/1,7\n");
  // The sheet: 2 x 2 tiles of 40 x 24 with 4 pixels between them.
  auto in = OIIO::ImageInput::open((dir / "sheet.png").string());
  ASSERT_TRUE(in);
  EXPECT_EQ(in->spec().width, 2 * 40 + 4);
  EXPECT_EQ(in->spec().height, 2 * 24 + 4);
  // Evenly spaced tiles, first and last included.
  for (const char* f : {"f.0000.exr", "f.0002.exr", "f.0004.exr", "f.0006.exr"})
    EXPECT_NE(r.output.find(f), std::string::npos) << r.output;
  // Bad input: one line, exit 1, nothing written.
  for (const std::string& bad :
       {" -o " + (dir / "w.mp4").string() + " " + (dir / "missing.exr").string(),
        " -o " + (dir / "w.avi").string() + " " + (ref / "f.0000.exr").string(),
        " --fps 0 -o " + (dir / "w.mp4").string() + " " + (ref / "f.0000.exr").string()}) {
    const RunResult b = run_command(tool + bad);
    EXPECT_EQ(b.exit_code, 1) << bad << ": " << b.output;
    EXPECT_EQ(std::count(b.output.begin(), b.output.end(), '\n'), 1) << b.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "w.mp4"));
  }
}

} // namespace
} // namespace relray::e2e

namespace relray::e2e {
namespace {

// The display images of `render --display` (one exposure for the sequence) made into a
// video as they are, and a contact sheet whose labels fit frames of 40 x 24: every label
// pixel (where the tile differs from its frame) lies inside the tile, off its right and
// bottom edges, and there are some.
TEST(FramesToVideo, UsesTheSequencesDisplayImagesAndLabelsFitSmallFrames) {
  if (!have("ffmpeg")) GTEST_SKIP() << "ffmpeg is not installed (tools/install-deps.sh installs it)";
  const auto dir = test_dir("farm_video_png");
  const RunResult r0 =
      run_relray("render " + kArgs + " --frames 0:6 --reproducible -o " + (dir / "f.%04d.exr").string() +
                 " --display " + (dir / "f.%04d.png").string());
  ASSERT_EQ(r0.exit_code, 0) << r0.output;
  const std::string tool = "bash " + kSource + "/tools/frames-to-video.sh";
  const RunResult r = run_command(tool + " --fps 12 -o " + (dir / "v.mp4").string() + " --sheet " +
                                  (dir / "sheet.png").string() + " --sheet-count 4 --sheet-columns 2 " +
                                  (dir / "f.*.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("the display images' own, one for all 7 frames"), std::string::npos) << r.output;
  const RunResult probe = run_command("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                                      "stream=nb_read_frames,width,height -of csv=p=0 " +
                                      (dir / "v.mp4").string());
  EXPECT_EQ(probe.output, "40,24,7\n");
  auto read = [](const std::filesystem::path& p, int& w, int& h) {
    auto in = OIIO::ImageInput::open(p.string());
    if (!in) throw std::runtime_error("cannot open " + p.string());
    w = in->spec().width;
    h = in->spec().height;
    std::vector<unsigned char> px(size_t(w) * size_t(h) * 3);
    in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data());
    return px;
  };
  int sw = 0, sh = 0, fw = 0, fh = 0;
  const std::vector<unsigned char> sheet = read(dir / "sheet.png", sw, sh);
  ASSERT_EQ(sw, 2 * 40 + 4);
  const char* tiles[] = {"f.0000.png", "f.0002.png", "f.0004.png", "f.0006.png"};
  for (int t = 0; t < 4; ++t) {
    const std::vector<unsigned char> f = read(dir / tiles[t], fw, fh);
    const int ox = (t % 2) * (40 + 4), oy = (t / 2) * (24 + 4);
    int max_x = -1, max_y = -1, changed = 0;
    for (int y = 0; y < fh; ++y)
      for (int x = 0; x < fw; ++x)
        for (int c = 0; c < 3; ++c)
          if (sheet[(size_t(oy + y) * size_t(sw) + size_t(ox + x)) * 3 + size_t(c)] !=
              f[(size_t(y) * size_t(fw) + size_t(x)) * 3 + size_t(c)]) {
            ++changed;
            max_x = std::max(max_x, x);
            max_y = std::max(max_y, y);
          }
    EXPECT_GT(changed, 0) << tiles[t] << ": no label";
    EXPECT_LT(max_x, fw - 1) << tiles[t] << ": the label reaches the right edge";
    EXPECT_LT(max_y, fh - 1) << tiles[t] << ": the label reaches the bottom edge";
  }
  // Frames of two kinds, or an exposure for display images, are refused in one line.
  for (const std::string& bad :
       {" -o " + (dir / "w.mp4").string() + " " + (dir / "f.0000.png").string() + " " +
            (dir / "f.0001.exr").string(),
        " --exposure 1 -o " + (dir / "w.mp4").string() + " " + (dir / "f.0000.png").string()}) {
    const RunResult b = run_command(tool + bad);
    EXPECT_EQ(b.exit_code, 1) << b.output;
    EXPECT_EQ(std::count(b.output.begin(), b.output.end(), '\n'), 1) << b.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "w.mp4"));
  }
}

} // namespace
} // namespace relray::e2e
