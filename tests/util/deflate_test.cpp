// util::zlib_compress's three encoders (ISA-L, libdeflate, zlib): every stream is a zlib
// stream that zlib itself (the reader OpenEXR uses) inflates to the input, on data from
// empty to incompressible; libdeflate's the same bytes on every call and thread (ISA-L's
// are not always: docs/outputs.md, "Why not Intel ISA-L").
#include "relray/util/deflate.h"

#include <cstdint>
#include <gtest/gtest.h>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>
#include <zlib.h>

namespace relray::util {
namespace {

using Bytes = std::vector<unsigned char>;

Bytes compress(const Bytes& in, int level, DeflateEncoder e) {
  Bytes out(zlib_bound(in.size(), e));
  out.resize(zlib_compress(in.data(), in.size(), level, e, out.data(), out.size()));
  return out;
}

Bytes inflate(const Bytes& z, std::size_t n) {
  Bytes out(n + 1);
  uLongf len = uLongf(out.size());
  EXPECT_EQ(uncompress(out.data(), &len, z.data(), uLong(z.size())), Z_OK);
  out.resize(len);
  return out;
}

// Inputs: empty, one byte, text-like runs, EXR-like floats after a predictor (a smooth
// ramp's bytes with noise in the low ones), random bytes (incompressible), and a 3 MB mix.
std::vector<Bytes> inputs() {
  std::mt19937 rng(7);
  std::vector<Bytes> v{{}, {42}};
  Bytes runs(100000);
  for (std::size_t i = 0; i < runs.size(); ++i)
    runs[i] = (unsigned char)("relray "[(i / 3) % 7]);
  v.push_back(runs);
  Bytes floats(1 << 18);
  for (std::size_t i = 0; i < floats.size(); ++i)
    floats[i] = (unsigned char)(i % 4 == 3 ? 0x3f : i % 4 == 2 ? (i / 64) & 0xff : rng() & 0xff);
  v.push_back(floats);
  Bytes noise(70001);
  for (auto& b : noise)
    b = (unsigned char)(rng() & 0xff);
  v.push_back(noise);
  Bytes mix;
  for (int k = 0; k < 12; ++k)
    mix.insert(mix.end(), k % 2 ? noise.begin() : floats.begin(), k % 2 ? noise.end() : floats.end());
  v.push_back(mix);
  return v;
}

TEST(Deflate, EveryEncoderWritesZlibStreamsOfTheInput) {
  for (const Bytes& in : inputs())
    for (DeflateEncoder e : {DeflateEncoder::Isal, DeflateEncoder::Libdeflate, DeflateEncoder::Zlib})
      for (int level : {1, 4, 9}) {
        if (e == DeflateEncoder::Isal && level != 1) continue;
        const Bytes z = compress(in, level, e);
        EXPECT_LE(z.size(), zlib_bound(in.size(), e));
        EXPECT_EQ(inflate(z, in.size()), in) << int(e) << " level " << level << " size " << in.size();
        EXPECT_EQ(compress(in, level, e), z) << "not deterministic";
      }
}

TEST(Deflate, LibdeflateIsDeterministicOnEveryThreadAndIsalNearItsSize) {
  const std::vector<Bytes> in = inputs();
  std::vector<Bytes> here, there;
  for (const Bytes& b : in)
    here.push_back(compress(b, 1, DeflateEncoder::Libdeflate));
  std::thread t([&] {
    for (const Bytes& b : in)
      there.push_back(compress(b, 1, DeflateEncoder::Libdeflate));
  });
  t.join();
  EXPECT_EQ(here, there);
  for (std::size_t i = 0; i < in.size(); ++i)
    here[i] = compress(in[i], 1, DeflateEncoder::Isal);
  // The float-like input: ISA-L's level 1 within 10 % of libdeflate's level 1 (measured on
  // relray's EXR blocks: 2 %, docs/outputs.md).
  const Bytes& floats = in[3];
  EXPECT_LT(double(here[3].size()), 1.10 * double(compress(floats, 1, DeflateEncoder::Libdeflate).size()));
  EXPECT_LT(here[3].size(), floats.size()); // and it compresses
}

TEST(Deflate, RefusesWhatItDoesNotDo) {
  const Bytes in(100, 1);
  Bytes out(zlib_bound(in.size(), DeflateEncoder::Isal));
  EXPECT_THROW(zlib_compress(in.data(), in.size(), 4, DeflateEncoder::Isal, out.data(), out.size()),
               std::invalid_argument);
  EXPECT_THROW(zlib_compress(in.data(), in.size(), 0, DeflateEncoder::Libdeflate, out.data(), out.size()),
               std::invalid_argument);
  EXPECT_THROW(zlib_compress(in.data(), in.size(), 1, DeflateEncoder::Isal, out.data(), 10),
               std::invalid_argument);
}

} // namespace
} // namespace relray::util
