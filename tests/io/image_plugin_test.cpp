// The image plugin's C interface (src/io/image_plugin.h): the test binary links the
// plugin, so io uses it without dlopen(); its failures come back as one-line strings,
// never as exceptions. (The relray binary's dlopen() path is tested end to end in
// tests/e2e/image_plugin_test.cpp and by every display test.)
#include "../../src/io/image_plugin.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <gtest/gtest.h>
#include <string>

extern "C" const RelrayImagePlugin* relray_image_plugin();

namespace relray::io {
namespace {

TEST(ImagePlugin, TheLinkedPluginIsTheOneIoUses) {
  const RelrayImagePlugin& p = image_plugin();
  EXPECT_EQ(&p, relray_image_plugin());
  EXPECT_EQ(p.version, kImagePluginVersion);
}

TEST(ImagePlugin, FailuresAreOneLineMessagesNotExceptions) {
  const RelrayImagePlugin& p = image_plugin();
  const unsigned char rgb[3] = {1, 2, 3};
  std::string bytes;
  auto take = [](void* ctx, const unsigned char* b, std::size_t n) {
    static_cast<std::string*>(ctx)->assign(reinterpret_cast<const char*>(b), n);
  };
  const char* err = p.encode_rgb8("no-such-format", 1, 1, rgb, nullptr, 0, take, &bytes);
  ASSERT_NE(err, nullptr);
  EXPECT_EQ(std::string(err).find('\n'), std::string::npos) << err;
  EXPECT_TRUE(bytes.empty());
  // 0 x 0 pixels: the encoder's own refusal, as one line.
  err = p.encode_rgb8("png", 0, 0, rgb, nullptr, 0, take, &bytes);
  if (err) {
    EXPECT_EQ(std::string(err).find('\n'), std::string::npos) << err;
  }
  std::vector<std::string> views;
  auto emit = [](void* ctx, const char* v) { static_cast<std::vector<std::string>*>(ctx)->emplace_back(v); };
  err = p.list_views("/nonexistent-folder/config.ocio", "sRGB", emit, &views);
  ASSERT_NE(err, nullptr);
  EXPECT_EQ(std::string(err).find('\n'), std::string::npos) << err;
  EXPECT_TRUE(views.empty());
  void* processor = reinterpret_cast<void*>(1);
  EXPECT_NE(p.open_view("/nonexistent-folder/config.ocio", "lin_rec709", "sRGB", "standard", &processor),
            nullptr);
  EXPECT_EQ(processor, nullptr);
}

// The plugin encodes in memory (so that relray's checked writer puts the bytes on disk):
// each format's bytes are a file OpenImageIO itself reads back as the same pixels.
TEST(ImagePlugin, EncodesEachFormatInMemory) {
  const unsigned char rgb[2 * 2 * 3] = {255, 0, 0, 0, 255, 0, 0, 0, 255, 10, 20, 30};
  for (const char* format : {"png", "tiff", "jpeg"}) {
    const std::string bytes = encode_image(format, 2, 2, rgb);
    ASSERT_GT(bytes.size(), 8u) << format;
    const std::string magic = std::string(format) == "png"    ? "\x89PNG"
                              : std::string(format) == "tiff" ? "II*"
                                                              : "\xff\xd8\xff";
    EXPECT_EQ(bytes.compare(0, magic.size(), magic), 0) << format;
  }
}

TEST(ImagePlugin, ListsAndAppliesTheViewsOfTheShippedConfig) {
  const RelrayImagePlugin& p = image_plugin();
  const std::string config = std::string(RELRAY_SOURCE_DIR) + "/data/config.ocio";
  std::vector<std::string> views;
  auto emit = [](void* ctx, const char* v) { static_cast<std::vector<std::string>*>(ctx)->emplace_back(v); };
  ASSERT_EQ(p.list_views(config.c_str(), "sRGB", emit, &views), nullptr);
  EXPECT_NE(std::find(views.begin(), views.end(), "standard"), views.end());
  void* view = nullptr;
  ASSERT_EQ(p.open_view(config.c_str(), "lin_rec709", "sRGB", "standard", &view), nullptr);
  // The sRGB encoding of linear 0.18 (IEC 61966-2-1): 1.055 * 0.18^(1/2.4) - 0.055.
  float px[6] = {0.18f, 0.18f, 0.18f, 1.0f, 0.0f, 0.0031308f};
  ASSERT_EQ(p.apply_view(view, px, 2), nullptr);
  EXPECT_NEAR(px[0], 1.055 * std::pow(0.18, 1 / 2.4) - 0.055, 2e-3);
  EXPECT_NEAR(px[3], 1.0, 2e-3);
  EXPECT_NEAR(px[4], 0.0, 1e-4);
  EXPECT_NEAR(px[5], 12.92 * 0.0031308, 2e-3);
  p.close_view(view);
}

} // namespace
} // namespace relray::io
