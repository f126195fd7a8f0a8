// The compressed-text encoding of large scene JSON in the EXR header: a zlib stream in
// base64, checked against streams made by Python's zlib and base64 modules.
#include "relray/util/compressed_text.h"

#include <gtest/gtest.h>
#include <stdexcept>

namespace relray::util {
namespace {

TEST(CompressedText, DecodesStreamsMadeByPythonZlib) {
  // python3 -c "import base64,zlib; print(base64.b64encode(zlib.compress(b'...', 9)).decode())"
  EXPECT_EQ(inflate_base64("eNoDAAAAAAE="), "");
  EXPECT_EQ(inflate_base64("eNrLSM3JyVfIQCKLUnOKEisBcV8JLA=="), "hello hello hello relray");
}

TEST(CompressedText, RoundTripsAndShrinksRepetitiveJson) {
  std::string json = "{\"objects\":[";
  for (int i = 0; i < 3000; ++i)
    json += std::string(i ? "," : "") + "{\"type\":\"sphere\",\"center\":[" + std::to_string(i) +
            ",0,1],\"radius\":0.5}";
  json += "]}";
  const std::string z = deflate_base64(json);
  EXPECT_LT(z.size(), json.size() / 4);
  EXPECT_EQ(z.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/="),
            std::string::npos);
  EXPECT_EQ(inflate_base64(z), json);
  // Every padding length.
  for (const std::string s : {"a", "ab", "abc", "abcd"})
    EXPECT_EQ(inflate_base64(deflate_base64(s)), s);
}

TEST(CompressedText, RefusesWhatIsNotSuchAStream) {
  EXPECT_THROW(inflate_base64("eNoDAAAAAA"), std::runtime_error);   // length not a multiple of 4
  EXPECT_THROW(inflate_base64("eNo*AAAAAAE="), std::runtime_error); // not base64
  EXPECT_THROW(inflate_base64("aGVsbG8="), std::runtime_error);     // base64 of "hello", not zlib
  const std::string z = deflate_base64("some text that is long enough to cut short");
  EXPECT_THROW(inflate_base64(z.substr(0, z.size() - 8)), std::runtime_error); // truncated
}

} // namespace
} // namespace relray::util
