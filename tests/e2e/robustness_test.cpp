// Regression tests for what a new user hit with mutated scenes, odd file names, special
// files and signals (issue 13 item 0; issue 9 item 6), each through the real CLI.
#include "e2e_util.h"
#include "process_util.h"

#include <algorithm>
#include <gtest/gtest.h>
#include <sys/stat.h>

namespace relray::e2e {
namespace {

std::string scene_text(const std::string& exr, int w = 24, int h = 16, int spp = 2,
                       const std::string& extra = "") {
  return R"({
  "format": "relray-scene/1",
  "camera": { "fov_deg": 70, "resolution": [)" +
         std::to_string(w) + ", " + std::to_string(h) + R"(], "position": [0, 1, -5],
              "velocity": { "beta": 0.5, "direction": [0, 0, 1] } },
  "lights": [ { "type": "directional", "direction_to_light": [0.3, 1, -0.4],
                "spectrum": { "planck": { "temperature_K": 3500 } }, "illuminance_lux": 2000 } ],
  "materials": { "a": { "type": "lambert", "reflectance": 0.7 } },
  "objects": [ { "type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "a" },
               { "type": "sphere", "center": [0, 1, 3], "radius": 1, "material": "a" } ],
  "render": { "spp": )" +
         std::to_string(spp) + R"(, "seed": 7, "spectral": { "samples": 40 } }, )" + extra + R"(
  "output": { "exr": ")" +
         exr +
         R"(", "aovs": ["doppler", "depth", "object_id"] }
})";
}

size_t lines(const std::string& s) { return size_t(std::count(s.begin(), s.end(), '\n')); }

// Files other than the scene in `dir` (temporary files start with a dot).
std::vector<std::string> outputs_in(const std::filesystem::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.path().extension() != ".json") out.push_back(e.path().filename().string());
  return out;
}

// An independent check of RFC 3629 UTF-8 and of printable bytes (no C0 controls but the
// final newline, no DEL).
bool valid_utf8_printable(const std::string& s) {
  for (size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      if ((c < 0x20 && !(c == '\n' && i + 1 == s.size())) || c == 0x7F) return false;
      ++i;
      continue;
    }
    const size_t n = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 ? 2 : 0;
    if (n == 0 || c > 0xF4 || i + n > s.size()) return false;
    for (size_t k = 1; k < n; ++k)
      if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) return false;
    i += n;
  }
  return true;
}

TEST(Robustness, BadSeedIsACommandLineError) {
  const auto dir = test_dir("rob_seed");
  const auto scene = write_text(dir / "s.json", scene_text("o.exr"));
  for (const char* seed : {"abc", "-1", "18446744073709551616", "1e3", "''"}) {
    const RunResult r = run_relray("info " + scene.string() + " --seed " + seed);
    EXPECT_EQ(r.exit_code, 2) << seed << ": " << r.output;
    EXPECT_EQ(lines(r.output), 1u) << r.output;
    EXPECT_NE(r.output.find("--seed"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("2^64 - 1"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("set by --set"), std::string::npos) << r.output;
  }
  const RunResult ok = run_relray("info " + scene.string() + " --seed 18446744073709551615");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("18446744073709551615"), std::string::npos) << ok.output;
}

TEST(Robustness, EmptyNamesAndUnknownSubcommand) {
  const auto dir = test_dir("rob_empty");
  const auto scene = write_text(dir / "s.json", scene_text("o.exr"));
  const RunResult o = run_relray("render " + scene.string() + " -o ''");
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find("expected an output file name, got an empty string"), std::string::npos)
      << o.output;
  EXPECT_EQ(lines(o.output), 1u) << o.output;
  EXPECT_TRUE(outputs_in(dir).empty()) << "-o '' must not fall back to output.exr";
  for (const char* cmd : {"render ''", "info ''"}) {
    const RunResult r = run_relray(cmd);
    EXPECT_EQ(r.exit_code, 2) << cmd << ": " << r.output;
    EXPECT_NE(r.output.find("expected a scene file name, got an empty string"), std::string::npos)
        << r.output;
    EXPECT_EQ(lines(r.output), 1u) << r.output;
  }
  const RunResult u = run_relray("frobnicate x.json");
  EXPECT_EQ(u.exit_code, 2) << u.output;
  EXPECT_NE(u.output.find("unknown subcommand 'frobnicate' (expected one of render, info, display"),
            std::string::npos)
      << u.output;
  EXPECT_EQ(lines(u.output), 1u) << u.output;
}

