// The worldline profile reader (units, defaults, the velocity syntax, errors with file and
// JSON path) and the worldline writer (round trip through the strict reader, atomic write).
#include "relray/scene/formats/worldline_file.h"
#include "relray/scene/formats/worldline_profile.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

namespace relray::scene {
namespace {

const std::string kHead = R"({ "format": "relray-worldline-profile/1", )";

TEST(WorldlineProfile, CUnitsDefaultsAndSegments) {
  const WorldlineProfile p =
      load_worldline_profile_string(kHead + R"("start": { "tau": 1, "t": 2, "position": [0, 1.5, -8],
        "velocity": { "beta": 0.6, "direction": [0, 0, 2] }, "orientation": [0, 0, 1, 0] },
      "segments": [ { "duration": 3, "acceleration": [0, 0, 0.25] },
                    { "duration": 1, "acceleration": { "from": [0, 0, 1], "to": [0, 1, 0] }, "frame": "world" } ],
      "rows": { "per_tau": 8 }, "tolerance": 1e-9 })",
                                    "p.json");
  const auto& a = p.profile;
  EXPECT_FALSE(p.si);
  EXPECT_EQ(a.tau0, 1.0);
  EXPECT_EQ(a.t0, 2.0);
  EXPECT_EQ(a.x0, glm::dvec3(0, 1.5, -8));
  // beta 0.6: gamma beta = 0.75.
  EXPECT_NEAR(a.u0.z, 0.75, 1e-15);
  EXPECT_EQ(a.q0, glm::dquat(0, 0, 1, 0));
  ASSERT_EQ(a.segments.size(), 2u);
  EXPECT_FALSE(a.segments[0].linear);
  EXPECT_EQ(a.segments[0].frame, relativity::AccelerationFrame::Ship);
  EXPECT_EQ(a.segments[0].from, glm::dvec3(0, 0, 0.25));
  EXPECT_TRUE(a.segments[1].linear);
  EXPECT_EQ(a.segments[1].frame, relativity::AccelerationFrame::World);
  EXPECT_EQ(a.segments[1].to, glm::dvec3(0, 1, 0));
  EXPECT_EQ(a.row_step, 0.125);
  EXPECT_EQ(a.tolerance, 1e-9);
}

TEST(WorldlineProfile, SIUnitsAndGConvertToSceneUnits) {
  // One g for one Julian year, scene unit 1 km: g tau / c = 9.80665 * 31557600 / 299792458.
  const WorldlineProfile p = load_worldline_profile_string(
      kHead + R"("units": "SI", "length_m": 1000, "start": { "position": [500, 0, 0], "t": 1 },
      "segments": [ { "duration": 31557600, "acceleration_g": [1, 0, 0] },
                    { "duration": 2, "acceleration": [0, 9.80665, 0] } ],
      "rows": { "step": 86400 } })",
      "si.json");
  const double c = 299792458.0;
  const auto& a = p.profile;
  EXPECT_TRUE(p.si);
  EXPECT_DOUBLE_EQ(a.x0.x, 0.5);
  EXPECT_DOUBLE_EQ(a.t0, c / 1000.0);
  EXPECT_DOUBLE_EQ(a.segments[0].duration, 31557600.0 * c / 1000.0);
  EXPECT_DOUBLE_EQ(a.segments[0].from.x * a.segments[0].duration, 9.80665 * 31557600.0 / c);
  EXPECT_DOUBLE_EQ(a.segments[1].from.y, a.segments[0].from.x);
  EXPECT_DOUBLE_EQ(a.row_step, 86400.0 * c / 1000.0);
  // Generated: after the year at 1 g the rapidity is g tau / c = 1.0323 (hyperbolic motion
  // from rest), and the coordinate time sinh of it in years.
  const relativity::GeneratedWorldline g = relativity::generate_worldline(a);
  const relativity::WorldlineRow& year = g.rows[g.rows.size() - 2];
  EXPECT_EQ(year.tau, a.tau0 + a.segments[0].duration);
  const double eta = 9.80665 * 31557600.0 / c;
  EXPECT_NEAR(std::asinh(year.u.x), eta, 1e-14);
  EXPECT_NEAR((year.event.t - a.t0) / p.time_unit, std::sinh(eta) / eta * 31557600.0, 1e-6);
}

