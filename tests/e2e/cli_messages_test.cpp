// Issue 24 (robustness II), items 3, 7 and 8, through the real CLI: every bad value is one
// line naming the option or file, quoting the value as written, with the exit code of
// docs/cli.md; what is valid but extreme is accepted (D at the rapidity cap, directions
// whose norm overflows, 1x1-pixel tiles); work is bounded before it starts (worldline
// rows, EXR chunk tables); metadata says "no time limit" rather than "0 s".
#include "e2e_util.h"
#include "support/gltf_builder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <gtest/gtest.h>
#include <regex>
#include <sstream>
#include <zlib.h>

namespace relray::e2e {
namespace {

const std::string kScene = std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json";

void expect_one_line_error(const RunResult& r, int code, const std::string& part, const std::string& what) {
  EXPECT_EQ(r.exit_code, code) << what << ": " << r.output;
  EXPECT_EQ(r.output.rfind("relray: error: ", 0), 0u) << what << ": " << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << what << ": " << r.output;
  EXPECT_NE(r.output.find(part), std::string::npos) << what << ": expected '" << part << "' in " << r.output;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// ---- spectrum --doppler -------------------------------------------------------------------

TEST(CliMessages, DopplerFactorsUpToTheRapidityCapAreObservedAndBeyondItRefusedWithTheRange) {
  for (const char* d : {"1e-304", "1e304", "9.87e-305"}) {
    const RunResult r = run_relray(std::string("spectrum '{\"lines_nm\": [[545, 2]]}' --doppler ") + d);
    EXPECT_EQ(r.exit_code, 0) << d << ": " << r.output;
    EXPECT_NE(r.output.find("observed (D = "), std::string::npos) << r.output;
  }
  for (const char* d : {"1e-308", "9.8e-305", "1.02e304", "0x10", " 2"}) {
    const RunResult r = run_relray(std::string("spectrum 1 --doppler '") + d + "'");
    expect_one_line_error(
        r, 2,
        "--doppler: expected a Doppler factor D from e^-700 (9.86e-305) to e^700 (1.01e304) "
        "(|ln D| <= 700, relray's rapidity cap), got '" +
            std::string(d) + "'",
        d);
  }
  expect_one_line_error(run_relray("spectrum 1 --doppler ''"), 2,
                        "--doppler: expected a Doppler factor D, got an empty string", "empty --doppler");
}

// ---- trace ray lists ---------------------------------------------------------------------

const std::string kRays = "# relray-rays/1 units: c = 1, lengths in scene units, t in scene units / c\n"
                          "t,x,y,z,dx,dy,dz\n";

RunResult trace(const std::filesystem::path& dir, const std::string& rows) {
  write_text(dir / "rays.csv", kRays + rows);
  std::filesystem::remove(dir / "out.csv");
  return run_relray("trace " + kScene + " --rays " + (dir / "rays.csv").string() + " -o " +
                    (dir / "out.csv").string());
}

TEST(CliMessages, ARayListCellIsNamedByItsOwnColumnAndLine) {
  const auto dir = test_dir("msg_rays");
  const std::vector<std::pair<std::string, std::string>> cases = {
      // The position check quoted the row's last cell ('1'), whichever was out of range.
      {"0,0,0,1,0,0,1\n0,1e13,0,0,0,0,1\n",
       "rays.csv:4: expected a position within 1e12 scene units in column 2 (x), got '1e13'"},
      {"0,0,0,-2e12,0,0,1\n",
       "rays.csv:3: expected a position within 1e12 scene units in column 4 (z), got '-2e12'"},
      {"0,0,0,0,x,0,1\n", "rays.csv:3: expected a finite number in column 5 (dx), got 'x'"},
      {"0,0,0,0,0,1e999,1\n", "rays.csv:3: expected a finite number in column 6 (dy), got '1e999'"},
      {"0,0,0,0,0,0,0\n", "rays.csv:3: expected a non-zero direction (dx, dy, dz), got '0', '0', '0'"},
      {"0,0,0,0,-0,0,0\n", "rays.csv:3: expected a non-zero direction (dx, dy, dz), got '-0', '0', '0'"},
      // A trailing comma is an eighth, empty value (it was dropped, and the row passed).
      {"0,0,1,0,0,0,1,\n", "rays.csv:3: expected 7 values (t,x,y,z,dx,dy,dz), got more"},
  };
  for (const auto& [rows, want] : cases) {
    expect_one_line_error(trace(dir, rows), 1, want, rows);
    EXPECT_FALSE(std::filesystem::exists(dir / "out.csv")) << rows;
  }
}

TEST(CliMessages, DirectionsWhoseNormOverflowsOrUnderflowsAreNormalised) {
  const auto dir = test_dir("msg_rays_norm");
  // |(1e308, 1e308, 1e308)| overflows double and was called "zero"; |(1e-320, 0, 0)|
  // underflows to 0. Both are directions: (1, 1, 1)/sqrt(3) and (1, 0, 0).
  const RunResult r =
      trace(dir, "0,0,1,0,1e308,1e308,1e308\n0,0,1,0,1e-320,0,0\n0,0,1,0,-1.7e308,0,1.7e308\n");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::istringstream out(read_bytes(dir / "out.csv"));
  std::string line;
  std::vector<std::vector<double>> dirs;
  while (std::getline(out, line)) {
    if (line.empty() || !std::isdigit(static_cast<unsigned char>(line[0]))) continue;
    std::stringstream cells(line);
    std::vector<std::string> c;
    for (std::string cell; std::getline(cells, cell, ',');)
      c.push_back(cell);
    ASSERT_GE(c.size(), 8u) << line;
    dirs.push_back({std::stod(c[5]), std::stod(c[6]), std::stod(c[7])});
  }
  ASSERT_EQ(dirs.size(), 3u);
  const double s = 1.0 / std::sqrt(3.0), h = 1.0 / std::sqrt(2.0);
  const std::vector<std::vector<double>> want = {{s, s, s}, {1, 0, 0}, {-h, 0, h}};
  for (size_t i = 0; i < 3; ++i)
    for (size_t k = 0; k < 3; ++k)
      EXPECT_NEAR(dirs[i][k], want[i][k], 1e-15) << "ray " << i;
}

// ---- ranges of numeric options -------------------------------------------------------------

TEST(CliMessages, RangeErrorsQuoteTheValueAndShowShortBounds) {
  const std::regex long_number("[0-9]{20}");
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      // A range of doubles.
      {"diff a.exr b.exr --level 0.9", "--level: expected a number in [1e-12, 0.5], got '0.9'"},
      {"diff a.exr b.exr --max-fraction 1.5", "--max-fraction: expected a number in [0, 1], got '1.5'"},
      {"display a.exr b.png --exposure 5000", "--exposure: expected a number in [-1000, 1000], got '5000'"},
      {"display a.exr b.png --auto-percentile 0",
       "--auto-percentile: expected a number in [1e-9, 100], got '0'"},
      {"worldline p.json -o w.csv --tolerance 1",
       "--tolerance: expected a number in [1e-13, 0.001], got '1'"},
      {"export " + kScene + " -o x.glb --plane-extent 1e999",
       "--plane-extent: expected a number in [1, 1000000], got '1e999'"},
      {"export " + kScene + " -o x.glb --sphere-tolerance nan",
       "--sphere-tolerance: expected a number in [1e-7, 0.1], got 'nan'"},
      // A range of whole numbers.
      {"export " + kScene + " -o x.glb --checker-cells 1.5",
       "--checker-cells: expected a whole number in [2, 1024], got '1.5'"},
      {"export " + kScene + " -o x.glb --checker-cells 99999999999999999999999",
       "--checker-cells: expected a whole number in [2, 1024], got '99999999999999999999999'"},
      // A positive number: CLI::PositiveNumber printed DBL_MAX with 309 digits.
      {"diff a.exr b.exr --threshold -1", "--threshold: expected a finite number > 0, got '-1'"},
      {"diff a.exr b.exr --scale inf", "--scale: expected a finite number > 0, got 'inf'"},
      // render's own ranges.
      {"render " + kScene + " --threads 0", "--threads: expected a whole number in [1, 4096], got '0'"},
      {"render " + kScene + " --spp 0", "--spp: expected a whole number in [1, 16777216], got '0'"},
      {"render " + kScene + " --time-limit 1e999",
       "--time-limit: expected a number in [1e-6, 1000000000], got '1e999'"},
      {"render " + kScene + " --target-noise 1e-12",
       "--target-noise: expected a number in [1e-9, 10], got '1e-12'"},
  };
  for (const Case& c : cases) {
    const RunResult r = run_relray(c.args);
    expect_one_line_error(r, 2, c.message, c.args);
    // The value the user wrote may be long; the message's own numbers are not.
    std::string own = r.output;
    const std::size_t got = own.find("got '");
    if (got != std::string::npos) own.erase(got);
    EXPECT_FALSE(std::regex_search(own, long_number)) << c.args << ": " << r.output;
  }
}

// ---- relray:target -------------------------------------------------------------------------

TEST(CliMessages, TargetMetadataSaysWhichOfNoiseAndTimeWereAsked) {
  const auto dir = test_dir("msg_target");
  const std::string base = "render " + kScene + " -q --set camera.resolution=[16,9] --set render.spp=2 ";
  struct Case {
    std::string options, starts;
  };
  const Case cases[] = {
      {"--target-noise 0.5", "target noise 0.5, no time limit: "},
      {"--time-limit 1e-6", "no target noise, time limit 1e-06 s: "},
      {"--target-noise 0.5 --time-limit 100", "target noise 0.5, time limit 100 s: "},
  };
  int k = 0;
  for (const Case& c : cases) {
    const auto out = dir / ("t" + std::to_string(k++) + ".exr");
    const RunResult r = run_relray(base + c.options + " -o " + out.string());
    ASSERT_EQ(r.exit_code, 0) << c.options << ": " << r.output;
    const std::string target = read_exr(out).spec.get_string_attribute("relray:target");
    EXPECT_EQ(target.rfind(c.starts, 0), 0u) << c.options << ": " << target;
    EXPECT_EQ(target.find(" 0 s"), std::string::npos) << target;
    EXPECT_EQ(target.find("noise 0,"), std::string::npos) << target;
  }
}

// ---- glTF images ---------------------------------------------------------------------------

// A PNG that is only a signature and an IHDR chunk claiming `w` x `h` RGB 8-bit texels.
std::string png_header(std::uint32_t w, std::uint32_t h) {
  auto be32 = [](std::string& s, std::uint32_t v) {
    for (int k = 3; k >= 0; --k)
      s += char((v >> (8 * k)) & 255);
  };
  std::string data;
  be32(data, w);
  be32(data, h);
  data += std::string("\x08\x02\x00\x00\x00", 5);
  std::string out = "\x89PNG\r\n\x1a\n";
  be32(out, 13);
  const std::string td = "IHDR" + data;
  out += td;
  be32(out, std::uint32_t(crc32(0, reinterpret_cast<const Bytef*>(td.data()), uInt(td.size()))));
  return out;
}

TEST(CliMessages, AHugeGltfImageIsRefusedFromItsHeaderNamingTheImage) {
  const auto dir = test_dir("msg_gltf_image");
  std::filesystem::create_directories(dir / "model");
  relray::test::GltfBuilder g;
  g.positions = {-1, -1, 0, 1, -1, 0, 0, 1, 0};
  g.uvs = {0, 0, 1, 0, 0, 1};
  g.indices = {0, 1, 2};
  g.material = {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}, {"metallicFactor", 0}}}};
  nlohmann::json j = g.json();
  j["images"] = nlohmann::json::array({{{"uri", "huge.png"}}});
  j["textures"] = nlohmann::json::array({{{"source", 0}}});
  write_text(dir / "model" / "huge.png", png_header(65535, 65535));
  write_text(dir / "model" / "model.gltf", j.dump());
  write_text(dir / "scene.json", R"({ "format": "relray-scene/1",
    "camera": { "resolution": [8, 8], "position": [0, 0, -3], "forward": [0, 0, 1] },
    "objects": [ { "type": "gltf", "file": "model/model.gltf" } ] })");
  // 12 GiB of texels under 1 GiB of address space: refused from the header, named, before
  // anything is allocated for it (not under AddressSanitizer, whose shadow memory needs
  // more address space).
  const auto t0 = std::chrono::steady_clock::now();
  const RunResult r = run_command(std::string(kAsan ? "" : "ulimit -v 1048576; ") + RELRAY_CLI + " render " +
                                  (dir / "scene.json").string() + " -q -o " + (dir / "o.exr").string());
  expect_one_line_error(
      r, 1, "images[0]: the image 'huge.png' is a 65535x65535 PNG, more than the 8192x8192 texels",
      "65535x65535 PNG");
  EXPECT_EQ(r.output.find("camera.resolution"), std::string::npos) << r.output;
  EXPECT_LT(seconds_since(t0), 10.0);
  EXPECT_FALSE(std::filesystem::exists(dir / "o.exr"));
}