TEST(Robustness, SpecialAndHugeSceneFilesAreRefusedBeforeReading) {
  const auto dir = test_dir("rob_special");
  // A device reads without end, a FIFO without a writer blocks for ever: both are refused
  // from their type (`timeout` turns a regression into a failure instead of a hang).
  const RunResult z = run_relray("info /dev/zero");
  EXPECT_EQ(z.exit_code, 1) << z.output;
  EXPECT_NE(z.output.find("/dev/zero: cannot open the scene file: it is a device"), std::string::npos)
      << z.output;
  const auto fifo = dir / "pipe.json";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const RunResult f =
      run_relray("--version >/dev/null; timeout 20 " + std::string(RELRAY_CLI) + " info " + fifo.string());
  EXPECT_EQ(f.exit_code, 1) << f.output;
  EXPECT_NE(f.output.find("pipe.json: cannot open the scene file: it is a FIFO"), std::string::npos)
      << f.output;
  // Larger than 256 MiB (sparse: no disk space is used).
  const auto big = dir / "big.json";
  write_text(big, "{");
  std::filesystem::resize_file(big, (256ull << 20) + 1);
  const RunResult b = run_relray("info " + big.string());
  EXPECT_EQ(b.exit_code, 1) << b.output;
  EXPECT_NE(b.output.find("big.json: cannot open the scene file: it is 257 MiB, larger than the 256 MiB"),
            std::string::npos)
      << b.output;
  EXPECT_EQ(lines(b.output), 1u) << b.output;
  // The worldline reader holds the same bound.
  const auto scene = write_text(dir / "s.json", scene_text("o.exr"));
  const RunResult w = run_relray("render " + scene.string() + " --worldline /dev/zero --per-row -o " +
                                 (dir / "f.%04d.exr").string());
  EXPECT_EQ(w.exit_code, 1) << w.output;
  EXPECT_NE(w.output.find("/dev/zero: cannot open the worldline file: it is a device"), std::string::npos)
      << w.output;
}

TEST(Robustness, ErrorMessagesArePrintableBoundedUtf8) {
  const auto dir = test_dir("rob_messages");
  // Carriage return, a terminal escape (clear screen) and a bell in a material name.
  std::string t = scene_text("o.exr");
  const std::string mat = "\"material\": \"a\" },";
  t.replace(t.find(mat), mat.size(), "\"material\": \"x\\r\\u001b[2J\\u0007\\u009b\" },");
  const RunResult c = run_relray("info " + write_text(dir / "ctrl.json", t).string());
  EXPECT_EQ(c.exit_code, 1) << c.output;
  EXPECT_EQ(lines(c.output), 1u) << c.output;
  EXPECT_TRUE(valid_utf8_printable(c.output)) << c.output;
  EXPECT_NE(c.output.find("unknown material \"x\\r\\x1B[2J\\x07\\u{9B}\""), std::string::npos) << c.output;
  // A long multi-byte string as a wrong value is cut at a character boundary.
  std::string u = scene_text("o.exr");
  std::string word;
  for (int i = 0; i < 40; ++i)
    word += "\xC3\xA9\xE2\x82\xAC"; // e-acute, euro sign
  u.replace(u.find("\"radius\": 1"), 11, "\"radius\": \"" + word + "\"");
  const RunResult m = run_relray("info " + write_text(dir / "utf8.json", u).string());
  EXPECT_EQ(m.exit_code, 1) << m.output;
  EXPECT_TRUE(valid_utf8_printable(m.output)) << m.output;
  EXPECT_NE(m.output.find("objects[1].radius"), std::string::npos) << m.output;
  // A 1 MB material name gives a line of bounded length that still names the file, the
  // path and what was expected.
  std::string l = scene_text("o.exr");
  l.replace(l.find(mat), mat.size(), "\"material\": \"" + std::string(1 << 20, 'q') + "\" },");
  const RunResult g = run_relray("info " + write_text(dir / "long.json", l).string());
  EXPECT_EQ(g.exit_code, 1);
  EXPECT_EQ(lines(g.output), 1u);
  EXPECT_LT(g.output.size(), 1500u) << g.output.substr(0, 2000);
  EXPECT_NE(g.output.find("long.json: objects[0].material: unknown material \"qqqq"), std::string::npos)
      << g.output.substr(0, 2000);
  // --set text is quoted back the same way.
  const RunResult s =
      run_relray("info " + (dir / "utf8.json").string() + " --set $'objects[0].radius=\\x1b]0;x\\x07'");
  EXPECT_EQ(s.exit_code, 1) << s.output;
  EXPECT_TRUE(valid_utf8_printable(s.output)) << s.output;
}

