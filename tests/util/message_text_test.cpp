// Error-message text (relray/util/message_text.h): printable, valid UTF-8, bounded.
#include "relray/scene/scene_error.h"
#include "relray/util/message_text.h"

#include <gtest/gtest.h>

namespace relray::util {
namespace {

TEST(MessageText, ControlCharactersAndInvalidUtf8AreEscaped) {
  EXPECT_EQ(printable("a\rb\nc\td"), "a\\rb\\nc\\td");
  EXPECT_EQ(printable(std::string("\x1b[2J\x07\x7f", 6)), "\\x1B[2J\\x07\\x7F");
  EXPECT_EQ(printable(std::string("x\0y", 3)), "x\\x00y");
  // U+009B (CSI, a C1 control) is valid UTF-8 but not printable.
  EXPECT_EQ(printable("\xC2\x9B"), "\\u{9B}");
  // Kept: e-acute, the euro sign, an emoji (U+1F600).
  EXPECT_EQ(printable("\xC3\xA9\xE2\x82\xAC\xF0\x9F\x98\x80"), "\xC3\xA9\xE2\x82\xAC\xF0\x9F\x98\x80");
  // Invalid: a lone continuation byte, an overlong '/', a surrogate, a cut sequence.
  EXPECT_EQ(printable("\x80"), "\\x80");
  EXPECT_EQ(printable("\xC0\xAF"), "\\xC0\\xAF");
  EXPECT_EQ(printable("\xED\xA0\x80"), "\\xED\\xA0\\x80");
  EXPECT_EQ(printable("ab\xE2\x82"), "ab\\xE2\\x82");
}

TEST(MessageText, ClippingKeepsWholeCharacters) {
  const std::string e = "\xC3\xA9"; // 2 bytes
  EXPECT_EQ(clip_utf8(e + e + e, 6), e + e + e);
  EXPECT_EQ(clip_utf8(e + e + e, 5), e + e + "...");
  EXPECT_EQ(clip_utf8(e + e + e, 1), "...");
  EXPECT_EQ(clip_utf8("abcdef", 3), "abc...");
}

TEST(MessageText, LongQuotedPartsAndLongMessagesAreBounded) {
  const std::string name(100000, 'q');
  const std::string m = message_line("f.json: objects[0].material: unknown material \"" + name +
                                     "\"; defined materials: \"a\", \"b\"");
  EXPECT_EQ(m, "f.json: objects[0].material: unknown material \"" + std::string(80, 'q') +
                   "...\"; defined materials: \"a\", \"b\"");
  // An apostrophe inside a word does not open a quote.
  const std::string plain =
      "the scene's file: " + std::string(200, 'x') + " isn't '" + std::string(90, 'y') + "'";
  const std::string p = message_line(plain);
  EXPECT_NE(p.find(std::string(200, 'x')), std::string::npos) << p;
  EXPECT_NE(p.find("'" + std::string(80, 'y') + "...'"), std::string::npos) << p;
  // Unquoted text beyond the total keeps its start and end.
  const std::string huge = "start " + std::string(5000, 'z') + " end";
  const std::string h = message_line(huge);
  EXPECT_LT(h.size(), 1100u);
  EXPECT_EQ(h.rfind("start ", 0), 0u);
  EXPECT_EQ(h.substr(h.size() - 4), " end");
  EXPECT_NE(h.find("[... "), std::string::npos);
  // SceneError applies it.
  EXPECT_EQ(std::string(scene::SceneError("a\nb").what()), "a\\nb");
}

} // namespace
} // namespace relray::util
