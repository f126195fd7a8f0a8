// Issue 24 item 8 through the real CLI: tiled EXRs (written by oiiotool at run time) with
// tiles down to 1x1 pixel and 16 bytes read as their scanline original and as OpenImageIO
// reads them, in `relray diff` and `relray display`; a short chunk, a compressed chunk that
// decompresses short and a header claiming millions of tiles in a few KB are refused in
// one line before they are read (OpenEXR 3.1's reader filled such a tile with whatever
// its buffer held: Y = 1.7e34), and so is a header attribute longer than the file.
#include "e2e_util.h"

#include <chrono>
#include <cstring>
#include <gtest/gtest.h>
#include <zlib.h>

namespace relray::e2e {
namespace {

void oiiotool(const std::string& args) {
  const RunResult r = run_command("oiiotool " + args);
  ASSERT_EQ(r.exit_code, 0) << args << ": " << r.output;
}

// The mean of every channel as `relray diff A B` prints it for B ("mean B", column 3).
std::map<std::string, double> diff_means_b(const std::string& output) {
  std::map<std::string, double> m;
  std::istringstream in(output);
  for (std::string line; std::getline(in, line);) {
    std::istringstream row(line);
    std::string name;
    double a = 0, b = 0;
    if (row >> name >> a >> b && (name == "R" || name == "G" || name == "B" || name == "A")) m[name] = b;
  }
  return m;
}

TEST(ExrTiles, TinyTilesReadAsTheScanlineFileAndAsOpenImageIoReadsThem) {
  const auto dir = test_dir("exr_tiles");
  const std::string ref = (dir / "ref.exr").string();
  oiiotool("--pattern fill:topleft=0.1,0.2,0.3,1:topright=0.9,0.5,0.1,1:bottomleft=0.3,0.8,0.6,1:"
           "bottomright=2,4,8,1 37x23 4 -d float -o " +
           ref);
  const RunResult rd = run_relray("display " + ref + " " + (dir / "ref.png").string() + " --exposure 0");
  ASSERT_EQ(rd.exit_code, 0) << rd.output;
  const Exr ref_png = read_exr(dir / "ref.png");
  const struct {
    const char* name;
    const char* options; // the tile is 16 bytes in the first three
  } kinds[] = {
      {"float_1x1_none", "--tile 1 1 --compression none"},
      {"float_1x1_zip", "--tile 1 1 --compression zip"},
      {"half_2x1_none", "-d half --tile 2 1 --compression none"},
      {"float_1x1_rle", "--tile 1 1 --compression rle"},
      {"float_3x5_piz", "--tile 3 5 --compression piz"},
      {"float_16x16_zips", "--tile 16 16 --compression zips"},
  };
  for (const auto& k : kinds) {
    SCOPED_TRACE(k.name);
    const auto tiled = dir / (std::string(k.name) + ".exr");
    oiiotool(ref + " " + k.options + " -o " + tiled.string());
    ASSERT_TRUE(read_exr(tiled).spec.tile_width > 0);
    const RunResult d = run_relray("diff " + ref + " " + tiled.string() + " --threshold 1e-3");
    EXPECT_EQ(d.exit_code, 0) << d.output;
    EXPECT_NE(d.output.find("within tolerance: 0 of"), std::string::npos) << d.output;
    // relray's reading against OpenImageIO's, channel by channel.
    const Exr o = read_exr(tiled);
    const std::map<std::string, double> means = diff_means_b(d.output);
    for (const char* c : {"R", "G", "B"}) {
      double sum = 0.0;
      for (float v : o.channels.at(c))
        sum += v;
      ASSERT_TRUE(means.count(c)) << d.output;
      EXPECT_NEAR(means.at(c), sum / double(o.channels.at(c).size()), 1e-5 * std::abs(means.at(c)) + 1e-6)
          << c;
    }
    const auto png = dir / (std::string(k.name) + ".png");
    const RunResult s = run_relray("display " + tiled.string() + " " + png.string() + " --exposure 0");
    ASSERT_EQ(s.exit_code, 0) << s.output;
    const Exr shown = read_exr(png);
    ASSERT_EQ(shown.width, ref_png.width);
    for (const char* c : {"R", "G", "B"})
      for (size_t i = 0; i < shown.channels.at(c).size(); ++i)
        // Half files round the float values; one 8-bit step at most.
        ASSERT_NEAR(shown.channels.at(c)[i], ref_png.channels.at(c)[i], 1.5 / 255.0) << c << " " << i;
  }
}

// The byte where a single-part file's offset table starts (after the header's attributes
// and its terminating null byte), and the table's first `n` offsets.
size_t table_start(const std::string& b) {
  size_t i = 8; // magic and version
  while (b.at(i) != '\0') {
    i = b.find('\0', i) + 1; // name
    i = b.find('\0', i) + 1; // type
    std::int32_t size = 0;
    std::memcpy(&size, &b.at(i), 4);
    i += 4 + size_t(size);
  }
  return i + 1;
}

std::vector<std::uint64_t> offsets(const std::string& b, size_t n) {
  std::vector<std::uint64_t> o(n);
  std::memcpy(o.data(), &b.at(table_start(b)), 8 * n);
  return o;
}

// The file with chunk 0's data replaced by `payload` and the later offsets moved.
std::string replace_chunk0(const std::string& b, size_t chunks, size_t leader, const std::string& payload) {
  const size_t t = table_start(b);
  std::vector<std::uint64_t> off = offsets(b, chunks);
  const size_t o = size_t(off[0]);
  std::int32_t size = 0;
  std::memcpy(&size, &b.at(o + leader - 4), 4);
  std::string out = b.substr(0, o + leader - 4);
  const std::int32_t n = std::int32_t(payload.size());
  out.append(reinterpret_cast<const char*>(&n), 4);
  out += payload;
  out += b.substr(o + leader + size_t(size));
  const std::int64_t delta = std::int64_t(payload.size()) - size;
  for (size_t k = 0; k < chunks; ++k) {
    const std::uint64_t v = off[k] > off[0] ? std::uint64_t(std::int64_t(off[k]) + delta) : off[k];
    std::memcpy(&out[t + 8 * k], &v, 8);
  }
  return out;
}

void expect_refused(const std::filesystem::path& file, const std::string& message) {
  SCOPED_TRACE(file.string());
  const auto t0 = std::chrono::steady_clock::now();
  const RunResult d = run_relray("diff " + file.string() + " " + file.string());
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
  EXPECT_EQ(d.exit_code, 2) << d.output;
  EXPECT_EQ(std::count(d.output.begin(), d.output.end(), '\n'), 1) << d.output;
  EXPECT_NE(d.output.find("relray: error: " + file.string() + ": cannot read: " + message), std::string::npos)
      << d.output;
  const auto png = file.parent_path() / "refused.png";
  const RunResult s = run_relray("display " + file.string() + " " + png.string());
  EXPECT_EQ(s.exit_code, 1) << s.output;
  EXPECT_NE(s.output.find(message), std::string::npos) << s.output;
  EXPECT_FALSE(std::filesystem::exists(png));
}

TEST(ExrTiles, ShortOrOverclaimedChunksAreRefusedBeforeReading) {
  const auto dir = test_dir("exr_tiles_bad");
  const auto ref = dir / "ref.exr";
  oiiotool("--pattern fill:top=0.1,0.2,0.3,1:bottom=0.9,0.5,0.1,1 8x6 4 -d float -o " + ref.string());
  const auto t = dir / "t.exr"; // 48 tiles of 1x1 RGBA float: 16 bytes each
  oiiotool(ref.string() + " --tile 1 1 --compression none -o " + t.string());
  const std::string tiled = read_bytes(t);

  // A tile whose stored size is 8 of its 16 bytes (it was read, the rest from the buffer).
  {
    std::string b = tiled;
    const std::int32_t eight = 8;
    std::memcpy(&b[size_t(offsets(b, 48)[0]) + 16], &eight, 4);
    expect_refused(write_text(dir / "short_tile.exr", b),
                   "its uncompressed tile (0, 0) of 1x1 pixels holds 8 bytes where its pixels take 16");
  }
  // 8192 x 8192 pixels of 1x1 tiles claimed in 3 KB: 67M chunks, whose offset table alone
  // Imf would allocate (512 MiB) before reading a pixel.
  {
    std::string b = tiled;
    const std::string key = std::string("dataWindow\0box2i\0", 17);
    const size_t at = b.find(key) + key.size() + 4;
    const std::int32_t box[4] = {0, 0, 8191, 8191};
    std::memcpy(&b[at], box, 16);
    expect_refused(
        write_text(dir / "claim.exr", b),
        "its header claims 67108864 chunks (scanline blocks or tiles) of pixel data, which need at "
        "least 1.75 GiB of offsets and chunk headers, in a file of ");
  }
  // Compressed streams that decompress to fewer bytes than their pixels (ZIP: 100 zero
  // bytes for a block of 16 rows; RLE: 6 bytes for a row), in scanline files.
  const auto big = dir / "big.exr";
  oiiotool("--pattern checker:width=4:height=4 64x48 4 -d float -o " + big.string());
  {
    const auto z = dir / "zip.exr";
    oiiotool(big.string() + " --compression zip -o " + z.string());
    std::string zero(100, '\0'), packed(compressBound(100), '\0');
    uLongf n = uLongf(packed.size());
    ASSERT_EQ(
        compress(reinterpret_cast<Bytef*>(&packed[0]), &n, reinterpret_cast<const Bytef*>(zero.data()), 100),
        Z_OK);
    packed.resize(n);
    expect_refused(write_text(dir / "short_zip.exr", replace_chunk0(read_bytes(z), 3, 8, packed)),
                   "its block of scanlines from y = 0 does not decompress to its pixels");
  }
  {
    const auto r = dir / "rle.exr";
    oiiotool(big.string() + " --compression rle -o " + r.string());
    expect_refused(
        write_text(dir / "short_rle.exr", replace_chunk0(read_bytes(r), 48, 8, std::string("\x05\x00", 2))),
        "its block of scanlines from y = 0 does not decompress to its pixels");
  }
  // A string attribute claiming 1.9 GB in a 1 KB file (found by fuzz/exr_reader_fuzz.cpp):
  // the core library's lenient parse skipped it and Imf allocated it (4.6 s, 1.9 GB).
  {
    std::string b = read_bytes(ref);
    const std::string key = std::string("Software\0string\0", 16);
    const size_t at = b.find(key);
    ASSERT_NE(at, std::string::npos);
    const std::int32_t huge = 1953852527;
    std::memcpy(&b[at + key.size()], &huge, 4);
    expect_refused(write_text(dir / "huge_attribute.exr", b),
                   "not an OpenEXR file relray can read (OpenEXR: ");
    const RunResult u = run_command(std::string(kAsan ? "" : "ulimit -v 524288; ") + RELRAY_CLI + " diff " +
                                    (dir / "huge_attribute.exr").string() + " " + ref.string());
    EXPECT_EQ(u.exit_code, 2) << u.output;
    EXPECT_NE(u.output.find("Invalid size 1953852527"), std::string::npos) << u.output;
  }
  // Broken on purpose: not for the scan of the suite's images (output_scan_test.cpp).
  for (const char* f :
       {"short_tile.exr", "claim.exr", "short_zip.exr", "short_rle.exr", "huge_attribute.exr"})
    std::filesystem::remove(dir / f);
}

} // namespace
} // namespace relray::e2e