TEST(Robustness, LongAndFolderOutputNames) {
  const auto dir = test_dir("rob_names");
  const auto scene = write_text(dir / "s.json", scene_text("o.exr"));
  // 251 + ".exr" = 255 bytes, the file system's limit: the temporary name must fit too.
  const std::string longest = std::string(251, 'n') + ".exr";
  const RunResult ok = run_relray("render " + scene.string() + " -o " + (dir / longest).string());
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_TRUE(std::filesystem::exists(dir / longest));
  // A multi-byte name near the limit (the temporary stem is cut at a character boundary).
  std::string accents;
  while (accents.size() < 248)
    accents += "\xC3\xA9";
  const RunResult ok2 = run_relray("render " + scene.string() + " -o " + (dir / (accents + ".exr")).string());
  EXPECT_EQ(ok2.exit_code, 0) << ok2.output;
  EXPECT_EQ(outputs_in(dir).size(), 2u);
  // Too long: one line saying so, before rendering.
  const RunResult bad =
      run_relray("render " + scene.string() + " -o " + (dir / (std::string(252, 'n') + ".exr")).string());
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find("the file name is 256 bytes long; the file system allows at most 255"),
            std::string::npos)
      << bad.output;
  // A folder name (trailing slash) whose folder does not exist: an error, and no folder made.
  const RunResult slash = run_relray("render " + scene.string() + " -o " + (dir / "newdir/").string());
  EXPECT_EQ(slash.exit_code, 1) << slash.output;
  EXPECT_EQ(lines(slash.output), 1u) << slash.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "newdir"));
  for (const std::string& f : outputs_in(dir))
    EXPECT_NE(f[0], '.') << "left-over temporary file " << f;
}

// A light with no light where the eye sees (a table zero over 360-830 nm) cannot be
// normalised to an illuminance. (A cold Planck light can: it is normalised in logarithms,
// tests/e2e/colour_edges_test.cpp.)
TEST(Robustness, LightWithoutVisibleLightIsAnErrorNamingTheFile) {
  const auto dir = test_dir("rob_cold");
  std::string t = scene_text("o.exr");
  const std::string planck = "{ \"planck\": { \"temperature_K\": 3500 } }";
  t.replace(t.find(planck), planck.size(),
            "{ \"table\": { \"values\": [[900, 1], [1000, 1]], \"extrapolation\": \"zero\" } }");
  const auto scene = write_text(dir / "cold.json", t);
  for (const char* cmd : {"info ", "render "}) {
    const RunResult r = run_relray(cmd + scene.string());
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find(scene.string() + ": lights[0].spectrum: emits no visible light"),
              std::string::npos)
        << r.output;
    EXPECT_EQ(lines(r.output), 1u) << r.output;
  }
  EXPECT_TRUE(outputs_in(dir).empty());
}

