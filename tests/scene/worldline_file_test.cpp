// The relray-worldline/1 reader: the example file against the closed form it was written
// from, a round trip of hyperbolic motion to rapidity 50 through text, and every kind of
// bad file as a one-line error naming the file and the line.
#include "relray/scene/formats/worldline_file.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <numbers>

namespace relray::scene {
namespace {

const std::string kHead = std::string(kWorldlineHeader) + "\n";

std::string error_of(const std::string& text) {
  try {
    (void)load_worldline_string(text, "wl.csv");
  } catch (const WorldlineFileError& e) {
    return e.what();
  }
  return "no error";
}

// Expect the error to start with "wl.csv:<line>: " and say `what`, on one line.
void expect_error(const std::string& text, int line, const std::string& what) {
  const std::string e = error_of(text);
  const std::string prefix = "wl.csv:" + std::to_string(line) + ": ";
  EXPECT_EQ(e.rfind(prefix, 0), 0u) << e;
  EXPECT_NE(e.find(what), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
}

// Two consistent rows of inertial motion at u = (0.75, 0, 0), gamma = 1.25.
const std::string kRows = "0,0,0,0,0,0.75,0,0\n"
                          "2,2.5,1.5,0,0,0.75,0,0\n";
const std::string kCols = "tau,t,x,y,z,ux,uy,uz\n";

TEST(WorldlineFile, TheExampleMatchesTheClosedFormItWasWrittenFrom) {
  const relativity::Worldline w =
      load_worldline_file(std::filesystem::path(RELRAY_SOURCE_DIR) / "scenes/worldline_hyperbolic.csv");
  ASSERT_EQ(w.rows().size(), 41u);
  const double alpha = 0.05;
  for (double tau = 0.0; tau <= 40.0; tau += 0.37) {
    const relativity::WorldlineSample s = w.sample(tau);
    const double e = alpha * tau;
    EXPECT_NEAR(s.velocity.rapidity(), e, 1e-14) << tau;
    EXPECT_NEAR(s.event.t, std::sinh(e) / alpha, 1e-12 * (1.0 + s.event.t)) << tau;
    EXPECT_NEAR(s.event.x.z, -4.0 + 2.0 * std::pow(std::sinh(0.5 * e), 2) / alpha, 1e-12 * 60) << tau;
    EXPECT_EQ(s.event.x.x, 0.0);
    EXPECT_EQ(s.event.x.y, 1.0);
  }
}

TEST(WorldlineFile, TheOrbitExampleShowsThomasPrecession) {
  // scenes/worldline_orbit.csv: one orbit at beta 0.5 about -y (x = 5 cos phi, z = 5 sin phi),
  // 256 rows. Fermi-Walker transport turns the camera by 2 pi (gamma - 1) about +y; with 256
  // geodesic steps the polygon's shortfall (about 1/rows^2) is ~1e-4 rad.
  const relativity::Worldline w =
      load_worldline_file(std::filesystem::path(RELRAY_SOURCE_DIR) / "scenes/worldline_orbit.csv");
  ASSERT_EQ(w.rows().size(), 257u);
  const double gamma = 2.0 / std::sqrt(3.0);
  const glm::dvec3 x = w.row_orientations().back() * glm::dvec3(1, 0, 0);
  const double turned = std::atan2(-x.z, x.x); // about +y: x goes toward -z
  const double err = std::abs(turned - 2.0 * std::numbers::pi * (gamma - 1.0));
  std::cout << "[ orbit example ] turned " << turned << " rad about +y, error " << err << " rad\n";
  EXPECT_LE(err, 5e-4);
  EXPECT_NEAR(x.y, 0.0, 1e-12);
}

TEST(WorldlineFile, HyperbolicMotionToRapidity50ThroughText) {
  // Written with 17 significant digits (a double round trip), read back, sampled between rows.
  const double alpha = 2.0;
  std::string text = kHead + "# a comment line\n" + kCols;
  char buf[256];
  for (int k = 0; k <= 20; ++k) {
    const double tau = 2.5 * k / alpha, e = alpha * tau;
    std::snprintf(buf, sizeof buf, "%.17g, %.17g, %.17g, 0, 0, %.17g, 0, 0\n", tau, std::sinh(e) / alpha,
                  2.0 * std::pow(std::sinh(0.5 * e), 2) / alpha, std::sinh(e));
    text += buf;
    if (k == 3) text += "\n"; // blank lines are skipped
  }
  const relativity::Worldline w = load_worldline_string(text, "wl.csv");
  double max_eta = 0.0, max_event = 0.0;
  for (double f = 0.05; f < 49.9; f += 0.731) {
    const double tau = f / alpha;
    const relativity::WorldlineSample s = w.sample(tau);
    max_eta = std::max(max_eta, std::abs(s.velocity.rapidity() - f) / f);
    max_event = std::max(max_event, std::abs(s.event.t - std::sinh(f) / alpha) / (std::sinh(f) / alpha));
    const double x = 2.0 * std::pow(std::sinh(0.5 * f), 2) / alpha;
    max_event = std::max(max_event, std::abs(s.event.x.x - x) / x);
  }
  std::cout << "[ file ] max relative error: rapidity " << max_eta << ", event " << max_event << "\n";
  EXPECT_LE(max_eta, 1e-12);
  EXPECT_LE(max_event, 1e-9);
}

TEST(WorldlineFile, ColumnsInAnyOrderAndQuaternionsAreRead) {
  const std::string text = kHead + "qw,qx,qy,qz,tau,ux,uy,uz,t,x,y,z\n" + "1,0,0,0, 0,0.75,0,0, 0,0,0,0\n" +
                           "0,0,0,1, 2,0.75,0,0, 2.5,1.5,0,0\r\n";
  const relativity::Worldline w = load_worldline_string(text, "wl.csv");
  EXPECT_TRUE(w.orientation_from_rows());
  const relativity::WorldlineSample s = w.sample(1.0);
  EXPECT_NEAR(s.event.x.x, 0.75, 1e-15);
  EXPECT_NEAR(s.event.t, 1.25, 1e-15);
  // Half of a turn by pi about z.
  const glm::dvec3 x = s.orientation * glm::dvec3(1, 0, 0);
  EXPECT_NEAR(x.y, 1.0, 1e-15);
}

TEST(WorldlineFile, BadFilesAreOneLineErrorsNamingTheLine) {
  expect_error("", 1, "expected the header line '# relray-worldline/1 units: c = 1");
  expect_error("tau,t,x,y,z,ux,uy,uz\n", 1, "expected the header line");
  expect_error("# relray-worldline/2 units: c = 1\n" + kCols + kRows, 1,
               "expected format relray-worldline/1");
  expect_error(kHead, 1, "expected a column line");
  // Missing column.
  expect_error(kHead + "tau,t,x,y,z,ux,uy\n" + kRows, 2, "expected a column 'uz'");
  expect_error(kHead + "tau,t,x,y,z,ux,uy,uz,w\n", 2, "got 'w'");
  expect_error(kHead + "tau,t,x,y,z,ux,uy,uz,x\n", 2, "got 'x' twice");
  expect_error(kHead + "tau,t,x,y,z,ux,uy,uz,qw,qx\n", 2, "all of qw,qx,qy,qz or none");
  // One row.
  expect_error(kHead + kCols + "0,0,0,0,0,0,0,0\n", 3, "expected at least two rows, got 1");
  // Unsorted tau (and equal tau).
  expect_error(kHead + kCols + kRows + "1,3,2,0,0,0.75,0,0\n", 5,
               "expected tau to increase strictly, got tau = 1 after 2");
  expect_error(kHead + kCols + kRows + "2,3,2,0,0,0.75,0,0\n", 5, "expected tau to increase strictly");
  // Spacelike step: 3 in x within 2.5 of t.
  expect_error(kHead + kCols + "0,0,0,0,0,0.75,0,0\n2,2.5,3,0,0,0.75,0,0\n", 4,
               "expected a timelike step from the previous row (|dx/dt| < 1), got |dx|/dt = 1.2");
  expect_error(kHead + kCols + "0,0,0,0,0,0,0,0\n1,0,0,0,0,0,0,0\n", 4, "expected t to increase");
  // Lightlike: |dx| = dt exactly, at speeds where a timelike step would leave a visible gap.
  expect_error(kHead + kCols + "0,0,0,0,0,0,0,0\n1,1,1,0,0,0,0,0\n", 4,
               "expected a timelike step from the previous row (|dx/dt| < 1), got |dx|/dt = 1");
  // NaN, inf, not a number, wrong count.
  expect_error(kHead + kCols + "0,0,0,0,0,0.75,0,0\n2,2.5,nan,0,0,0.75,0,0\n", 4,
               "expected a finite number in column 'x', got 'nan'");
  expect_error(kHead + kCols + "0,0,0,0,0,0.75,0,0\n2,2.5,1.5,0,0,inf,0,0\n", 4, "column 'ux', got 'inf'");
  expect_error(kHead + kCols + "0,0,0,0,0,0.75,0,0\n2,2.5,1.5,0,0,1e999,0,0\n", 4, "(out of range)");
  expect_error(kHead + kCols + "0,0,0,0,0,0.75,0,0\n2,2.5,1.5m,0,0,0.75,0,0\n", 4,
               "expected a number in column 'x', got '1.5m'");
  expect_error(kHead + kCols + "0,0,0,0,0,0.75,0,0\n2,2.5,,0,0,0.75,0,0\n", 4, "column 'x', got ''");
  expect_error(kHead + kCols + "0,0,0,0,0,0.75,0,0\n2,2.5,1.5,0,0,0.75,0\n", 4,
               "expected 8 comma-separated values, got 7");
  // Inconsistent four-velocity: the events say u = 0.75, the second row says 0.8.
  expect_error(kHead + kCols + "0,0,0,0,0,0.75,0,0\n2,2.5,1.5,0,0,0.8,0,0\n", 4,
               "expected the four-velocities to agree with the events");
  // Four-velocity too fast, quaternion not unit.
  expect_error(kHead + kCols + "0,0,0,0,0,1e305,0,0\n2,2.5,1.5,0,0,0.75,0,0\n", 3, "rapidity <= 700");
  expect_error(kHead + "tau,t,x,y,z,ux,uy,uz,qw,qx,qy,qz\n" + "0,0,0,0,0,0.75,0,0,1,0,0,0\n" +
                   "2,2.5,1.5,0,0,0.75,0,0,1,0,0.1,0\n",
               4, "expected a unit orientation quaternion");
}

TEST(WorldlineFile, AMissingFileNamesIt) {
  try {
    (void)load_worldline_file("/nonexistent/wl.csv");
    FAIL();
  } catch (const WorldlineFileError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("/nonexistent/wl.csv: cannot open the worldline file", 0), 0u)
        << e.what();
  }
}

} // namespace
} // namespace relray::scene
