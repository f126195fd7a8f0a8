// output.compression and output.half_aovs in the EXR writer (docs/outputs.md, "Compression"):
// every lossless method gives the pixels back bit for bit (read with the OpenEXR library),
// the header names the method, the lossy ones are refused for anything but colour and
// coverage, HALF is used only for channels marked half_ok, and the id range check.
#include "relray/io/exr.h"
#include "relray/render/film.h"
#include "support/test_files.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <gtest/gtest.h>

namespace relray::io {
namespace {

std::filesystem::path dir(const std::string& name) { return test::fresh_dir("io", name); }

// Noisy colour, a depth with +inf misses, an id, and a unit-vector channel.
render::Image image(int w, int h) {
  render::Image img;
  img.width = w;
  img.height = h;
  std::uint32_t x = 777;
  auto next = [&x]() {
    x = x * 1664525u + 1013904223u;
    return float(x >> 8) * 0x1.0p-24f;
  };
  for (const char* n : {"R", "G", "B", "A", "Z", "object_id", "N.X"}) {
    render::Channel c{n, {}};
    c.integer = std::string(n) == "object_id";
    c.half_ok = std::string(n) == "N.X";
    for (int i = 0; i < w * h; ++i) {
      const float v = next();
      c.data.push_back(c.integer ? std::floor(v * 5.0f) : c.name == "Z" && v < 0.3f ? INFINITY : 1000.0f * v);
      if (c.half_ok) c.data.back() = 2.0f * v - 1.0f;
    }
    img.channels.push_back(c);
  }
  return img;
}

// Every channel as OpenEXR's reader gives it, as float, and the file's header.
std::vector<std::vector<float>> pixels(const std::filesystem::path& p, Imf::Header* header) {
  Imf::InputFile in(p.c_str());
  *header = in.header();
  const Imath::Box2i dw = in.header().dataWindow();
  const int w = dw.max.x + 1, h = dw.max.y + 1;
  std::vector<std::vector<float>> out;
  Imf::FrameBuffer fb;
  for (auto it = in.header().channels().begin(); it != in.header().channels().end(); ++it) {
    std::vector<float>& v = out.emplace_back(size_t(w) * size_t(h));
    fb.insert(it.name(), Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(v.data()), sizeof(float),
                                    sizeof(float) * size_t(w)));
  }
  in.setFrameBuffer(fb);
  in.readPixels(0, h - 1);
  return out;
}

TEST(ExrCompression, LosslessMethodsGiveThePixelsBackBitForBit) {
  const auto d = dir("compression");
  const render::Image img = image(67, 41);
  const std::pair<scene::ExrCompression, Imf::Compression> methods[] = {
      {scene::ExrCompression::None, Imf::NO_COMPRESSION},
      {scene::ExrCompression::Rle, Imf::RLE_COMPRESSION},
      {scene::ExrCompression::Zips, Imf::ZIPS_COMPRESSION},
      {scene::ExrCompression::Zip, Imf::ZIP_COMPRESSION},
      {scene::ExrCompression::Piz, Imf::PIZ_COMPRESSION}};
  for (const auto& [c, imf] : methods) {
    const auto file = d / (std::string(scene::to_string(c)) + ".exr");
    write_exr(img, file, WriteOptions{c, false, 2});
    Imf::Header h;
    const auto px = pixels(file, &h);
    EXPECT_EQ(h.compression(), imf) << scene::to_string(c);
    // Imf lists channels by name: A, B, G, N.X, R, Z, object_id.
    for (const char* n : {"A", "B", "G", "N.X", "R", "Z", "object_id"}) {
      size_t k = 0;
      for (auto it = h.channels().begin(); it != h.channels().end() && std::string(it.name()) != n; ++it)
        ++k;
      ASSERT_LT(k, px.size()) << n;
      EXPECT_EQ(h.channels().findChannel(n)->type, Imf::FLOAT) << n;
      const std::vector<float>& want = img.find(n)->data;
      ASSERT_EQ(px[k].size(), want.size());
      for (size_t p = 0; p < want.size(); ++p)
        ASSERT_EQ(std::memcmp(&px[k][p], &want[p], sizeof(float)), 0)
            << scene::to_string(c) << " " << n << " " << p;
    }
  }
}

TEST(ExrCompression, LossyMethodsAreRefusedForAnythingButColour) {
  const auto d = dir("lossy");
  const render::Image img = image(16, 16);
  for (scene::ExrCompression c : {scene::ExrCompression::Dwaa, scene::ExrCompression::Dwab}) {
    try {
      write_exr(img, d / "a.exr", WriteOptions{c, false, 1});
      FAIL() << "expected a refusal";
    } catch (const IoError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("is lossy"), std::string::npos) << m;
      EXPECT_NE(m.find("channel Z"), std::string::npos) << m;
    }
    EXPECT_TRUE(std::filesystem::is_empty(d));
    // Colour and coverage only: written, and close to the input (lossy).
    render::Image rgba = img;
    rgba.channels.resize(4);
    write_exr(rgba, d / "rgba.exr", WriteOptions{c, false, 1});
    Imf::Header h;
    const auto px = pixels(d / "rgba.exr", &h);
    EXPECT_EQ(h.compression(),
              c == scene::ExrCompression::Dwaa ? Imf::DWAA_COMPRESSION : Imf::DWAB_COMPRESSION);
    EXPECT_EQ(px[0], rgba.find("A")->data); // A: lossless in DWA (RLE)
    std::filesystem::remove(d / "rgba.exr");
  }
}

TEST(ExrCompression, HalfOnlyForChannelsMarkedHalfOk) {
  const auto d = dir("half");
  const render::Image img = image(16, 8);
  write_exr(img, d / "a.exr", WriteOptions{scene::ExrCompression::Zip, true, 1});
  Imf::Header h;
  const auto px = pixels(d / "a.exr", &h);
  for (auto it = h.channels().begin(); it != h.channels().end(); ++it)
    EXPECT_EQ(it.channel().type, std::string(it.name()) == "N.X" ? Imf::HALF : Imf::FLOAT) << it.name();
  // N.X (the 4th by name) within half's precision, 2^-11 relative.
  const std::vector<float>& n = img.find("N.X")->data;
  for (size_t p = 0; p < n.size(); ++p)
    EXPECT_NEAR(px[3][p], n[p], 1e-3) << p;
}

TEST(ExrCompression, IdsBeyondTwoToThe24AreRefusedBeforeRendering) {
  EXPECT_NO_THROW(render::check_id_count(scene::Aov::ObjectId, render::kMaxExactId));
  try {
    render::check_id_count(scene::Aov::MaterialId, render::kMaxExactId + 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("material_id: the scene has 16777217 materials"), std::string::npos) << m;
    EXPECT_NE(m.find("2^24"), std::string::npos) << m;
  }
}

} // namespace
} // namespace relray::io
