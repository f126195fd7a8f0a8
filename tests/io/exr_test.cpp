// EXR output through OpenEXR: every channel and typed attribute read back with the
// OpenEXR library itself (not our reader), ids as FLOAT channels, the atomic write (no
// temporary left behind, an existing file untouched on failure), and our reader.
#include "relray/io/exr.h"
#include "support/test_files.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfChromaticitiesAttribute.h>
#include <OpenEXR/ImfDoubleAttribute.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfMatrixAttribute.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfVecAttribute.h>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

namespace relray::io {
namespace {

std::filesystem::path dir(const std::string& name) { return test::fresh_dir("io", name); }

const std::vector<double> kMatrix = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16.5};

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
  render::Channel id{"object_id", {}, true};
  for (int i = 0; i < 15; ++i)
    id.data.push_back(float(i % 4)); // 0 = no hit, k + 1 = object k
  id.data[7] = 16777216.0f;          // 2^24: the largest id a float32 channel holds exactly
  img.channels.push_back(id);
  img.attributes.push_back(render::Attribute::str("relray:effects", "doppler"));
  img.attributes.push_back(render::Attribute::integer("relray:spp", 17));
  img.attributes.push_back(render::Attribute::real("relray:gamma", 2.294157338705618));
  img.attributes.push_back(render::Attribute::float32("whiteLuminance", 1.0f));
  img.attributes.push_back(render::Attribute::v3d("relray:beta", 0.1, -0.2, 0.30000000000000004));
  img.attributes.push_back(render::Attribute::m44d("relray:boost", kMatrix));
  img.attributes.push_back(
      render::Attribute::floats("chromaticities", {0.64f, 0.33f, 0.3f, 0.6f, 0.15f, 0.06f, 0.3127f, 0.329f}));
  return img;
}

TEST(Exr, ChannelsAndTypedAttributesReadBackWithOpenExr) {
  const auto d = dir("roundtrip");
  const render::Image img = sample_image();
  write_exr(img, d / "a.exr");
  Imf::InputFile in((d / "a.exr").c_str());
  const Imf::Header& h = in.header();
  EXPECT_EQ(h.dataWindow().max.x, 4);
  EXPECT_EQ(h.dataWindow().max.y, 2);
  EXPECT_EQ(h.compression(), Imf::ZIP_COMPRESSION);
  for (const render::Channel& c : img.channels) {
    const Imf::Channel* ch = h.channels().findChannel(c.name);
    ASSERT_NE(ch, nullptr) << c.name;
    EXPECT_EQ(ch->type, Imf::FLOAT) << c.name; // ids too: FLOAT, read as numbers by every tool
  }
  EXPECT_EQ(h.typedAttribute<Imf::StringAttribute>("relray:effects").value(), "doppler");
  EXPECT_EQ(h.typedAttribute<Imf::IntAttribute>("relray:spp").value(), 17);
  EXPECT_EQ(h.typedAttribute<Imf::DoubleAttribute>("relray:gamma").value(), 2.294157338705618);
  EXPECT_EQ(h.typedAttribute<Imf::FloatAttribute>("whiteLuminance").value(), 1.0f);
  const Imath::V3d beta = h.typedAttribute<Imf::V3dAttribute>("relray:beta").value();
  EXPECT_EQ(beta, Imath::V3d(0.1, -0.2, 0.30000000000000004));
  const Imath::M44d m = h.typedAttribute<Imf::M44dAttribute>("relray:boost").value();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      EXPECT_EQ(m[i][j], kMatrix[size_t(4 * i + j)]) << i << "," << j;
  // The standard chromaticities attribute, not a float vector.
  const Imf::Chromaticities c = h.typedAttribute<Imf::ChromaticitiesAttribute>("chromaticities").value();
  EXPECT_EQ(c.red, Imath::V2f(0.64f, 0.33f));
  EXPECT_EQ(c.white, Imath::V2f(0.3127f, 0.329f));

  // Pixels, read by OpenEXR into our own buffers.
  std::vector<float> z(15);
  std::vector<float> ids(15);
  Imf::FrameBuffer fb;
  fb.insert("Z", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(z.data()), sizeof(float), 5 * sizeof(float)));
  fb.insert("object_id",
            Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(ids.data()), sizeof(float), 5 * sizeof(float)));
  in.setFrameBuffer(fb);
  in.readPixels(0, 2);
  EXPECT_EQ(z, img.find("Z")->data);
  for (size_t p = 0; p < 15; ++p)
    EXPECT_EQ(ids[p], img.find("object_id")->data[p]) << p;
  EXPECT_EQ(ids[7], 16777216.0f);

  // Our reader: every channel (the id one marked integer by its name) and attribute.
  const render::Image back = read_exr(d / "a.exr");
  EXPECT_EQ(back.width, 5);
  EXPECT_EQ(back.height, 3);
  ASSERT_EQ(back.channels.size(), img.channels.size());
  for (const render::Channel& c : img.channels) {
    const render::Channel* b = back.find(c.name);
    ASSERT_NE(b, nullptr) << c.name;
    EXPECT_EQ(b->data, c.data) << c.name;
    EXPECT_EQ(b->integer, c.integer) << c.name;
  }
  for (const render::Attribute& a : img.attributes) {
    const render::Attribute* b = back.attribute(a.name);
    ASSERT_NE(b, nullptr) << a.name;
    EXPECT_EQ(b->type, a.type) << a.name;
    EXPECT_EQ(b->s, a.s) << a.name;
    EXPECT_EQ(b->i, a.i) << a.name;
    EXPECT_EQ(b->d, a.d) << a.name;
    EXPECT_EQ(b->v, a.v) << a.name;
    EXPECT_EQ(b->dv, a.dv) << a.name;
  }
}

