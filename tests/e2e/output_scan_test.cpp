// Issue 13, "How it is checked": every EXR and PNG (and TIFF, JPEG) the test suite writes
// holds no NaN or infinite value. ctest runs this after all other tests (it is the
// cleanup of the fixture they all require, tests/CMakeLists.txt), with
// RELRAY_SCAN_OUTPUTS=1; run on its own, without that variable, it is skipped.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <gtest/gtest.h>
#include <vector>

namespace {

// Every regular file under `root`. A folder that vanishes while the walk is in it (one a
// test's leftover child process removes) is skipped, and the walk goes on with the rest:
// the recursive iterator would end at the first such folder.
std::vector<std::filesystem::path> files_under(const std::filesystem::path& root) {
  std::vector<std::filesystem::path> files, dirs = {root};
  while (!dirs.empty()) {
    const std::filesystem::path d = dirs.back();
    dirs.pop_back();
    std::error_code ec;
    for (std::filesystem::directory_iterator it(d, ec), end; !ec && it != end; it.increment(ec)) {
      std::error_code fe;
      if (it->is_directory(fe) && !it->is_symlink(fe))
        dirs.push_back(it->path());
      else if (it->is_regular_file(fe))
        files.push_back(it->path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(OutputScan, EveryImageTheSuiteWroteIsFinite) {
  if (!std::getenv("RELRAY_SCAN_OUTPUTS")) GTEST_SKIP() << "run by ctest after the other tests";
  const std::filesystem::path root = RELRAY_TEST_TMP;
  if (!std::filesystem::exists(root)) GTEST_SKIP() << "no test output yet";
  size_t files = 0, values = 0;
  for (const std::filesystem::path& path : files_under(root)) {
    const std::filesystem::directory_entry e(path);
    std::string ext = e.path().extension().string();
    for (char& c : ext)
      c = char(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".exr" && ext != ".png" && ext != ".tif" && ext != ".tiff" && ext != ".jpg" && ext != ".jpeg")
      continue;
    auto in = OIIO::ImageInput::open(e.path().string());
    // Files that tests wrote on purpose as garbage (not images) are not the renderer's.
    if (!in) continue;
    const OIIO::ImageSpec spec = in->spec();
    std::vector<float> px(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
    ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data())) << e.path();
    // Z's +inf where nothing is hit is the one non-finite value relray writes (docs/outputs.md).
    for (size_t i = 0; i < px.size(); ++i)
      ASSERT_TRUE(std::isfinite(px[i]) ||
                  (spec.channelnames[i % size_t(spec.nchannels)] == "Z" && px[i] == INFINITY))
          << e.path() << ": value " << i << " (channel " << spec.channelnames[i % size_t(spec.nchannels)]
          << ") is " << px[i];
    ++files;
    values += px.size();
  }
  std::printf("scanned %zu images, %zu values: all finite\n", files, values);
}

} // namespace
