// EXR output through OpenImageIO: float32 round trip of every channel and attribute, the
// atomic write (no temporary left behind, an existing file untouched on failure).
#include "relray/io/exr.h"

#include <OpenImageIO/imageio.h>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

namespace relray::io {
namespace {

std::filesystem::path dir(const std::string& name) {
  const auto d = std::filesystem::path(RELRAY_TEST_TMP) / "io" / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

render::Image sample_image() {
  render::Image img;
  img.width = 5;
  img.height = 3;
  for (const char* n : {"R", "G", "B", "D", "Z"}) {
    render::Channel c{n, {}};
    for (int i = 0; i < 15; ++i)
      c.data.push_back(float(i) * 0.25f + float(c.name[0]));
    img.channels.push_back(c);
  }
  img.attributes.push_back(render::Attribute::str("relray:effects", "doppler"));
  img.attributes.push_back(render::Attribute::integer("relray:spp", 17));
  img.attributes.push_back(render::Attribute::real("relray:gamma", 2.294157338705618));
  img.attributes.push_back(
      render::Attribute::floats("chromaticities", {0.64f, 0.33f, 0.3f, 0.6f, 0.15f, 0.06f, 0.3127f, 0.329f}));
  return img;
}

TEST(Exr, RoundTripThroughOpenImageIO) {
  const auto d = dir("roundtrip");
  const render::Image img = sample_image();
  write_exr(img, d / "a.exr");
  // Read back with OIIO directly, not with our own reader.
  auto in = OIIO::ImageInput::open((d / "a.exr").string());
  ASSERT_TRUE(in);
  const OIIO::ImageSpec& spec = in->spec();
  EXPECT_EQ(spec.width, 5);
  EXPECT_EQ(spec.height, 3);
  EXPECT_EQ(spec.format, OIIO::TypeDesc::FLOAT);
  EXPECT_EQ(spec.get_string_attribute("relray:effects"), "doppler");
  EXPECT_EQ(spec.get_int_attribute("relray:spp"), 17);
  const OIIO::ParamValue* g = spec.find_attribute("relray:gamma");
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->type(), OIIO::TypeDesc::DOUBLE);
  EXPECT_EQ(g->get<double>(), 2.294157338705618);
  std::vector<float> px(size_t(spec.nchannels) * 15);
  ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data()));
  for (int c = 0; c < spec.nchannels; ++c) {
    const render::Channel* src = img.find(spec.channelnames[size_t(c)]);
    ASSERT_NE(src, nullptr) << spec.channelnames[size_t(c)];
    for (size_t p = 0; p < 15; ++p)
      EXPECT_EQ(px[p * size_t(spec.nchannels) + size_t(c)], src->data[p]);
  }
  // Our reader agrees.
  const render::Image back = read_exr(d / "a.exr");
  EXPECT_EQ(back.find("Z")->data, img.find("Z")->data);
}

TEST(Exr, WriteLeavesNoTemporaryAndReplacesAtomically) {
  const auto d = dir("atomic");
  write_exr(sample_image(), d / "a.exr");
  write_exr(sample_image(), d / "a.exr"); // overwrite
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(d)) {
    ++files;
    EXPECT_EQ(e.path().filename(), "a.exr");
  }
  EXPECT_EQ(files, 1u);
}

TEST(Exr, FailureKeepsTheOldFileAndNamesThePath) {
  const auto d = dir("fail");
  write_exr(sample_image(), d / "a.exr");
  const auto before = std::filesystem::file_size(d / "a.exr");
  render::Image bad = sample_image();
  bad.channels.clear();
  try {
    write_exr(bad, d / "a.exr");
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("a.exr"), std::string::npos);
  }
  EXPECT_EQ(std::filesystem::file_size(d / "a.exr"), before);
  std::ofstream(d / "file") << "x";
  EXPECT_THROW(write_exr(sample_image(), d / "file" / "b.exr"), IoError);
  EXPECT_THROW(check_writable(d / "file" / "b.exr"), IoError);
  EXPECT_NO_THROW(check_writable(d / "sub" / "c.exr"));
  // Checking creates nothing: a render that fails afterwards leaves no trace.
  EXPECT_FALSE(std::filesystem::exists(d / "sub"));
  write_exr(sample_image(), d / "sub" / "deeper" / "c.exr"); // folders made on write
  EXPECT_TRUE(std::filesystem::exists(d / "sub" / "deeper" / "c.exr"));
}

} // namespace
} // namespace relray::io
