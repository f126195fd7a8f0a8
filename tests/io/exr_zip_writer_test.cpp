// relray's ZIP/ZIPS block writer (src/io/exr_zip_writer.h): with zlib as its encoder it
// writes the file Imf::OutputFile writes, byte for byte (so the layout, the header bytes,
// the reorder and predictor, the offset table and the raw-block rule are OpenEXR's own);
// with libdeflate (relray's default) OpenEXR's reader gives every value back bit for bit.
#include "../../src/io/exr_zip_writer.h"
#include "relray/io/exr.h"
#include "relray/render/film.h"
#include "relray/util/atomic_file.h"
#include "support/test_files.h"

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <iterator>

namespace relray::io {
namespace {

std::filesystem::path dir(const std::string& name) { return test::fresh_dir("io", name); }

// Planar channels of a w x h image: smooth, noisy (incompressible: blocks stored raw when
// the whole block is noise), constant, depth with +inf (the one non-finite value relray writes,
// docs/outputs.md), and HALF.
struct Planes {
  int w, h;
  std::vector<std::vector<float>> f;
  std::vector<half> hv;
  Imf::Header header;
  Imf::FrameBuffer fb;
  Planes(int w_, int h_, Imf::Compression c, int level, bool noise_only) : w(w_), h(h_), header(w_, h_) {
    header.compression() = c;
    header.zipCompressionLevel() = level;
    // A long attribute name sets the version field's long-names flag.
    header.insert("relray:a_rather_long_attribute_name_over_31", Imf::StringAttribute("x"));
    addChromaticities(header, Imf::Chromaticities());
    std::uint32_t x = 12345;
    auto next = [&x]() {
      x = x * 1664525u + 1013904223u;
      return float(x >> 8) * 0x1.0p-24f;
    };
    const std::size_t n = std::size_t(w) * std::size_t(h);
    const char* names[] = {"R", "G", "B", "A", "Z", "doppler.D"};
    for (int c = 0; c < 6; ++c) {
      std::vector<float>& v = f.emplace_back(n);
      for (std::size_t i = 0; i < n; ++i) {
        const float s = float(i % std::size_t(w)) / float(w);
        v[i] = noise_only || c < 3 ? 1e3f * next()
               : c == 3            ? 1.0f
               : c == 4            ? (i % 7 == 0 ? INFINITY : 5.0f + s)
                                   : 1.5f + s;
      }
      header.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
      fb.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(v.data()), 4, 4 * std::size_t(w)));
    }
    hv.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      hv[i] = half(2.0f * next() - 1.0f);
    header.channels().insert("N.X", Imf::Channel(Imf::HALF));
    fb.insert("N.X", Imf::Slice(Imf::HALF, reinterpret_cast<char*>(hv.data()), 2, 2 * std::size_t(w)));
  }
};

void write_imf(const std::filesystem::path& p, const Planes& im) {
  Imf::OutputFile out(p.c_str(), im.header, 1);
  out.setFrameBuffer(im.fb);
  out.writePixels(im.h);
}

void write_ours(const std::filesystem::path& p, const Planes& im, int threads, util::DeflateEncoder e,
                std::size_t window = kZipWindowBytes) {
  util::write_file_atomically(
      p, [&](util::OutputFile& f) { write_zip_exr(f, im.header, im.fb, threads, e, window); });
}

TEST(ExrZipWriter, WithZlibTheBytesAreOpenExrsOwn) {
  const auto d = dir("zip_writer_bytes");
  for (Imf::Compression c : {Imf::ZIP_COMPRESSION, Imf::ZIPS_COMPRESSION})
    for (int level : {1, 4, 9})
      for (auto [w, h] : {std::pair{1, 1}, {7, 5}, {37, 33}, {64, 16}})
        for (bool noise : {false, true}) {
          const Planes im(w, h, c, level, noise);
          write_imf(d / "imf.exr", im);
          for (int threads : {1, 2}) {
            // Windows of one block (1 byte), of three blocks, and the whole image at once.
            for (std::size_t window : {std::size_t(1), 3 * 16 * std::size_t(w) * 26, kZipWindowBytes}) {
              write_ours(d / "ours.exr", im, threads, util::DeflateEncoder::Zlib, window);
              EXPECT_EQ(test::file_bytes(d / "imf.exr"), test::file_bytes(d / "ours.exr"))
                  << "compression " << int(c) << " level " << level << " " << w << "x" << h << " noise "
                  << noise << " threads " << threads << " window " << window;
            }
          }
        }
}

// Above the size the writer shares between threads (2 MiB), windows of one block, of
// three blocks and the whole image: still OpenEXR's bytes with zlib.
TEST(ExrZipWriter, ThreadedWindowsKeepOpenExrsBytes) {
  const auto d = dir("zip_writer_windows");
  for (Imf::Compression c : {Imf::ZIP_COMPRESSION, Imf::ZIPS_COMPRESSION})
    for (bool noise : {false, true}) {
      const Planes im(1024, 100, c, 1, noise);
      write_imf(d / "imf.exr", im);
      for (std::size_t window : {std::size_t(1), 3 * 16 * std::size_t(1024) * 26, kZipWindowBytes}) {
        write_ours(d / "ours.exr", im, 2, util::DeflateEncoder::Zlib, window);
        EXPECT_EQ(test::file_bytes(d / "imf.exr"), test::file_bytes(d / "ours.exr"))
            << "compression " << int(c) << " noise " << noise << " window " << window;
      }
    }
}