// A scene of 3 million mesh triangles [0,1,2] (24 MB), the triangles key spelt as given.
std::string three_million_triangles(const std::string& key) {
  std::string tris;
  tris.reserve(3000000 * 8);
  for (int i = 0; i < 3000000; ++i)
    tris += i ? ",[0,1,2]" : "[0,1,2]";
  std::string t = scene_text("o.exr");
  const std::string objects = "\"objects\": [ ";
  t.replace(t.find(objects), objects.size(),
            objects + "{ \"type\": \"mesh\", \"vertices\": [[0,0,0],[1,0,0],[0,1,0]], \"" + key + "\": [" +
                tris + "], \"material\": \"a\" }, ");
  return t;
}

TEST(Robustness, SceneTooLargeForMemoryIsOneLineNotAnAbort) {
  // Under `ulimit -v`, a 24 MB scene of 3 million mesh triangles (some 12 million JSON
  // values, about 1 GB as a document) once ran out of memory half way through parsing,
  // and nlohmann's destructor, which allocates, then aborted the process. A document that
  // large is now refused before parsing, with the estimate. (Inline mesh arrays are read
  // into vectors instead, src/scene/inline_mesh_text.h; the key spelt with a JSON escape,
  // which the fast path does not take, keeps this array in the document.)
  if (kAsan) GTEST_SKIP() << "AddressSanitizer cannot run under ulimit -v";
  const auto dir = test_dir("rob_oom");
  const auto scene = write_text(dir / "huge.json", three_million_triangles("triangl\\u0065s"));
  const RunResult r = run_relray("--version >/dev/null; ulimit -v 750000; " + std::string(RELRAY_CLI) +
                                 " info " + scene.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(lines(r.output), 1u) << r.output;
  EXPECT_NE(r.output.find("huge.json: reading the scene needs about 1.14 GiB (12000"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("available (RLIMIT_AS (ulimit -v))"), std::string::npos) << r.output;
}

TEST(Robustness, InlineMeshArraysLoadWithoutTheirDocument) {
  // Issue 10 point 5: the same 3 million triangles under the plain key are read straight
  // into the scene's vectors (36 MB), so the scene loads and its BVH is built in the 730 MB
  // that the document alone would have exceeded.
  if (kAsan) GTEST_SKIP() << "AddressSanitizer cannot run under ulimit -v";
  const auto dir = test_dir("rob_fast_mesh");
  const auto scene = write_text(dir / "huge.json", three_million_triangles("triangles"));
  const RunResult r = run_relray("--version >/dev/null; ulimit -v 750000; " + std::string(RELRAY_CLI) +
                                 " info " + scene.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("3 vertices, 3000000 triangles"), std::string::npos) << r.output;
}

// ---- Ctrl-C and SIGTERM (issue 9 item 6) ----

// A render long enough to be interrupted in the middle (seconds, not milliseconds: about
// 3 s on two cores of the development machine, which at 400x300 and 64 spp finished
// within the tests' 0.7 s).
// A render the signals below land in: 640x480 at 1024 spp takes about 10 s on 2 threads
// here (it took 2.9 s at 256 spp once the lean batch path came, too close to the tests'
// 0.3-0.7 s delays for a faster machine), and the tests stop it well before its end.
std::filesystem::path slow_scene(const std::filesystem::path& dir) {
  return write_text(dir / "slow.json", scene_text("slow.exr", 640, 480, 1024));
}

void expect_no_temporary_files(const std::filesystem::path& dir) {
  for (const std::string& f : outputs_in(dir))
    EXPECT_NE(f[0], '.') << "left-over temporary file " << f << " in " << dir;
}

TEST(Interrupt, CtrlCWritesTheFinishedTilesMarkedPartial) {
  const auto dir = test_dir("int_partial");
  const auto scene = slow_scene(dir);
  Child c({"render", scene.string(), "-v"});
  ASSERT_TRUE(c.wait_for_output("AOVs:")) << c.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  c.signal(SIGINT);
  const int code = c.wait();
  EXPECT_EQ(code, 130) << c.output();
  expect_no_temporary_files(dir);
  EXPECT_NE(c.output().find("relray: interrupted (SIGINT)"), std::string::npos) << c.output();
  if (std::filesystem::exists(dir / "slow.exr")) {
    const Exr e = read_exr(dir / "slow.exr");
    EXPECT_EQ(e.width, 640);
    const std::string partial = e.spec.get_string_attribute("relray:partial");
    EXPECT_NE(partial.find("pixels have all"), std::string::npos) << partial;
    EXPECT_EQ(e.spec.get_string_attribute("relray:interrupted_by"), "SIGINT");
    // Finished tiles hold light, the others are 0 with object_id 0 (none) and alpha 0.
    size_t lit = 0, empty = 0;
    for (size_t p = 0; p < e.channels.at("R").size(); ++p) {
      const bool none = e.channels.at("object_id")[p] == 0.0f && e.channels.at("R")[p] == 0.0f &&
                        e.channels.at("A")[p] == 0.0f;
      (none ? empty : lit) += 1;
    }
    EXPECT_GT(lit, 0u);
    EXPECT_GT(empty, 0u);
    EXPECT_NE(c.output().find("marked partial"), std::string::npos) << c.output();
  } else {
    EXPECT_NE(c.output().find("nothing written"), std::string::npos) << c.output();
  }
}

TEST(Interrupt, DiscardWritesNothingAndSigtermIsHandledAlike) {
  const auto dir = test_dir("int_discard");
  const auto scene = slow_scene(dir);
  Child c({"render", scene.string(), "-v", "--on-interrupt", "discard"});
  ASSERT_TRUE(c.wait_for_output("AOVs:")) << c.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  c.signal(SIGTERM);
  EXPECT_EQ(c.wait(), 143) << c.output();
  EXPECT_NE(c.output().find("relray: interrupted (SIGTERM)"), std::string::npos) << c.output();
  EXPECT_NE(c.output().find("nothing written"), std::string::npos) << c.output();
  EXPECT_TRUE(outputs_in(dir).empty());
}

TEST(Interrupt, SignalsAtAnyMomentLeaveNoTemporaryOrTruncatedFile) {
  // A cheap render with a large file (all AOVs, 1024x1024), so that many of the moments
  // fall into the EXR write; a second signal right after the first ends the process at
  // once. Whatever the moment, the folder holds no temporary file, and the EXR, if any, is
  // complete (it reads back) and, unless the render had finished, marked partial.
  const auto dir = test_dir("int_sweep");
  std::string t = scene_text("big.exr", 1024, 1024, 1);
  const std::string aovs = "\"aovs\": [\"doppler\", \"depth\", \"object_id\"]";
  t.replace(t.find(aovs), aovs.size(),
            "\"aovs\": [\"doppler\", \"depth\", \"normal\", \"object_id\", \"world_direction\"]");
  const auto scene = write_text(dir / "big.json", t);
  for (int k = 0; k < 8; ++k) {
    std::filesystem::remove(dir / "big.exr");
    Child c({"render", scene.string(), "-v"});
    ASSERT_TRUE(c.wait_for_output("AOVs:")) << c.output();
    std::this_thread::sleep_for(std::chrono::milliseconds(150 * k));
    c.signal(SIGINT);
    if (k % 2 == 1) c.signal(SIGTERM);
    const int code = c.wait();
    EXPECT_TRUE(code == 130 || code == 143 || code == 0) << k << ": " << code << " " << c.output();
    expect_no_temporary_files(dir);
    if (std::filesystem::exists(dir / "big.exr")) {
      const Exr e = read_exr(dir / "big.exr");
      EXPECT_EQ(e.width, 1024) << k;
      // A signal during the final write lets the write finish (the image is complete,
      // not partial) and still exits 128 + signal.
      const bool during_write = c.output().find("they are complete") != std::string::npos;
      if (during_write) {
        EXPECT_EQ(e.spec.find_attribute("relray:partial"), nullptr) << k << ": " << c.output();
      }
      if (code != 0 && c.output().find("complete image") == std::string::npos && !during_write) {
        EXPECT_NE(e.spec.find_attribute("relray:partial"), nullptr) << k << ": " << c.output();
      }
    }
  }
}

TEST(Interrupt, SequenceStopsWithoutWritingTheFrameUnderWay) {
  const auto dir = test_dir("int_sequence");
  const std::string src = RELRAY_SOURCE_DIR;
  Child c({"render", src + "/scenes/default.json", "--worldline", src + "/scenes/worldline_hyperbolic.csv",
           "--per-row", "--frames", "0:30", "--spp", "16", "--set", "camera.resolution=[320,180]", "-o",
           (dir / "f.%02d.exr").string()});
  ASSERT_TRUE(c.wait_for_output("frame 0 (")) << c.output();
  c.signal(SIGINT);
  EXPECT_EQ(c.wait(), 130) << c.output();
  EXPECT_NE(c.output().find("relray: interrupted (SIGINT): "), std::string::npos) << c.output();
  EXPECT_NE(c.output().find("render again with --resume to continue"), std::string::npos) << c.output();
  expect_no_temporary_files(dir);
  // Every frame file there is complete; the last frames were never started.
  size_t frames = 0;
  for (const std::string& f : outputs_in(dir)) {
    const Exr e = read_exr(dir / f);
    EXPECT_EQ(e.width, 320) << f;
    EXPECT_EQ(e.spec.find_attribute("relray:partial"), nullptr) << f;
    ++frames;
  }
  EXPECT_GE(frames, 1u);
  EXPECT_LT(frames, 31u);
}

// ---- Progress bar ----

TEST(Progress, DrawnOnATerminalOnlyAndSilencedByQuiet) {
  const auto dir = test_dir("progress");
  const auto scene = write_text(dir / "s.json", scene_text("o.exr", 200, 120, 8));
  // Not a terminal (the test's pipe): no progress bar, no carriage return.
  const RunResult pipe = run_relray("render " + scene.string());
  ASSERT_EQ(pipe.exit_code, 0) << pipe.output;
  EXPECT_EQ(pipe.output.find('\r'), std::string::npos) << pipe.output;
  EXPECT_EQ(pipe.output.find("elapsed"), std::string::npos) << pipe.output;
  // On a terminal (script(1) gives the command a pseudo-terminal): the bar is drawn, and
  // the summary line still comes.
  if (std::system("command -v script >/dev/null 2>&1") != 0) GTEST_SKIP() << "script(1) not installed";
  // A chroot without /dev/pts has no pseudo-terminals (tools/fresh-root-check.sh mounts it).
  if (std::system("script -qec true /dev/null >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "script(1) cannot create a pseudo-terminal here (is /dev/pts mounted?)";
  const std::string cmd = std::string(RELRAY_CLI) + " render " + scene.string();
  const RunResult tty = run_relray("--version >/dev/null; script -qec '" + cmd + "' /dev/null; echo exit=$?");
  EXPECT_NE(tty.output.find("exit=0"), std::string::npos) << tty.output;
  EXPECT_NE(tty.output.find("% "), std::string::npos) << tty.output;
  EXPECT_NE(tty.output.find("elapsed"), std::string::npos) << tty.output;
  EXPECT_NE(tty.output.find("rendered 200x120"), std::string::npos) << tty.output;
  const RunResult quiet =
      run_relray("--version >/dev/null; script -qec '" + cmd + " -q' /dev/null; echo exit=$?");
  EXPECT_NE(quiet.output.find("exit=0"), std::string::npos) << quiet.output;
  EXPECT_EQ(quiet.output.find("elapsed"), std::string::npos) << quiet.output;
  EXPECT_NE(quiet.output.find("rendered 200x120"), std::string::npos) << quiet.output;
}

} // namespace
} // namespace relray::e2e
