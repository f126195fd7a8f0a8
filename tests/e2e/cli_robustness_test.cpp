// Issue 24 (robustness II), the parts done so far, through the real CLI: outputs that
// clash are refused before rendering; option values the user got wrong exit 2 with a human
// message; readers refuse FIFOs and devices instead of blocking, and EXR headers that claim
// more pixels than relray reads before allocating them; a file that is not a table is not
// quoted beyond a short token.
#include "e2e_util.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <gtest/gtest.h>
#include <sys/stat.h>

namespace relray::e2e {
namespace {

const std::string kScene = std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json";

void expect_one_line_error(const RunResult& r, int code, const std::string& part, const std::string& what) {
  EXPECT_EQ(r.exit_code, code) << what << ": " << r.output;
  EXPECT_EQ(r.output.rfind("relray: error: ", 0), 0u) << what << ": " << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << what << ": " << r.output;
  EXPECT_NE(r.output.find(part), std::string::npos) << what << ": " << r.output;
}

TEST(CliRobustness, ASpectralExrNamedAsTheRgbExrIsRefusedBeforeRendering) {
  const auto dir = test_dir("robust_clash");
  const auto out = dir / "same.exr";
  const RunResult r = run_relray("render " + kScene + " --set camera.resolution=[16,9] -o " + out.string() +
                                 " --spectral-exr " + out.string());
  expect_one_line_error(r, 2, "is the RGB EXR's name too", "spectral = -o");
  EXPECT_FALSE(std::filesystem::exists(out));
  // The same file by another spelling.
  const RunResult r2 = run_relray("render " + kScene + " --set camera.resolution=[16,9] -o " + out.string() +
                                  " --spectral-exr " + (dir / "." / "same.exr").string());
  expect_one_line_error(r2, 2, "is the RGB EXR's name too", "spectral = ./-o");
}

TEST(CliRobustness, BadSequenceOptionsAreCommandLineErrors) {
  const std::string w = std::string(RELRAY_SOURCE_DIR) + "/scenes/worldline_hyperbolic.csv";
  for (const char* fps : {"0", "-1", "nan", "inf", "x"}) {
    const RunResult r =
        run_relray("render " + kScene + " --worldline " + w + " --fps " + fps + " -o o.%04d.exr");
    expect_one_line_error(r, 2, "expected a finite number > 0", std::string("--fps ") + fps);
  }
  const RunResult f =
      run_relray("render " + kScene + " --worldline " + w + " --fps 1 --frames 5:2 -o o.%04d.exr");
  expect_one_line_error(f, 2, "--frames: expected A:B", "--frames 5:2");
  const RunResult n = run_relray("render " + kScene + " --frames 1:2");
  expect_one_line_error(n, 2, "go with --worldline", "--frames without --worldline");
}

TEST(CliRobustness, ReadersRefuseFifosAndDevicesInsteadOfBlocking) {
  const auto dir = test_dir("robust_fifo");
  const auto fifo = dir / "pipe.exr";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // `timeout` turns a hang into exit 124, which fails the checks below.
  const RunResult d = run_command("timeout 20 " + std::string(RELRAY_CLI) + " display " + fifo.string() +
                                  " " + (dir / "d.png").string());
  EXPECT_NE(d.exit_code, 124) << d.output;
  EXPECT_NE(d.exit_code, 0) << d.output;
  EXPECT_NE(d.output.find("not a regular file"), std::string::npos) << d.output;
  const RunResult df =
      run_command("timeout 20 " + std::string(RELRAY_CLI) + " diff " + fifo.string() + " " + fifo.string());
  EXPECT_EQ(df.exit_code, 2) << df.output;
  EXPECT_NE(df.output.find("not a regular file"), std::string::npos) << df.output;
  const RunResult wz = run_command("timeout 20 " + std::string(RELRAY_CLI) + " worldline /dev/zero -o " +
                                   (dir / "w.csv").string());
  EXPECT_NE(wz.exit_code, 124) << wz.output;
  EXPECT_NE(wz.exit_code, 0) << wz.output;
  EXPECT_NE(wz.output.find("device"), std::string::npos) << wz.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "w.csv"));
}

// A real EXR (written by oiiotool) whose dataWindow attribute is patched to claim
// 16384 x 16384 pixels: refused from the header, before 4 GB are allocated for it.
TEST(CliRobustness, AnExrHeaderClaimingHugeImagesIsRefusedBeforeAllocating) {
  const auto dir = test_dir("robust_header");
  const auto small = dir / "small.exr";
  const RunResult w = run_command("oiiotool --create 2x2 3 --compression zip -o " + small.string());
  ASSERT_EQ(w.exit_code, 0) << w.output;
  std::string bytes = read_bytes(small);
  const std::string key = std::string("dataWindow\0box2i\0", 17);
  const size_t at = bytes.find(key);
  ASSERT_NE(at, std::string::npos);
  // name, type, int32 size (16), then xmin, ymin, xmax, ymax.
  const size_t box = at + key.size() + 4;
  const std::int32_t big = 16383;
  std::memcpy(&bytes[box + 8], &big, 4);
  std::memcpy(&bytes[box + 12], &big, 4);
  // Room for the offset table OpenEXR reads when it opens the file (1024 zip blocks of 16
  // lines): the claim gets as far as relray's own check.
  bytes.append(64 * 1024, '\0');
  const auto huge = write_text(dir / "huge.exr", bytes);
  const RunResult d = run_relray("diff " + huge.string() + " " + huge.string());
  EXPECT_EQ(d.exit_code, 2) << d.output;
  EXPECT_NE(d.output.find("data window is 16384x16384"), std::string::npos) << d.output;
  const RunResult s = run_relray("display " + huge.string() + " " + (dir / "d.png").string());
  EXPECT_NE(s.exit_code, 0) << s.output;
  EXPECT_NE(s.output.find("data window is 16384x16384"), std::string::npos) << s.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "d.png"));
  // Broken on purpose: not for the scan of the suite's images (output_scan_test.cpp).
  std::filesystem::remove(huge);
}

TEST(CliRobustness, AFileThatIsNotATableIsNotQuoted) {
  const auto dir = test_dir("robust_table");
  write_text(dir / "passwd",
             "root:x:0:0:root:/root:/bin/bash\ndaemon:x:1:1:daemon:/usr/sbin:/usr/sbin/nologin\n");
  const auto scene = write_text(dir / "s.json", R"({ "format": "relray-scene/1",
    "camera": { "resolution": [8, 8], "position": [0, 1, 0], "forward": [0, 0, 1] },
    "background": { "spectrum": { "table": { "file": "passwd" } } } })");
  const RunResult r = run_relray("render " + scene.string() + " -o " + (dir / "o.exr").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("expected two values"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("/bin/bash"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("daemon"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("root:/root"), std::string::npos) << r.output;
}

// A name with a terminal escape and a newline: the success line shows them escaped, one
// line, no raw control byte (a forged second line or a retitled terminal).
TEST(CliRobustness, SuccessLinesEscapeNames) {
  const auto dir = test_dir("robust_names");
  const std::string name = "\"" + dir.string() + "/$(printf 'a\\033]0;x\\007\\nforged.exr')\"";
  const RunResult r = run_relray("render " + kScene + " -q --set camera.resolution=[8,4] -o " + name);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find('\033'), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\007'), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_NE(r.output.find("\\x1B"), std::string::npos) << r.output;
  const RunResult d = run_relray("diff " + name + " " + name);
  EXPECT_EQ(d.output.find('\033'), std::string::npos) << d.output;
}

} // namespace
} // namespace relray::e2e