// Every value read back by OpenEXR equals the written one, bit for bit.
void expect_same_pixels(const std::filesystem::path& p, const Planes& im) {
  Imf::InputFile in(p.c_str());
  EXPECT_EQ(in.header().compression(), im.header.compression());
  const std::size_t n = std::size_t(im.w) * std::size_t(im.h);
  std::vector<std::vector<float>> got(im.f.size(), std::vector<float>(n));
  std::vector<half> gh(n);
  Imf::FrameBuffer fb;
  const char* names[] = {"R", "G", "B", "A", "Z", "doppler.D"};
  for (std::size_t c = 0; c < got.size(); ++c)
    fb.insert(names[c],
              Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(got[c].data()), 4, 4 * std::size_t(im.w)));
  fb.insert("N.X", Imf::Slice(Imf::HALF, reinterpret_cast<char*>(gh.data()), 2, 2 * std::size_t(im.w)));
  in.setFrameBuffer(fb);
  in.readPixels(0, im.h - 1);
  for (std::size_t c = 0; c < got.size(); ++c)
    EXPECT_EQ(std::memcmp(got[c].data(), im.f[c].data(), 4 * n), 0) << names[c];
  EXPECT_EQ(std::memcmp(gh.data(), im.hv.data(), 2 * n), 0);
}

// ISA-L (relray's default at level 1) and libdeflate: every value read back bit for bit by
// OpenEXR, the same bytes on 1 and 2 threads, and compressed about as well as zlib.
TEST(ExrZipWriter, IsalAndLibdeflateBlocksReadBackBitForBit) {
  const auto d = dir("zip_writer_libdeflate");
  for (util::DeflateEncoder e : {util::DeflateEncoder::Isal, util::DeflateEncoder::Libdeflate})
    for (Imf::Compression c : {Imf::ZIP_COMPRESSION, Imf::ZIPS_COMPRESSION})
      // 1024 x 100: 2.5 MiB, above the size the writer shares between threads.
      for (auto [w, h] : {std::pair{1, 1}, {37, 33}, {300, 40}, {1024, 100}})
        for (bool noise : {false, true}) {
          const Planes im(w, h, c, 1, noise);
          write_ours(d / "one.exr", im, 1, e);
          write_ours(d / "two.exr", im, 2, e);
          // (ISA-L's streams are not always the same from call to call: docs/outputs.md.)
          if (e == util::DeflateEncoder::Libdeflate) {
            EXPECT_EQ(test::file_bytes(d / "one.exr"), test::file_bytes(d / "two.exr"))
                << "thread count changed the bytes";
          }
          expect_same_pixels(d / "one.exr", im);
          expect_same_pixels(d / "two.exr", im);
          // Compressible data is compressed: below the Imf file's size at the same level plus
          // 2 % (libdeflate) or 8 % (ISA-L's faster level 1; measured up to 5.9 % here, 4-5 %
          // on 1080p renders). ISA-L's one-line ZIPS blocks are up to 41 % larger than zlib's
          // here (the read-back above still holds).
          if (e == util::DeflateEncoder::Isal && c == Imf::ZIPS_COMPRESSION) continue;
          write_imf(d / "imf.exr", im);
          const double slack = e == util::DeflateEncoder::Isal ? 1.08 : 1.02;
          EXPECT_LE(double(test::file_bytes(d / "one.exr").size()),
                    slack * double(test::file_bytes(d / "imf.exr").size()) + 64.0)
              << int(e) << " " << w << "x" << h;
        }
}

TEST(ExrZipWriter, RefusesWhatItDoesNotWrite) {
  const auto d = dir("zip_writer_refuses");
  Planes im(4, 4, Imf::PIZ_COMPRESSION, 1, false);
  // The atomic writer reports the writer's error with the file name (util::FileError).
  EXPECT_THROW(write_ours(d / "a.exr", im, 1, util::DeflateEncoder::Libdeflate), util::FileError);
  EXPECT_FALSE(std::filesystem::exists(d / "a.exr"));
  // A header without channels (Imf::Header::sanityCheck refuses it, and so would the writer).
  Imf::Header empty(4, 4);
  empty.compression() = Imf::ZIP_COMPRESSION;
  const Imf::FrameBuffer none;
  try {
    util::write_file_atomically(d / "b.exr", [&](util::OutputFile& f) {
      write_zip_exr(f, empty, none, 1, util::DeflateEncoder::Isal);
    });
    ADD_FAILURE() << "a header without channels was written";
  } catch (const util::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("channel"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(d / "b.exr"));
}

} // namespace
} // namespace relray::io
