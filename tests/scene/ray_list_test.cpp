// The relray-rays/1 reader (scene/formats/ray_list_file.h): a bad cell is quoted as itself with
// its line and column (number and name); a direction is normalised whatever its size
// (its norm may overflow or underflow double), and a zero one quotes its cells (issue 24).
#include "relray/scene/formats/ray_list_file.h"

#include <cmath>
#include <fstream>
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

// The streaming reader gives the rays of load_ray_list_string whatever the batch size,
// from a file read in several pieces (longer than its 1 MiB reads), and the same messages.
TEST(RayList, TheStreamingReaderGivesTheSameRaysInAnyBatches) {
  std::string rows = "# a comment\n\n";
  for (int i = 0; i < 40000; ++i)
    rows += std::to_string(i) + ", 0.5, 1.25, -3, " + std::to_string(i % 7 + 1) + ",-2,0.125\r\n" +
            (i % 1000 == 0 ? "#\n  \n" : "");
  rows += "1,2,3,4,5,6,7"; // no line break at the end
  const std::string text = kHead + rows;
  ASSERT_GT(text.size(), 1u << 20); // more than one read
  const std::vector<ObserverRay> all = load_ray_list_string(text, "r.csv");
  ASSERT_EQ(all.size(), 40001u);
  EXPECT_EQ(all.back().line, std::int64_t(2 + 2 + 40000 + 2 * 40 + 1));
  const auto file = std::filesystem::temp_directory_path() / "relray_ray_list_stream_test.csv";
  std::ofstream(file, std::ios::binary) << text;
  for (std::size_t batch : {std::size_t(1), std::size_t(3), std::size_t(1000), std::size_t(1) << 20}) {
    RayListReader reader(file);
    RayListReader::Rows r;
    std::size_t k = 0;
    while (reader.next(r, batch)) {
      ASSERT_LE(r.size(), batch);
      for (std::size_t i = 0; i < r.size(); ++i, ++k) {
        const ObserverRay ray = reader.parse(r, i);
        ASSERT_LT(k, all.size());
        EXPECT_EQ(ray.line, all[k].line);
        EXPECT_EQ(ray.t, all[k].t);
        EXPECT_EQ(ray.position, all[k].position);
        EXPECT_EQ(ray.direction, all[k].direction);
      }
    }
    EXPECT_EQ(k, all.size());
    EXPECT_EQ(reader.bytes_read(), text.size());
  }
  std::filesystem::remove(file);
}

TEST(RayList, StreamingKeepsTheMessagesOfTheWholeFileReader) {
  const auto first_error = [](const std::string& text) {
    try {
      RayListReader reader(text, "r.csv");
      RayListReader::Rows r;
      while (reader.next(r, 2))
        for (std::size_t i = 0; i < r.size(); ++i)
          (void)reader.parse(r, i);
    } catch (const RayListError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  for (const std::string& text :
       {std::string(""), std::string("t,x,y,z,dx,dy,dz\n"), kHead.substr(0, kHead.find('\n') + 1),
        kHead.substr(0, kHead.find('\n') + 1) + "t,x,y\n", kHead, kHead + "\n# only a comment\n",
        kHead + "0,0,0,0,0,0,1\n0,0,0,0,0,0,1\n0,0,0,0,0,0,1\n0,0,0,0,0,0\n",
        kHead + "0,0,0,0,0,0,1\n0,0,0,0,0,0,1,\n", kHead + "0,0,0,0,0,0,1\n0,0,0,0,0,0,0\n"}) {
    std::string whole;
    try {
      (void)load_ray_list_string(text, "r.csv");
    } catch (const RayListError& e) {
      whole = e.what();
    }
    EXPECT_FALSE(whole.empty()) << text;
    EXPECT_EQ(first_error(text), whole);
  }
  EXPECT_EQ(refusal(""), "r.csv:2: expected at least one ray, got none");
  // A file's line longer than 1 MiB (in a string, the whole text is in memory already).
  const auto file = std::filesystem::temp_directory_path() / "relray_ray_list_long_line.csv";
  std::ofstream(file, std::ios::binary) << kHead << std::string(1 << 20, ' ') << "x\n";
  try {
    RayListReader reader(file);
    RayListReader::Rows r;
    (void)reader.next(r, 2);
    ADD_FAILURE() << "a line longer than 1 MiB was read";
  } catch (const RayListError& e) {
    EXPECT_EQ(std::string(e.what()),
              file.string() + ":3: expected a line of at most 1 MiB, got a longer one");
  }
  std::filesystem::remove(file);
}

} // namespace
} // namespace relray::scene
