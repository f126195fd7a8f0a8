// Issue 24, item 2: SIGINT and SIGTERM stop a render within 0.5 s at any spp (the stop is
// read between batches of samples, not tiles), and the partial image keeps the samples
// finished so far: its spp channel gives each pixel's count, relray:partial says so, and a
// pixel's value is the mean of the samples it has.
#include "e2e_util.h"
#include "process_util.h"

#include <chrono>
#include <cmath>
#include <csignal>
#include <gtest/gtest.h>
#include <thread>

namespace relray::e2e {
namespace {

const std::string kSource = RELRAY_SOURCE_DIR;
constexpr double kMaxStopSeconds = 0.5;

struct Stopped {
  int code = -1;
  double seconds = 0.0; // from the signal to the process's end
  std::string output;
};

// Starts `relray render ... -v`, waits for the render to be under way, sends `sig` after
// `delay_ms` and times the process's end.
Stopped stop_render(std::vector<std::string> args, int sig, int delay_ms) {
  args.insert(args.begin(), "render");
  args.push_back("-v");
  Child c(args);
  EXPECT_TRUE(c.wait_for_output("AOVs:")) << c.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
  const auto t0 = std::chrono::steady_clock::now();
  c.signal(sig);
  Stopped s;
  s.code = c.wait();
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.output = c.output();
  return s;
}

// The spp channel of a partial image: counts that add up to what relray:partial states,
// spp for finished pixels, and at least one pixel stopped during its samples (a pixel of
// 2^24 samples takes seconds).
void expect_samples_stated(const Exr& e, std::uint64_t spp) {
  ASSERT_TRUE(e.channels.count("spp")) << "no spp channel in a partial image";
  const std::string partial = e.spec.get_string_attribute("relray:partial");
  ASSERT_FALSE(partial.empty());
  std::uint64_t full = 0, fewer = 0, total = 0;
  const auto& n = e.channels.at("spp");
  for (size_t p = 0; p < n.size(); ++p) {
    const float v = n[p];
    ASSERT_EQ(v, std::floor(v)) << p;
    ASSERT_GE(v, 0.0f);
    ASSERT_LE(double(v), double(spp));
    total += std::uint64_t(v);
    if (std::uint64_t(v) == spp) ++full;
    if (v > 0 && std::uint64_t(v) < spp) ++fewer;
    // A pixel with samples has light or at least coverage; one without is empty.
    if (v == 0) {
      EXPECT_EQ(e.channels.at("R")[p], 0.0f) << p;
      EXPECT_EQ(e.channels.at("A")[p], 0.0f) << p;
    } else {
      EXPECT_EQ(e.channels.at("A")[p], 1.0f) << p; // a pinhole: every sample has a ray
      EXPECT_TRUE(std::isfinite(e.channels.at("R")[p])) << p;
    }
  }
  EXPECT_GE(fewer, 1u) << partial;
  EXPECT_NE(partial.find(std::to_string(full) + " of " + std::to_string(n.size()) + " pixels have all " +
                         std::to_string(spp) + " samples"),
            std::string::npos)
      << partial;
  EXPECT_NE(partial.find("(" + std::to_string(total) + " samples in all)"), std::string::npos) << partial;
}

TEST(Cancel, SigtermStopsAHugeSppRenderWithinHalfASecondOnOneAndTwoThreads) {
  const auto dir = test_dir("cancel_spp");
  for (const char* threads : {"1", "2"}) {
    const auto exr = dir / (std::string("t") + threads + ".exr");
    const Stopped s = stop_render({kSource + "/scenes/default.json", "--spp", "16777216", "--threads",
                                   threads, "--set", "camera.resolution=[32,18]", "-o", exr.string()},
                                  SIGTERM, 400);
    EXPECT_EQ(s.code, 143) << s.output;
    EXPECT_LT(s.seconds, kMaxStopSeconds) << threads << " threads: " << s.output;
    EXPECT_NE(s.output.find("marked partial"), std::string::npos) << s.output;
    const Exr e = read_exr(exr);
    EXPECT_EQ(e.spec.get_string_attribute("relray:interrupted_by"), "SIGTERM");
    expect_samples_stated(e, 16777216);
  }
}

TEST(Cancel, CtrlCStopsASpectralRenderBetweenSamplesToo) {
  // The spectral image's loop (one ray at a time, per pixel) looks at the stop as often.
  const auto dir = test_dir("cancel_spectral");
  const Stopped s = stop_render({kSource + "/scenes/default.json", "--spp", "16777216", "--threads", "2",
                                 "--set", "camera.resolution=[16,9]", "-o", (dir / "rgb.exr").string(),
                                 "--spectral-exr", (dir / "spectral.exr").string()},
                                SIGINT, 400);
  EXPECT_EQ(s.code, 130) << s.output;
  EXPECT_LT(s.seconds, kMaxStopSeconds) << s.output;
  const Exr e = read_exr(dir / "rgb.exr");
  expect_samples_stated(e, 16777216);
  const Exr sp = read_exr(dir / "spectral.exr");
  EXPECT_EQ(sp.spec.get_string_attribute("relray:partial"), e.spec.get_string_attribute("relray:partial"));
}

TEST(Cancel, AFinishedRenderHasNoSppChannel) {
  const auto dir = test_dir("cancel_none");
  const RunResult r =
      run_relray("render " + kSource + "/scenes/default.json --spp 4 --set camera.resolution=[16,9] -o " +
                 (dir / "o.exr").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Exr e = read_exr(dir / "o.exr");
  EXPECT_EQ(e.channels.count("spp"), 0u);
  EXPECT_EQ(e.spec.find_attribute("relray:partial"), nullptr);
}

// SIGKILL cannot be caught: a render killed while writing leaves its temporary
// (".o.exr.<host>-<pid>-<n>.tmp"). The next write to the same name removes it, since its
// process is gone. The kill is swept over the render until it lands in the write.
TEST(Cancel, ATemporaryLeftBySigkillIsRemovedByTheNextWriteToThatName) {
  const auto dir = test_dir("cancel_sigkill");
  const auto exr = dir / "o.exr";
  const std::vector<std::string> args = {kSource + "/scenes/default.json",
                                         "--spp",
                                         "1",
                                         "--threads",
                                         "2",
                                         "--set",
                                         "camera.resolution=[2048,1536]",
                                         "--set",
                                         "output.aovs=[\"doppler\",\"depth\",\"normal\",\"world_direction\"]",
                                         "--set",
                                         "output.compression=\"none\"",
                                         "-o",
                                         exr.string(),
                                         "-v"};
  auto temporaries = [&] {
    std::vector<std::string> t;
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.path().filename().string()[0] == '.') t.push_back(e.path().filename().string());
    return t;
  };
  std::vector<std::string> a = args;
  a.insert(a.begin(), "render");
  // The kill goes to the moment the EXR's temporary appears (the write of ~200 MB
  // uncompressed takes far longer than the 1 ms poll), whatever the machine's load: the
  // probe file check_writable makes is gone before the plan (-v, "AOVs:") is printed.
  std::vector<std::string> left;
  for (int k = 1; k <= 5 && left.empty(); ++k) {
    std::filesystem::remove(exr);
    Child c(a);
    ASSERT_TRUE(c.wait_for_output("AOVs:")) << c.output();
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(300);
    while (temporaries().empty() && !std::filesystem::exists(exr) && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    c.signal(SIGKILL);
    c.wait();
    if (!std::filesystem::exists(exr)) left = temporaries();
  }
  ASSERT_FALSE(left.empty()) << "no SIGKILL of 5 landed during the EXR write";
  EXPECT_EQ(left.size(), 1u);
  EXPECT_NE(left[0].find(".o.exr."), std::string::npos) << left[0];
  const RunResult r = run_relray(
      "render " + kSource + "/scenes/default.json --spp 1 --set camera.resolution=[16,9] -o " + exr.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(temporaries().empty()) << "the killed render's temporary is still there";
}

} // namespace
} // namespace relray::e2e
