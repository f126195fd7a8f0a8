// Cryptomatte ids and ranking (render/cryptomatte.h): MurmurHash3_x86_32 against published
// test vectors and against an independent Python implementation
// (tests/support/cryptomatte_reference.py), the uint32_to_float32 conversion against the
// values of the Cryptomatte reference implementation's own tests, the layer keys and
// manifest, and the per-pixel ranking of CryptomatteFilm.
#include "e2e/e2e_util.h"
#include "relray/render/cryptomatte.h"

#include <cmath>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sstream>

namespace relray::render {
namespace {

TEST(Cryptomatte, MurmurHashMatchesPublishedVectors) {
  // SMHasher's MurmurHash3_x86_32 (and the values quoted with it in its ports).
  struct V {
    std::string data;
    std::uint32_t seed, hash;
  };
  const V vectors[] = {
      {"", 0, 0x00000000u},
      {"", 1, 0x514e28b7u},
      {"", 0xffffffffu, 0x81f16f39u},
      {std::string(4, '\0'), 0, 0x2362f9deu},
      {"aaaa", 0x9747b28cu, 0x5a97808au},
      {"Hello, world!", 0x9747b28cu, 0x24884cbau},
      {"The quick brown fox jumps over the lazy dog", 0x9747b28cu, 0x2fa826cdu},
      {"The quick brown fox jumps over the lazy dog", 0, 0x2e4ff723u},
      {"a", 0, 0x3c2569b2u},
      {"abc", 0, 0xb3dd93fau},
      {"hello", 0, 0x248bfa47u},
  };
  for (const V& v : vectors)
    EXPECT_EQ(murmur3_32(v.data, v.seed), v.hash) << "'" << v.data << "' seed " << v.seed;
}

TEST(Cryptomatte, FloatIdsMatchTheReferenceImplementation) {
  // The Cryptomatte Nuke plug-in's own test values (mm3hash_float), names as UTF-8.
  EXPECT_EQ(cryptomatte_id("hello"), float(6.0705627102400005616e-17));
  EXPECT_EQ(cryptomatte_id("cube"), float(-4.08461912519e+15));
  EXPECT_EQ(cryptomatte_id("sphere"), float(2.79018604383e+15));
  EXPECT_EQ(cryptomatte_id("plane"), float(3.66557617593e-11));
  EXPECT_EQ(cryptomatte_id("\xd1\x80\xd0\xb0\xd0\xb2\xd0\xbd\xd0\xb8\xd0\xbd\xd0\xb0"),
            float(-1.3192631212399999468e-25));
  EXPECT_EQ(cryptomatte_id("m\xc3\xa4"
                           "dchen"),
            float(6.2361298211599995797e+25));
}

TEST(Cryptomatte, ConversionKeepsEveryIdANormalFloat) {
  // Exponent 0 (zero, denormals) and 255 (inf, NaN) get bit 23 flipped: to 1 and 254.
  EXPECT_EQ(float_bits(cryptomatte_float(0x00000000u)), 0x00800000u);
  EXPECT_EQ(float_bits(cryptomatte_float(0x00000001u)), 0x00800001u);
  EXPECT_EQ(float_bits(cryptomatte_float(0x807fffffu)), 0x80ffffffu);
  EXPECT_EQ(float_bits(cryptomatte_float(0x7f800000u)), 0x7f000000u);
  EXPECT_EQ(float_bits(cryptomatte_float(0xffffffffu)), 0xff7fffffu);
  // Every other exponent is kept as it is.
  for (std::uint32_t e = 0; e < 256; ++e)
    for (std::uint32_t rest : {0u, 1u, 0x2a5a5au, 0x7fffffu, 0x80000000u, 0x80123456u}) {
      const std::uint32_t h = (e << 23) | rest;
      const float f = cryptomatte_float(h);
      EXPECT_TRUE(std::isnormal(f)) << std::hex << h;
      if (e != 0 && e != 255) {
        EXPECT_EQ(float_bits(f), h) << std::hex << h;
      }
    }
}

TEST(Cryptomatte, HashesAgreeWithAnIndependentPythonImplementation) {
  const std::vector<std::string> names = {"",
                                          "a",
                                          "ab",
                                          "abc",
                                          "abcd",
                                          "abcde",
                                          "floor",
                                          "ball",
                                          "objects[3]",
                                          "tile a",
                                          "m\xc3\xa4"
                                          "dchen",
                                          "CryptoObject",
                                          "CryptoMaterial",
                                          "glTF/mesh/default",
                                          "\xe6\x97\xa5\xe6\x9c\xac",
                                          "a much longer name with spaces: 1234567"};
  std::string cmd =
      "/usr/bin/python3 " + std::string(RELRAY_SOURCE_DIR) + "/tests/support/cryptomatte_reference.py hash";
  for (const std::string& n : names)
    cmd += " '" + n + "'";
  const e2e::RunResult r = e2e::run_command(cmd);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::istringstream lines(r.output);
  for (const std::string& n : names) {
    std::string hash, bits;
    ASSERT_TRUE(lines >> hash >> bits) << r.output;
    EXPECT_EQ(hex8(murmur3_32(n)), hash) << n;
    EXPECT_EQ(hex8(float_bits(cryptomatte_id(n))), bits) << n;
  }
}

TEST(Cryptomatte, KeysChannelsAndManifest) {
  EXPECT_EQ(cryptomatte_key("CryptoObject"), "3ae39a5");
  EXPECT_EQ(cryptomatte_key("CryptoMaterial"), "be359d6");
  EXPECT_EQ(cryptomatte_channels("CryptoObject", 3),
            (std::vector<std::string>{"CryptoObject00.R", "CryptoObject00.G", "CryptoObject00.B",
                                      "CryptoObject00.A", "CryptoObject01.R", "CryptoObject01.G",
                                      "CryptoObject01.B", "CryptoObject01.A"}));
  EXPECT_EQ(cryptomatte_channels("CryptoMaterial", 32).back(), "CryptoMaterial15.A");
  const std::vector<Attribute> md = cryptomatte_metadata("CryptoObject", {"cube", "sphere", "cube"});
  ASSERT_EQ(md.size(), 4u);
  EXPECT_EQ(md[0].name, "cryptomatte/3ae39a5/name");
  EXPECT_EQ(md[0].s, "CryptoObject");
  EXPECT_EQ(md[1].s, "MurmurHash3_32");
  EXPECT_EQ(md[2].s, "uint32_to_float32");
  EXPECT_EQ(md[3].name, "cryptomatte/3ae39a5/manifest");
  EXPECT_EQ(nlohmann::json::parse(md[3].s),
            nlohmann::json::parse(R"({"cube": "d9682f08", "sphere": "591e9a8d"})"));
}

TEST(Cryptomatte, PixelsRankByCoverageThenId) {
  const int depth = 3;
  std::vector<float> buf(4 * 2, -1.0f); // 2 layers x (R, G, B, A), one pixel
  std::vector<float*> ch;
  for (float& v : buf)
    ch.push_back(&v);
  CryptomatteFilm f;
  // Objects 0..3; objects 2 and 3 have the same name (the same id): their counts merge.
  const std::vector<float> ids = {cryptomatte_id("a"), cryptomatte_id("b"), cryptomatte_id("c"),
                                  cryptomatte_id("c")};
  f.add(scene::Aov::CryptoObject, ids, depth, ch);
  EXPECT_TRUE(f.objects());
  EXPECT_FALSE(f.materials());
  CryptoPixel px;
  for (int i = 0; i < 3; ++i)
    px.add(1, -1); // b: 3
  px.add(2, -1);
  px.add(3, -1); // c: 2 (merged)
  px.add(0, -1);
  px.add(0, -1); // a: 2, tied with c
  px.add(-1, -1);
  px.add(-1, -1); // misses: no id, but counted in the pixel's samples
  f.commit(0, px);
  EXPECT_EQ(px.samples(), 0u); // cleared
  const float a = cryptomatte_id("a"), c = cryptomatte_id("c");
  const bool a_first = float_bits(a) < float_bits(c);
  EXPECT_EQ(buf[0], cryptomatte_id("b"));
  EXPECT_EQ(buf[1], 3.0f / 9.0f);
  EXPECT_EQ(buf[2], a_first ? a : c);
  EXPECT_EQ(buf[3], 2.0f / 9.0f);
  EXPECT_EQ(buf[4], a_first ? c : a);
  EXPECT_EQ(buf[5], 2.0f / 9.0f);
  // Rank 3 is past the depth: never written (the film's channels start at 0; this buffer
  // at -1 to show it).
  EXPECT_EQ(buf[6], -1.0f);
  EXPECT_EQ(buf[7], -1.0f);
  // A pixel of misses only: every rank is (0, 0).
  px.add(-1, -1);
  f.commit(0, px);
  for (int k = 0; k < 6; ++k)
    EXPECT_EQ(buf[size_t(k)], 0.0f) << k;
  // Full coverage is exactly 1.
  for (int i = 0; i < 49; ++i)
    px.add(2, -1);
  f.commit(0, px);
  EXPECT_EQ(buf[0], c);
  EXPECT_EQ(buf[1], 1.0f);
}

} // namespace
} // namespace relray::render