// ---- long output names ---------------------------------------------------------------------

// Names of 251-255 bytes: the file itself fits NAME_MAX, so the command must not fail for
// the temporary name it writes first. (Fails until the temporary-name fix of the file
// writers is merged: issue 24, the writers' part.)
TEST(CliMessages, OutputNamesOf253BytesAreWritten) {
  const auto dir = test_dir("msg_long_names");
  const std::string name = std::string(249, 'w') + ".csv";
  ASSERT_EQ(name.size(), 253u);
  const RunResult w = run_relray("worldline " + std::string(RELRAY_SOURCE_DIR) +
                                 "/scenes/worldline_hyperbolic_profile.json -o " + (dir / name).string());
  EXPECT_EQ(w.exit_code, 0) << w.output;
  EXPECT_TRUE(std::filesystem::exists(dir / name));
  const std::string tname = std::string(249, 't') + ".csv";
  write_text(dir / "rays.csv", kRays + "0,0,1.2,0,0,0,1\n");
  const RunResult t = run_relray("trace " + kScene + " --rays " + (dir / "rays.csv").string() + " -o " +
                                 (dir / tname).string());
  EXPECT_EQ(t.exit_code, 0) << t.output;
  EXPECT_TRUE(std::filesystem::exists(dir / tname));
}