std::string error_of(const std::string& body) {
  try {
    (void)load_worldline_profile_string(kHead + body, "bad.json");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(WorldlineProfile, ErrorsNameTheFileAndTheJsonPath) {
  const std::string seg = R"("segments": [ { "duration": 1, "acceleration": [0, 0, 1] } ])";
  const struct {
    std::string body, expect;
  } cases[] = {
      {seg + R"(, "speed": 1 })", "bad.json: speed: unknown key"},
      {R"("segments": [ { "acceleration": [0, 0, 1] } ] })",
       "bad.json: segments[0].duration: missing required key"},
      {R"("segments": [ { "duration": -1, "acceleration": [0, 0, 1] } ] })",
       "bad.json: segments[0].duration: expected a number > 0"},
      {R"("segments": [ { "duration": 1 } ] })",
       "bad.json: segments[0]: expected exactly one of acceleration"},
      {R"("segments": [ { "duration": 1, "acceleration": [0, 0, 1], "frame": "lab" } ] })",
       "bad.json: segments[0].frame:"},
      {R"("segments": [ { "duration": 1, "acceleration": { "from": [0, 0, 1] } } ] })",
       "bad.json: segments[0].acceleration.to: missing"},
      {R"("segments": [ { "duration": 1, "acceleration_g": [0, 0, 1] } ] })",
       "bad.json: segments[0].acceleration_g: expected length_m"},
      {R"("units": "SI", )" + seg + "}", "bad.json: length_m: missing required key"},
      {R"("segments": [] })", "bad.json: segments: expected at least one segment"},
      {seg + R"(, "start": { "velocity": { "beta": 1, "direction": [0, 0, 1] } } })",
       "bad.json: start.velocity.beta:"},
      {seg + R"(, "start": { "orientation": [1, 1, 0, 0] } })",
       "bad.json: start.orientation: expected a unit quaternion"},
      {seg + R"(, "rows": { "per_tau": 2, "step": 1 } })", "bad.json: rows: expected exactly one of per_tau"},
      {seg + R"(, "tolerance": 0.5 })", "bad.json: tolerance:"},
      {R"("units": "SI", "length_m": 1e-300, "segments": [ { "duration": 1e300, "acceleration": [0, 0, 1] } ] })",
       "bad.json: segments[0].duration: expected a value that stays finite"},
  };
  for (const auto& c : cases) {
    const std::string e = error_of(c.body);
    EXPECT_EQ(e.rfind(c.expect, 0), 0u) << c.body << "\n -> " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
  EXPECT_EQ(error_of(R"("units": "c=1" })").rfind("bad.json: segments: missing required key", 0), 0u);
  try {
    (void)load_worldline_profile_string(R"({ "format": "relray-scene/1" })", "x.json");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("x.json: format: expected \"relray-worldline-profile/1\""),
              std::string::npos)
        << e.what();
  }
}

TEST(WorldlineWriter, RoundTripsEveryDoubleThroughTheReader) {
  std::vector<relativity::WorldlineRow> rows;
  for (int k = 0; k < 5; ++k) {
    relativity::WorldlineRow r;
    const double tau = 0.1 * k + 1e-17 * k;
    r.tau = tau;
    // Hyperbolic motion along y at alpha = 1/3 (consistent rows).
    const double e = tau / 3.0;
    r.event = relativity::FourVector{3.0 * std::sinh(e),
                                     {0.1, 1.0 + 6.0 * std::pow(std::sinh(e / 2), 2), -1.0 / 3}};
    r.u = {0.0, std::sinh(e), 0.0};
    r.orientation = glm::normalize(glm::dquat(1.0, 1e-3 * k, 0.0, 0.0));
    rows.push_back(r);
  }
  const std::string text = format_worldline_file(rows, {"hello\nworld"});
  EXPECT_EQ(
      text.rfind(std::string(kWorldlineHeader) + "\n# hello world\ntau,t,x,y,z,ux,uy,uz,qw,qx,qy,qz\n", 0),
      0u)
      << text;
  const relativity::Worldline w = load_worldline_string(text, "rt.csv");
  ASSERT_EQ(w.rows().size(), rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(w.rows()[i].tau, rows[i].tau);
    EXPECT_EQ(w.rows()[i].event.t, rows[i].event.t);
    EXPECT_EQ(w.rows()[i].event.x, rows[i].event.x);
    EXPECT_EQ(w.rows()[i].u, rows[i].u);
    EXPECT_EQ(*w.rows()[i].orientation, *rows[i].orientation);
  }
}

TEST(WorldlineWriter, RefusesRowsTheReaderRejectsAndLeavesNoFile) {
  const auto dir = std::filesystem::temp_directory_path() / "relray_worldline_writer_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  relativity::WorldlineRow a, b;
  b.tau = 1.0;
  b.event.t = 0.5;
  b.event.x = {2.0, 0.0, 0.0}; // spacelike
  EXPECT_THROW(write_worldline_file(dir / "w.csv", {a, b}), WorldlineFileError);
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  b.event.t = 1.0;
  b.event.x = {0.0, 0.0, 0.0};
  write_worldline_file(dir / "w.csv", {a, b});
  EXPECT_EQ(load_worldline_file(dir / "w.csv").rows().size(), 2u);
  size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    n += 1 + 0 * e.path().empty();
  EXPECT_EQ(n, 1u); // no temporary left
  std::filesystem::remove_all(dir);
}

} // namespace
} // namespace relray::scene
