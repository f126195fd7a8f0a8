// Ctrl-C and SIGTERM in the middle of a frame sequence, through the real CLI and real
// signals, at moments spread over the frames' renders and writes: the process ends with
// 128 + the signal, says how many frames were written, and the folder holds exactly those
// frames, each complete and byte for byte the frame of an uninterrupted run, and no
// temporary file; `--resume` then keeps them and renders the rest, so that the sequence
// equals the uninterrupted one (docs/worldlines.md, "Interrupting and resuming").
#include "e2e_util.h"
#include "process_util.h"

#include <chrono>
#include <csignal>
#include <gtest/gtest.h>
#include <regex>
#include <thread>

namespace relray::e2e {
namespace {

const std::string kScene = std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json";
const std::string kWorldline = std::string(RELRAY_SOURCE_DIR) + "/scenes/worldline_hyperbolic.csv";
constexpr int kFrames = 10;

// The job's arguments: frames 0-9, each a few tens of milliseconds to render and write.
std::vector<std::string> job(const std::filesystem::path& dir) {
  return {"render",
          kScene,
          "--worldline",
          kWorldline,
          "--fps",
          "0.25",
          "--frames",
          "0:" + std::to_string(kFrames - 1),
          "-o",
          (dir / "f.%03d.exr").string(),
          "--spp",
          "4",
          "--reproducible",
          "--set",
          "camera.resolution=[240,135]"};
}

std::string shell_line(const std::vector<std::string>& args) {
  std::string s;
  for (const std::string& a : args)
    s += " '" + a + "'";
  return s.substr(1);
}

// Every file in `dir` (temporary files start with a dot).
std::vector<std::string> files_in(const std::filesystem::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    out.push_back(e.path().filename().string());
  return out;
}

std::string frame_name(int k) {
  char b[32];
  std::snprintf(b, sizeof b, "f.%03d.exr", k);
  return b;
}

TEST(SequenceInterrupt, SignalsLeaveCompleteFramesAndResumeFinishesThem) {
  const auto ref = test_dir("seq_int_ref");
  const RunResult r = run_relray(shell_line(job(ref)));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::vector<std::string> want;
  for (int k = 0; k < kFrames; ++k)
    want.push_back(read_bytes(ref / frame_name(k)));

  // Signals after the second frame's line, plus delays spread over a frame's render and
  // write; SIGINT and SIGTERM in turn.
  const int delays_ms[] = {0, 7, 19, 31, 53};
  for (int i = 0; i < 5; ++i) {
    const int sig = i % 2 == 0 ? SIGINT : SIGTERM;
    const auto dir = test_dir("seq_int_" + std::to_string(i));
    Child c(job(dir));
    ASSERT_TRUE(c.wait_for_output("frame 1 (2/10)")) << c.output();
    std::this_thread::sleep_for(std::chrono::milliseconds(delays_ms[i]));
    c.signal(sig);
    const int code = c.wait();
    if (code == 0) { // (the job finished first: then it is the whole sequence)
      for (int k = 0; k < kFrames; ++k)
        EXPECT_TRUE(read_bytes(dir / frame_name(k)) == want[size_t(k)]) << "frame " << k;
      continue;
    }
    EXPECT_EQ(code, 128 + sig) << c.output();
    const std::smatch m = [&] {
      std::smatch mm;
      std::regex_search(c.output(), mm,
                        std::regex("relray: interrupted \\((SIGINT|SIGTERM)\\): (\\d+) of 10 frames were "
                                   "written, frame (\\d+) was not"));
      return mm;
    }();
    ASSERT_FALSE(m.empty()) << c.output();
    EXPECT_EQ(m[1].str(), sig == SIGINT ? "SIGINT" : "SIGTERM");
    const int written = std::stoi(m[2].str()), stopped = std::stoi(m[3].str());
    EXPECT_GE(written, 2) << c.output();
    EXPECT_EQ(stopped, written) << c.output(); // frames are written in order
    // Exactly the frames it says, each complete and the uninterrupted run's bytes.
    const std::vector<std::string> files = files_in(dir);
    EXPECT_EQ(files.size(), size_t(written)) << c.output();
    for (const std::string& f : files)
      EXPECT_NE(f[0], '.') << "left-over temporary file " << f;
    for (int k = 0; k < kFrames; ++k) {
      const bool there = std::filesystem::exists(dir / frame_name(k));
      EXPECT_EQ(there, k < written) << "frame " << k << "\n" << c.output();
      if (there) {
        EXPECT_TRUE(read_bytes(dir / frame_name(k)) == want[size_t(k)]) << "frame " << k;
      }
    }
    // --resume keeps those and renders the others: the whole sequence's bytes.
    std::vector<std::string> again = job(dir);
    again.push_back("--resume");
    const RunResult resumed = run_relray(shell_line(again));
    ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
    size_t kept = 0;
    for (size_t p = resumed.output.find("is complete, skipped"); p != std::string::npos;
         p = resumed.output.find("is complete, skipped", p + 1))
      ++kept;
    EXPECT_EQ(kept, size_t(written)) << resumed.output;
    for (int k = 0; k < kFrames; ++k)
      EXPECT_TRUE(read_bytes(dir / frame_name(k)) == want[size_t(k)]) << "frame " << k << " after --resume";
  }
}

} // namespace
} // namespace relray::e2e
