// generate_worldline's row bound (kMaxProfileRows, what a worldline file relray reads can
// hold): a profile whose row grid or linear segments make more rows is refused before any
// integration, in well under a second, naming its span and step or its segment; a profile
// at the limit is generated with exactly that many rows (issue 24 item 7).
#include "relray/relativity/acceleration_profile.h"

#include <chrono>
#include <gtest/gtest.h>
#include <string>

namespace relray::relativity {
namespace {

AccelerationProfile profile(double duration, double step, bool linear = false,
                            glm::dvec3 to = glm::dvec3(0.0)) {
  AccelerationProfile p;
  AccelerationSegment s;
  s.duration = duration;
  s.linear = linear;
  s.to = to;
  p.segments = {s};
  p.row_step = step;
  return p;
}

// The message generate_worldline refuses `p` with, and how long it took.
std::pair<std::string, double> refusal(const AccelerationProfile& p) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string what;
  try {
    (void)generate_worldline(p);
  } catch (const AccelerationProfileError& e) {
    what = e.what();
  }
  return {what, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
}

TEST(ProfileRowBound, TheLimitIsWhatTheReadersFileLimitHolds) {
  // 256 MiB less 4 KiB of header, over 300-byte rows (12 doubles of 24 characters).
  EXPECT_EQ(kMaxProfileRows, 894771);
  EXPECT_LE(std::uint64_t(kMaxProfileRows) * 300 + 4096, 256ull << 20);
}

TEST(ProfileRowBound, ARowGridBeyondTheLimitIsRefusedAtOnceNamingSpanAndStep) {
  const auto [m1, s1] = refusal(profile(9.9e6, 1.0));
  EXPECT_EQ(m1,
            "the row step 1 over the profile's span of proper time 9900000 (tau 0 to 9900000) makes 9900001 "
            "rows, more than the 894771 a worldline file relray reads can hold (256 MiB at 300 bytes a row); "
            "give a larger rows.step (fewer rows.per_tau) or a shorter profile");
  EXPECT_LT(s1, 0.5);
  // span / step beyond any integer: counted in double, never converted.
  const auto [m2, s2] = refusal(profile(1e300, 1e-300));
  EXPECT_NE(m2.find("makes about inf rows"), std::string::npos) << m2;
  EXPECT_LT(s2, 0.5);
  const auto [m3, s3] = refusal(profile(double(kMaxProfileRows), 1.0));
  EXPECT_NE(m3.find("makes 894772 rows"), std::string::npos) << m3;
}

TEST(ProfileRowBound, ALinearSegmentWhoseRowsExceedTheLimitIsRefusedBeforeIntegrating) {
  // Integrated with a row every 0.2 / 1e300 of proper time: 40 s and 3.9 GB before.
  const auto [m, s] = refusal(profile(1.0, 0.0, true, {0, 0, 1e300}));
  EXPECT_EQ(
      m, "this linear segment ends at |a| = 1e+300 and lasts tau 1: integrated, it gets a row every 0.2 of "
         "rapidity along the path, at least 5e+300 rows, more than the 894771 a worldline file relray reads "
         "can hold (256 MiB at 300 bytes a row); lower the acceleration or shorten the segment");
  EXPECT_LT(s, 0.5);
  // A small one is integrated as before.
  EXPECT_NO_THROW((void)generate_worldline(profile(1.0, 0.0, true, {0, 0, 0.5})));
}

TEST(ProfileRowBound, AProfileAtTheLimitIsGenerated) {
  const GeneratedWorldline g = generate_worldline(profile(double(kMaxProfileRows - 1), 1.0));
  EXPECT_EQ(long(g.rows.size()), kMaxProfileRows);
  EXPECT_EQ(g.rows.back().tau, double(kMaxProfileRows - 1));
}

} // namespace
} // namespace relray::relativity
