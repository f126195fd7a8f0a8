// read_exr on tiled files written here with OpenEXR's own TiledOutputFile (not relray's
// writer, which writes scanlines): tiles of 1x1 pixel and of 16 bytes, tiles that do not
// divide the image, a data window off the origin and a MIPMAP file (its full-resolution
// level) read back bit for bit; a tile stored short is refused (exr_layout.h, issue 24).
#include "relray/io/exr.h"

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfTileDescription.h>
#include <OpenEXR/ImfTiledOutputFile.h>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <random>

namespace relray::io {
namespace {

std::filesystem::path file(const std::string& name) {
  const auto d = std::filesystem::path(RELRAY_TEST_TMP) / "io" / "tiled";
  std::filesystem::create_directories(d);
  return d / name;
}

struct Tiled {
  int w = 0, h = 0, x0 = 0, y0 = 0, tile_w = 1, tile_h = 1;
  Imf::PixelType type = Imf::FLOAT;
  Imf::LevelMode levels = Imf::ONE_LEVEL;
  Imf::Compression compression = Imf::NO_COMPRESSION;
};

// Writes channels R, G (and values v[c][i], row-major over the data window) as `t` says.
void write_tiled(const std::filesystem::path& p, const Tiled& t, const std::vector<std::vector<float>>& v) {
  Imf::Header header(Imath::Box2i({t.x0, t.y0}, {t.x0 + t.w - 1, t.y0 + t.h - 1}),
                     Imath::Box2i({t.x0, t.y0}, {t.x0 + t.w - 1, t.y0 + t.h - 1}));
  header.setTileDescription(Imf::TileDescription(unsigned(t.tile_w), unsigned(t.tile_h), t.levels));
  header.compression() = t.compression;
  const char* names[] = {"G", "R"};
  std::vector<std::vector<half>> halves(v.size());
  Imf::FrameBuffer fb;
  const std::ptrdiff_t origin = std::ptrdiff_t(t.x0) + std::ptrdiff_t(t.y0) * t.w;
  for (size_t c = 0; c < v.size(); ++c) {
    header.channels().insert(names[c], Imf::Channel(t.type));
    const size_t es = t.type == Imf::HALF ? sizeof(half) : sizeof(float);
    char* base = nullptr;
    if (t.type == Imf::HALF) {
      for (float f : v[c])
        halves[c].push_back(half(f));
      base = reinterpret_cast<char*>(halves[c].data());
    } else {
      base = const_cast<char*>(reinterpret_cast<const char*>(v[c].data()));
    }
    fb.insert(names[c], Imf::Slice(t.type, base - origin * std::ptrdiff_t(es), es, es * size_t(t.w)));
  }
  Imf::TiledOutputFile out(p.c_str(), header);
  out.setFrameBuffer(fb);
  // Every level from the same full-resolution buffer is wrong for levels > 0, but only
  // level 0 is read: the others need only be there.
  for (int l = 0; l < out.numLevels(); ++l)
    out.writeTiles(0, out.numXTiles(l) - 1, 0, out.numYTiles(l) - 1, l);
}

TEST(ExrTiledRead, TinyAndOddTilesReadBitForBit) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1e4f, 1e4f);
  const Tiled cases[] = {
      {7, 5, 0, 0, 1, 1, Imf::FLOAT, Imf::ONE_LEVEL, Imf::NO_COMPRESSION}, // 8-byte tiles (R, G floats)
      {7, 5, 0, 0, 2, 1, Imf::FLOAT, Imf::ONE_LEVEL, Imf::NO_COMPRESSION}, // 16-byte tiles
      {9, 6, 0, 0, 2, 2, Imf::HALF, Imf::ONE_LEVEL, Imf::NO_COMPRESSION},  // 16-byte tiles of halves
      {13, 11, 3, -4, 4, 3, Imf::FLOAT, Imf::ONE_LEVEL, Imf::ZIP_COMPRESSION},
      {16, 9, 0, 0, 1, 1, Imf::FLOAT, Imf::ONE_LEVEL, Imf::RLE_COMPRESSION},
      {16, 12, 0, 0, 4, 4, Imf::FLOAT, Imf::MIPMAP_LEVELS, Imf::PIZ_COMPRESSION},
  };
  int k = 0;
  for (const Tiled& t : cases) {
    SCOPED_TRACE(k);
    std::vector<std::vector<float>> v(2);
    for (auto& c : v)
      for (int i = 0; i < t.w * t.h; ++i)
        c.push_back(t.type == Imf::HALF ? float(half(u(rng))) : u(rng));
    const auto p = file("t" + std::to_string(k++) + ".exr");
    write_tiled(p, t, v);
    const render::Image img = read_exr(p);
    ASSERT_EQ(img.width, t.w);
    ASSERT_EQ(img.height, t.h);
    ASSERT_EQ(img.channels.size(), 2u);
    for (size_t c = 0; c < 2; ++c) {
      EXPECT_EQ(img.channels[c].name, c == 0 ? "G" : "R");
      ASSERT_EQ(img.channels[c].data, v[c]);
    }
  }
}

TEST(ExrTiledRead, AShortTileIsRefusedNotFilledFromTheBuffer) {
  const Tiled t{4, 4, 0, 0, 2, 1, Imf::FLOAT, Imf::ONE_LEVEL, Imf::NO_COMPRESSION};
  const auto p = file("short.exr");
  write_tiled(p, t, {std::vector<float>(16, 1.0f), std::vector<float>(16, 2.0f)});
  std::string b;
  {
    std::ifstream f(p, std::ios::binary);
    b.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  // The last tile's header (x, y, level x, level y, size) is the last 20 + 16 bytes.
  const size_t last = b.size() - 16 - 4;
  std::int32_t size = 0;
  std::memcpy(&size, &b[last], 4);
  ASSERT_EQ(size, 16);
  size = 12;
  std::memcpy(&b[last], &size, 4);
  std::ofstream(p, std::ios::binary) << b;
  try {
    (void)read_exr(p);
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()), p.string() +
                                         ": cannot read: its uncompressed tile (1, 3) of 2x1 pixels holds "
                                         "12 bytes where its pixels take 16");
  }
  std::filesystem::remove(p); // broken on purpose: not for the output scan
}

} // namespace
} // namespace relray::io
