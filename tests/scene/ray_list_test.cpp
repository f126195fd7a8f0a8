// The relray-rays/1 reader (scene/ray_list_file.h): a bad cell is quoted as itself with
// its line and column (number and name); a direction is normalised whatever its size
// (its norm may overflow or underflow double), and a zero one quotes its cells (issue 24).
#include "relray/scene/ray_list_file.h"

#include <cmath>
#include <gtest/gtest.h>

namespace relray::scene {
namespace {

const std::string kHead = "# relray-rays/1 units: c = 1, lengths in scene units, t in scene units / c\n"
                          "t,x,y,z,dx,dy,dz\n";

std::string refusal(const std::string& rows) {
  try {
    (void)load_ray_list_string(kHead + rows, "r.csv");
  } catch (const RayListError& e) {
    return e.what();
  }
  return "";
}

TEST(RayList, ABadCellIsNamedByItsColumnAndQuoted) {
  EXPECT_EQ(refusal("0,0,0,0,0,0,1\n0,0,5e12,0,0,0,1\n"),
            "r.csv:4: expected a position within 1e12 scene units in column 3 (y), got '5e12'");
  EXPECT_EQ(refusal("0,1,2,3,4,5,six\n"), "r.csv:3: expected a finite number in column 7 (dz), got 'six'");
  EXPECT_EQ(refusal("nan,0,0,0,0,0,1\n"), "r.csv:3: expected a finite number in column 1 (t), got 'nan'");
  EXPECT_EQ(refusal("0,0,0,0,0,0,1,\n"), "r.csv:3: expected 7 values (t,x,y,z,dx,dy,dz), got more");
  EXPECT_EQ(refusal("0,0,0,0,0,0\n"), "r.csv:3: expected 7 values (t,x,y,z,dx,dy,dz), got 6");
  EXPECT_EQ(refusal("0,0,0,0, 0 ,0.0,-0\n"),
            "r.csv:3: expected a non-zero direction (dx, dy, dz), got '0', '0.0', '-0'");
}

TEST(RayList, DirectionsAreNormalisedWhateverTheirSize) {
  const auto rays = load_ray_list_string(
      kHead + "0,0,0,0,1e308,1e308,1e308\n0,0,0,0,0,-4.9e-324,0\n0,0,0,0,1.7976931348623157e308,0,-1e308\n",
      "r.csv");
  ASSERT_EQ(rays.size(), 3u);
  const double s = 1.0 / std::sqrt(3.0);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(rays[0].direction[k], s, 1e-16);
  EXPECT_EQ(rays[1].direction, glm::dvec3(0, -1, 0));
  const double n = std::hypot(1.7976931348623157, 1.0);
  EXPECT_NEAR(rays[2].direction.x, 1.7976931348623157 / n, 4e-16);
  EXPECT_NEAR(rays[2].direction.z, -1.0 / n, 4e-16);
  for (const auto& r : rays)
    EXPECT_NEAR(std::sqrt(r.direction.x * r.direction.x + r.direction.y * r.direction.y +
                          r.direction.z * r.direction.z),
                1.0, 1e-15);
}

} // namespace
} // namespace relray::scene