// ---- worldline row bounds ------------------------------------------------------------------

std::filesystem::path profile(const std::filesystem::path& dir, const std::string& segments,
                              const std::string& rows) {
  return write_text(dir / "p.json", R"({ "format": "relray-worldline-profile/1", "units": "c=1",
    "segments": [ )" + segments + " ]" + rows +
                                        " }");
}

TEST(CliMessages, AWorldlineProfileBeyondTheReadersLimitFailsAtOnceNamingItsSpanAndStep) {
  const auto dir = test_dir("msg_worldline_bound");
  struct Case {
    std::string segments, rows, message;
  };
  const Case cases[] = {
      // 9.9e6 rows took 113 s and 5.8 GB and wrote 881 MB that render refuses.
      {R"({ "duration": 9.9e6, "acceleration": [0, 0, 0] })", R"(, "rows": { "step": 1 })",
       "p.json: the row step 1 over the profile's span of proper time 9900000 (tau 0 to 9900000) makes "
       "9900001 "
       "rows, more than the 894771 a worldline file relray reads can hold (256 MiB at 300 bytes a row)"},
      {R"({ "duration": 1e300, "acceleration": [0, 0, 0] })", R"(, "rows": { "per_tau": 1 })",
       "the row step 1 over the profile's span of proper time 1e+300 (tau 0 to 1e+300) makes about 1e+300 "
       "rows"},
      // A linear segment to 1e300 integrated for 40 s and 3.9 GB before failing.
      {R"({ "duration": 1, "acceleration": { "from": [0, 0, 0], "to": [0, 0, 1e300] } })", "",
       "p.json: segments[0]: this linear segment ends at |a| = 1e+300 and lasts tau 1: integrated, it gets a "
       "row every 0.2 of rapidity along the path, at least 5e+300 rows, more than the 894771"},
      // One row over the limit.
      {R"({ "duration": 894771, "acceleration": [0, 0, 0] })", R"(, "rows": { "step": 1 })",
       "makes 894772 rows, more than the 894771"},
  };
  for (const Case& c : cases) {
    const auto p = profile(dir, c.segments, c.rows);
    const auto t0 = std::chrono::steady_clock::now();
    const RunResult r = run_relray("worldline " + p.string() + " -o " + (dir / "w.csv").string());
    const double s = seconds_since(t0);
    expect_one_line_error(r, 1, c.message, c.segments);
    EXPECT_LT(s, 1.0) << c.segments;
    std::printf("refused in %.3f s: %s\n", s, c.segments.c_str());
    EXPECT_FALSE(std::filesystem::exists(dir / "w.csv"));
  }
}

TEST(CliMessages, AWorldlineProfileJustWithinTheLimitIsWrittenAndRead) {
  const auto dir = test_dir("msg_worldline_limit");
  const auto p =
      profile(dir, R"({ "duration": 894770, "acceleration": [0, 0, 0] })", R"(, "rows": { "step": 1 })");
  const auto w = dir / "w.csv";
  const RunResult r = run_relray("worldline " + p.string() + " -o " + w.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("worldline: 894771 rows to tau 894770"), std::string::npos) << r.output;
  EXPECT_LE(std::filesystem::file_size(w), 256ull << 20);
  // relray render reads it: one frame at its first row.
  const RunResult f = run_relray("render " + kScene +
                                 " -q --set camera.resolution=[4,4] --set render.spp=1 "
                                 "--worldline " +
                                 w.string() + " --per-row --frames 0:0 -o " + (dir / "f.%04d.exr").string());
  EXPECT_EQ(f.exit_code, 0) << f.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "f.0000.exr")) << f.output;
}

} // namespace
} // namespace relray::e2e
