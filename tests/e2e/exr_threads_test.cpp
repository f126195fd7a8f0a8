// The EXR write of a render on OpenEXR's thread pool (docs/outputs.md, "Compression and
// half floats"): the default scene at 640x360, 1 spp (23 ZIP line blocks of six channels),
// with zip and zips at relray's zip level, written on 1 and 2 threads, gives the same file
// bytes.
#include "e2e_util.h"

#include <gtest/gtest.h>

namespace relray::e2e {
namespace {

TEST(ExrThreads, ARenderWrittenOnOneAndTwoThreadsIsTheSameBytes) {
  const auto dir = test_dir("exr_threads");
  for (const char* compression : {"zip", "zips"}) {
    std::string bytes[2];
    for (int t = 1; t <= 2; ++t) {
      const auto out = dir / (std::string(compression) + std::to_string(t) + ".exr");
      const RunResult r = run_relray("render " + std::string(RELRAY_SOURCE_DIR) +
                                     "/scenes/default.json --spp 1 --reproducible -q --compression " +
                                     compression + " --threads " + std::to_string(t) + " -o " + out.string());
      ASSERT_EQ(r.exit_code, 0) << r.output;
      bytes[t - 1] = read_bytes(out);
    }
    EXPECT_GT(bytes[0].size(), 1000000u) << compression;
    EXPECT_TRUE(bytes[0] == bytes[1]) << compression << ": the files differ between 1 and 2 threads";
  }
}

} // namespace
} // namespace relray::e2e
