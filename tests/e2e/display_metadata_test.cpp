// What each display format keeps of relray's metadata (docs/display.md), read back with
// OpenImageIO's Python binding as a user's script would: PNG keeps every relray:* attribute
// as a text chunk (the EV as text), TIFF and JPEG keep them as `name=value` lines of their
// image description.
#include "e2e_util.h"

#include <gtest/gtest.h>

namespace relray::e2e {
namespace {

const std::string kScene = std::string(RELRAY_SOURCE_DIR) + "/scenes/default.json";

// "name=value" lines of every attribute OpenImageIO's Python binding reads from `image`.
RunResult attributes_of(const std::filesystem::path& image) {
  return run_command("/usr/bin/python3 -c 'import sys, OpenImageIO as oiio\n"
                     "i = oiio.ImageInput.open(sys.argv[1])\n"
                     "for a in i.spec().extra_attribs: print(\"%s=%r\" % (a.name, a.value))' " +
                     image.string());
}

TEST(DisplayMetadata, EveryFormatKeepsTheRelrayAttributes) {
  if (run_command("/usr/bin/python3 -c 'import OpenImageIO'").exit_code != 0)
    GTEST_SKIP() << "no OpenImageIO Python binding for /usr/bin/python3";
  const auto dir = test_dir("display_metadata");
  for (const std::string ext : {"png", "tif", "jpg"}) {
    const auto image = dir / ("d." + ext);
    const RunResult r =
        run_relray("render " + kScene + " -q --spp 1 --set 'camera.resolution=[16,9]' --exposure -3.25 -o " +
                   (dir / ("d_" + ext + ".exr")).string() + " --display " + image.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const RunResult a = attributes_of(image);
    ASSERT_EQ(a.exit_code, 0) << a.output;
    // The EXR's own values, which the display image copies.
    const Exr exr = read_exr(dir / ("d_" + ext + ".exr"));
    const std::string version = exr.spec.get_string_attribute("relray:version");
    const std::string sha = exr.spec.get_string_attribute("relray:scene_sha256");
    const std::string scene_file = exr.spec.get_string_attribute("relray:scene_file");
    ASSERT_FALSE(version.empty());
    ASSERT_FALSE(scene_file.empty());
    ASSERT_EQ(sha.size(), 64u);
    if (ext == "png") {
      // Text chunks under their own names; the EV as text.
      for (const std::string& want : std::vector<std::string>{
               "relray:display_view='standard'", "relray:display_exposure_ev='-3.25'",
               "relray:version='" + version + "'", "relray:scene_file='" + scene_file + "'",
               "relray:scene_sha256='" + sha + "'"})
        EXPECT_NE(a.output.find(want + "\n"), std::string::npos) << want << " in\n" << a.output;
    } else {
      // The image description, one attribute a line in the PNG's order (Python's repr
      // shows the line breaks as \n).
      const std::string want =
          "ImageDescription='relray:display_view=standard\\nrelray:display_exposure_ev=-3.25"
          "\\nrelray:version=" +
          version + "\\nrelray:scene_file=" + scene_file + "\\nrelray:scene_sha256=" + sha + "\\n'";
      EXPECT_NE(a.output.find(want), std::string::npos) << ext << ": " << want << " in\n" << a.output;
    }
  }
}

} // namespace
} // namespace relray::e2e
