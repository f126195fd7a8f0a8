// The one format of times on relray's command line (src/cli/duration_text.h).
#include "duration_text.h"

#include <gtest/gtest.h>
#include <limits>

namespace relray::cli {
namespace {

TEST(DurationText, ThreeSignificantDigitsInAUnitThatFits) {
  EXPECT_EQ(duration_text(0.00041), "0.41 ms");
  EXPECT_EQ(duration_text(0.0123), "12.3 ms");
  EXPECT_EQ(duration_text(0.12345), "123 ms");
  EXPECT_EQ(duration_text(1.25), "1.25 s");
  EXPECT_EQ(duration_text(1.2), "1.2 s"); // trailing zeros dropped
  EXPECT_EQ(duration_text(59.9), "59.9 s");
  EXPECT_EQ(duration_text(123.0), "2 min 3 s");
  EXPECT_EQ(duration_text(3599.0), "59 min 59 s");
  EXPECT_EQ(duration_text(3 * 3600.0 + 25 * 60.0 + 10.0), "3 h 25 min");
}

TEST(DurationText, UnitChosenAfterRounding) {
  // 999.7 ms rounds to 1.00e3 ms: said in seconds, not as "1e+03 ms".
  EXPECT_EQ(duration_text(0.9997), "1 s");
  EXPECT_EQ(duration_text(0.9994), "999 ms");
  // 59.97 s rounds to 60.0 s: a minute.
  EXPECT_EQ(duration_text(59.97), "1 min 0 s");
  EXPECT_EQ(duration_text(3599.7), "1 h 0 min");
}

TEST(DurationText, EdgesAreWords) {
  EXPECT_EQ(duration_text(0.0), "0 s");
  EXPECT_EQ(duration_text(2e-5), "0.02 ms");
  EXPECT_EQ(duration_text(1e-9), "< 0.001 ms");
  EXPECT_EQ(duration_text(-1.0), "n/a");
  EXPECT_EQ(duration_text(std::numeric_limits<double>::quiet_NaN()), "n/a");
  EXPECT_EQ(duration_text(std::numeric_limits<double>::infinity()), "n/a");
}

} // namespace
} // namespace relray::cli
