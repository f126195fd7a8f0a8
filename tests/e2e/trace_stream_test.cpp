// `relray trace` streams (docs/trace.md, "Speed and memory"): the same bytes on one and
// two threads and for any batch size; peak memory that does not grow with the ray count
// (the child's own maximum resident set, from wait4); a bad row after the first batches
// is still a one-line error with no output and no temporary left; a progress bar on a
// terminal only (script(1) gives the command a pseudo-terminal).
#include "e2e_util.h"

#include <algorithm>
#include <fstream>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace relray::e2e {
namespace {

const std::string kHeader = "# relray-rays/1 units: c = 1, lengths in scene units, t in scene units / c\n"
                            "t,x,y,z,dx,dy,dz\n";

// n rays from the default scene's eye in directions spread over the sphere.
std::filesystem::path ray_list(const std::filesystem::path& p, int n, const std::string& tail = "") {
  std::ofstream f(p, std::ios::binary);
  f << kHeader;
  std::uint64_t x = 88172645463325252ull;
  auto u = [&] {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;
    return double(x >> 11) * 0x1.0p-53 * 2.0 - 1.0;
  };
  char b[160];
  for (int i = 0; i < n; ++i) {
    std::snprintf(b, sizeof b, "0,0,1.2,0,%.6f,%.6f,%.6f\n", u(), u(), u() + 1e-3);
    f << b;
  }
  f << tail;
  return p;
}

std::string scene_file() { return std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json"; }

// Exit status and peak resident set (KiB) of `command` run by sh.
std::pair<int, long> run_measured(const std::string& command) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", (command + " >/dev/null 2>&1").c_str(), (char*)nullptr);
    ::_exit(127);
  }
  int status = 0;
  struct rusage ru {};
  ::wait4(pid, &status, 0, &ru);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ru.ru_maxrss};
}

TEST(TraceStream, SameBytesOnAnyThreadCountAndBatchSize) {
  const auto dir = test_dir("trace_stream_bytes");
  const auto rays = ray_list(dir / "rays.csv", 5000);
  const std::string base =
      "trace " + scene_file() + " --rays " + rays.string() + " --wavelengths 450,550.5,650";
  const RunResult a = run_relray(base + " --threads 1 -o " + (dir / "a.csv").string());
  ASSERT_EQ(a.exit_code, 0) << a.output;
  EXPECT_NE(a.output.find("traced 5000 rays"), std::string::npos) << a.output;
  const std::string one = read_bytes(dir / "a.csv");
  EXPECT_EQ(std::count(one.begin(), one.end(), '\n'), 5002);
  for (const char* opt : {"--threads 2", "--threads 2 --batch-rows 1", "--threads 2 --batch-rows 777",
                          "--threads 1 --batch-rows 4999"}) {
    const RunResult b = run_relray(base + " " + opt + " -o " + (dir / "b.csv").string());
    ASSERT_EQ(b.exit_code, 0) << b.output;
    EXPECT_TRUE(read_bytes(dir / "b.csv") == one) << opt;
  }
}

TEST(TraceStream, PeakMemoryDoesNotGrowWithTheRayCount) {
  if (kAsan) GTEST_SKIP() << "the sanitizer's allocator keeps freed memory";
  const auto dir = test_dir("trace_stream_memory");
  long peak[2] = {0, 0};
  const int n[2] = {20000, 200000};
  for (int k = 0; k < 2; ++k) {
    const auto rays = ray_list(dir / "rays.csv", n[k]);
    const auto [status, kib] = run_measured(std::string(RELRAY_CLI) + " trace " + scene_file() + " --rays " +
                                            rays.string() + " -o " + (dir / "out.csv").string());
    ASSERT_EQ(status, 0);
    peak[k] = kib;
    std::filesystem::remove(dir / "out.csv");
  }
  // Holding every row would add ~130 bytes per ray in answers and ~400 in output text:
  // 95 MB more for the larger list. The batches are a few MB whatever the count.
  EXPECT_LT(peak[1], peak[0] + 8 * 1024)
      << peak[0] << " KiB for " << n[0] << " rays, " << peak[1] << " KiB for " << n[1];
}

TEST(TraceStream, ABadRowAfterManyBatchesWritesNothing) {
  const auto dir = test_dir("trace_stream_bad");
  const auto rays = ray_list(dir / "rays.csv", 3000, "0,0,1.2,0,1,2\n");
  const RunResult r = run_relray("trace " + scene_file() + " --rays " + rays.string() +
                                 " --batch-rows 100 -o " + (dir / "out.csv").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find(rays.string() + ":3003: expected 7 values (t,x,y,z,dx,dy,dz), got 6"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.csv"));
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().extension(), ".csv") << e.path(); // no temporary left
}

TEST(TraceStream, AnInterruptWritesNothing) {
  const auto dir = test_dir("trace_stream_interrupt");
  const auto rays = ray_list(dir / "rays.csv", 400000);
  const RunResult r =
      run_command(std::string(RELRAY_CLI) + " trace " + scene_file() + " --rays " + rays.string() + " -o " +
                  (dir / "out.csv").string() + " 2>&1 & pid=$!; i=0; while ! ls " + dir.string() +
                  "/.out.csv.*.tmp >/dev/null 2>&1 && [ $i -lt 3000 ]; do sleep 0.01; i=$((i+1)); done; "
                  "kill -INT $pid; wait $pid; echo exit=$?");
  // Signalled once its temporary exists (the rows are being written); interrupted (130),
  // or, on a machine fast enough, finished before the signal (0).
  if (r.output.find("exit=0") == std::string::npos) {
    EXPECT_NE(r.output.find("exit=130"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("relray: interrupted (SIGINT): nothing written"), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "out.csv"));
  }
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().extension(), ".csv") << e.path(); // no temporary left
}

TEST(TraceStream, AProgressBarOnATerminalOnly) {
  const auto dir = test_dir("trace_stream_progress");
  const auto rays = ray_list(dir / "rays.csv", 200000);
  const std::string cmd = std::string(RELRAY_CLI) + " trace " + scene_file() + " --rays " + rays.string() +
                          " -o " + (dir / "out.csv").string();
  const RunResult pipe = run_command(cmd);
  ASSERT_EQ(pipe.exit_code, 0) << pipe.output;
  EXPECT_EQ(pipe.output.find('\r'), std::string::npos) << pipe.output;
  EXPECT_EQ(pipe.output.find("elapsed"), std::string::npos) << pipe.output;
  if (std::system("command -v script >/dev/null 2>&1") != 0) GTEST_SKIP() << "script(1) not installed";
  if (std::system("script -qec true /dev/null >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "script(1) cannot create a pseudo-terminal here (is /dev/pts mounted?)";
  const RunResult tty = run_command("script -qec '" + cmd + "' /dev/null; echo exit=$?");
  EXPECT_NE(tty.output.find("exit=0"), std::string::npos) << tty.output;
  EXPECT_NE(tty.output.find("trace ["), std::string::npos) << tty.output;
  EXPECT_NE(tty.output.find("elapsed"), std::string::npos) << tty.output;
  EXPECT_NE(tty.output.find("traced 200000 rays"), std::string::npos) << tty.output;
  const RunResult quiet = run_command("script -qec '" + cmd + " -q' /dev/null; echo exit=$?");
  EXPECT_NE(quiet.output.find("exit=0"), std::string::npos) << quiet.output;
  EXPECT_EQ(quiet.output.find("elapsed"), std::string::npos) << quiet.output;
  EXPECT_NE(quiet.output.find("traced 200000 rays"), std::string::npos) << quiet.output;
}

} // namespace
} // namespace relray::e2e