TEST(Exr, AnIdChannelThatFloatCannotHoldExactlyIsRefusedAndNothingIsWritten) {
  const auto d = dir("badid");
  for (const float bad : {-1.0f, 2.5f, 16777218.0f, 5e9f}) {
    render::Image img = sample_image();
    img.channels.back().data[3] = bad;
    try {
      write_exr(img, d / "a.exr");
      FAIL() << "expected IoError for " << bad;
    } catch (const IoError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("a.exr"), std::string::npos) << m;
      EXPECT_NE(m.find("object_id"), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
    EXPECT_TRUE(std::filesystem::is_empty(d));
  }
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

TEST(Exr, ReadingANonExrFileIsOneLineNamingIt) {
  const auto d = dir("notexr");
  std::ofstream(d / "x.exr") << "not an image";
  try {
    read_exr(d / "x.exr");
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind((d / "x.exr").string() + ": cannot read", 0), 0u) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  EXPECT_THROW(read_exr(d / "missing.exr"), IoError);
}

} // namespace
} // namespace relray::io

namespace relray::io {
namespace {

// Compression on OpenEXR's threads: the same bytes as on one, for an image of many line
// blocks (ZIP packs 16 lines per block) with noisy values that do not compress trivially.
TEST(Exr, ThreadedCompressionWritesTheSameBytes) {
  render::Image img;
  img.width = 301;
  img.height = 257;
  std::uint32_t x = 12345;
  for (const char* n : {"R", "G", "B", "A"}) {
    render::Channel c{n, {}};
    for (int i = 0; i < img.width * img.height; ++i) {
      x = x * 1664525u + 1013904223u;
      c.data.push_back(float(x >> 8) * 0x1.0p-24f);
    }
    img.channels.push_back(c);
  }
  const auto d = dir("threads");
  write_exr(img, d / "one.exr", 1);
  write_exr(img, d / "two.exr", 2);
  write_exr(img, d / "eight.exr", 8);
  const std::string one = test::file_bytes(d / "one.exr");
  EXPECT_GT(one.size(), 100000u);
  EXPECT_EQ(one, test::file_bytes(d / "two.exr"));
  EXPECT_EQ(one, test::file_bytes(d / "eight.exr"));
}

} // namespace
} // namespace relray::io
