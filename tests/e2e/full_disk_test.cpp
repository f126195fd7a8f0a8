// Issue 24, item 1: every file relray writes goes through one checked writer
// (util/atomic_file.h). On a real full tmpfs, each command and format must fail with
// exit 1 and one line naming the file and the system's reason, leave the old file of that
// name untouched, and leave no temporary file behind.
//
// Mounting a tmpfs needs root (CI runs as root, in its fresh root too). Elsewhere the test
// is skipped with the reason, unless RELRAY_REQUIRE_TMPFS=1 (set by .ci/run), which makes a
// failed mount a failure: CI cannot pass with these checks silently skipped.
#include "e2e_util.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

namespace relray::e2e {
namespace {

const std::string kSource = RELRAY_SOURCE_DIR;
const std::string kScene = kSource + "/scenes/default.json";
const std::string kSmall = " --set camera.resolution=[64,36] --spp 2";

// A tmpfs mounted at <test dir>/full, filled to the last byte.
class FullDisk : public ::testing::Test {
protected:
  void SetUp() override {
    // One folder per test: ctest runs them in parallel.
    base_ =
        test_dir(std::string("full_disk_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    full_ = base_ / "full";
    std::filesystem::create_directories(full_);
    if (::mount("tmpfs", full_.c_str(), "tmpfs", 0, "size=256k,mode=0777") != 0) {
      const std::string why = std::string("cannot mount a tmpfs (") + std::strerror(errno) + ")";
      const char* req = std::getenv("RELRAY_REQUIRE_TMPFS");
      if (req && std::string(req) == "1") FAIL() << why << " and RELRAY_REQUIRE_TMPFS=1";
      GTEST_SKIP() << why << ": the full-disk checks need root";
    }
    mounted_ = true;
    // The inputs the commands read, made on the ordinary disk.
    in_exr_ = base_ / "in.exr";
    other_exr_ = base_ / "other.exr";
    ASSERT_EQ(run_relray("render " + kScene + kSmall + " -o " + in_exr_.string()).exit_code, 0);
    ASSERT_EQ(run_relray("render " + kScene + kSmall + " --seed 2 -o " + other_exr_.string()).exit_code, 0);
  }
  void TearDown() override {
    if (mounted_) ::umount2(full_.c_str(), MNT_DETACH);
  }

  // Pre-creates `name` in the full folder with "old" (the file that must survive), then
  // fills every byte left.
  std::filesystem::path old_file(const std::string& name) {
    const auto p = full_ / name;
    write_text(p, "old");
    return p;
  }
  void fill() {
    const auto filler = full_ / "filler";
    const int fd = ::open(filler.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    ASSERT_GE(fd, 0);
    std::vector<char> block(4096, 'x');
    while (::write(fd, block.data(), block.size()) > 0) {
    }
    while (::write(fd, block.data(), 1) > 0) {
    }
    ::close(fd);
  }
  void make_room() { std::filesystem::remove(full_ / "filler"); }

  // The command failed as a full disk should make it fail: exit 1 (2 for diff, whose 1
  // means "the images differ"), the one error line, no success line for the file.
  void expect_refused(const RunResult& r, const std::filesystem::path& target, const std::string& what,
                      int code = 1) {
    EXPECT_EQ(r.exit_code, code) << what << ": " << r.output;
    const std::string err = "relray: error: " + target.string() + ": cannot write: No space left on device\n";
    EXPECT_NE(r.output.find(err), std::string::npos) << what << ": " << r.output;
    EXPECT_EQ(r.output.find("-> " + target.string()), std::string::npos)
        << what << " printed a success line: " << r.output;
    EXPECT_EQ(read_bytes(target), "old") << what << ": the old file was not kept";
    for (const auto& e : std::filesystem::directory_iterator(full_))
      EXPECT_NE(e.path().filename().string()[0], '.') << what << " left " << e.path();
  }

  std::filesystem::path base_, full_, in_exr_, other_exr_;
  bool mounted_ = false;
};

TEST_F(FullDisk, DisplayImagesOfEveryFormatKeepTheOldFile) {
  for (const char* ext : {"png", "jpg", "tif"}) {
    const auto t = old_file(std::string("d.") + ext);
    fill();
    expect_refused(run_relray("display " + in_exr_.string() + " " + t.string()), t,
                   std::string("display ") + ext);
    make_room();
  }
}

TEST_F(FullDisk, RenderExrSpectralExrAndDisplay) {
  const auto exr = old_file("o.exr");
  fill();
  expect_refused(run_relray("render " + kScene + kSmall + " -o " + exr.string()), exr, "render -o");
  make_room();
  // The display image after a good EXR: the EXR on the ordinary disk is written, the
  // display image fails.
  const auto png = old_file("r.png");
  fill();
  expect_refused(run_relray("render " + kScene + kSmall + " -o " + (base_ / "r.exr").string() +
                            " --display " + png.string()),
                 png, "render --display");
  make_room();
  // A spectral EXR that cannot be written: the RGB EXR of the pair, on a disk with room,
  // is not renamed either (the two appear together or not at all).
  const auto rgb = base_ / "pair.exr";
  write_text(rgb, "old");
  const auto spectral = old_file("s.exr");
  fill();
  expect_refused(run_relray("render " + kScene + kSmall + " -o " + rgb.string() + " --spectral-exr " +
                            spectral.string()),
                 spectral, "render --spectral-exr");
  EXPECT_EQ(read_bytes(rgb), "old") << "the RGB EXR of a pair whose spectral EXR failed was renamed";
  for (const auto& e : std::filesystem::directory_iterator(base_))
    EXPECT_NE(e.path().filename().string()[0], '.') << "left " << e.path();
}

TEST_F(FullDisk, SequenceFramesSpectrumPlotDiffImageTraceWorldlineAndExport) {
  const auto frame = old_file("f.0000.exr");
  fill();
  expect_refused(run_relray("render " + kScene + kSmall + " --worldline " + kSource +
                            "/scenes/worldline_hyperbolic.csv --frames 0:0 --fps 1 -o " +
                            (full_ / "f.%04d.exr").string()),
                 frame, "sequence frame");
  make_room();

  const auto plot = old_file("p.png");
  fill();
  expect_refused(
      run_relray("spectrum '{\"planck\": {\"temperature_K\": 5000}}' --doppler 1.5 -o " + plot.string()),
      plot, "spectrum -o");
  make_room();

  const auto diff = old_file("x.png");
  fill();
  const RunResult d =
      run_relray("diff " + in_exr_.string() + " " + other_exr_.string() + " --diff-image " + diff.string());
  expect_refused(d, diff, "diff --diff-image", 2);
  make_room();

  const auto rays = write_text(base_ / "rays.csv",
                               "# relray-rays/1 units: c = 1, lengths in scene units, t in scene units / c\n"
                               "t,x,y,z,dx,dy,dz\n0,0,0,0,0,0,1\n0,0,0,0,0,1,0\n");
  const auto trace = old_file("t.csv");
  fill();
  expect_refused(run_relray("trace " + kScene + " --rays " + rays.string() + " -o " + trace.string()), trace,
                 "trace -o");
  make_room();

  const auto wl = old_file("w.csv");
  fill();
  expect_refused(run_relray("worldline " + kSource + "/scenes/fig8_profile.json -o " + wl.string()), wl,
                 "worldline -o");
  make_room();

  const auto glb = old_file("e.glb");
  fill();
  expect_refused(run_relray("export " + kScene + " -o " + glb.string()), glb, "export -o");
}

// The same commands with room succeed: the refusals above are the disk's doing.
TEST_F(FullDisk, WithRoomTheSameCommandsWrite) {
  const auto png = full_ / "d.png";
  const RunResult r = run_relray("display " + in_exr_.string() + " " + png.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_bytes(png).substr(1, 3), "PNG");
  const RunResult w =
      run_relray("worldline " + kSource + "/scenes/fig8_profile.json -o " + (full_ / "w.csv").string());
  EXPECT_EQ(w.exit_code, 0) << w.output;
}

} // namespace
} // namespace relray::e2e
