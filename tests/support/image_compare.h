// Byte-for-byte comparison of two rendered images (channels and metadata), for tests
// that show two ways of rendering the same frame agree exactly.
#pragma once

#include "relray/render/image.h"

#include <cstring>
#include <gtest/gtest.h>
#include <string>

namespace relray_test {

inline void expect_same_bytes(const relray::render::Image& a, const relray::render::Image& b,
                              const std::string& what) {
  ASSERT_EQ(a.width, b.width) << what;
  ASSERT_EQ(a.channels.size(), b.channels.size()) << what;
  for (size_t c = 0; c < a.channels.size(); ++c) {
    EXPECT_EQ(a.channels[c].name, b.channels[c].name) << what;
    ASSERT_EQ(a.channels[c].data.size(), b.channels[c].data.size()) << what;
    EXPECT_EQ(std::memcmp(a.channels[c].data.data(), b.channels[c].data.data(),
                          a.channels[c].data.size() * sizeof(float)),
              0)
        << what << ": channel " << a.channels[c].name;
  }
  ASSERT_EQ(a.attributes.size(), b.attributes.size()) << what;
  for (size_t i = 0; i < a.attributes.size(); ++i) {
    const relray::render::Attribute &x = a.attributes[i], &y = b.attributes[i];
    EXPECT_EQ(x.name, y.name) << what;
    EXPECT_TRUE(x.s == y.s && x.i == y.i && x.v == y.v && std::memcmp(&x.d, &y.d, sizeof x.d) == 0)
        << what << ": attribute " << x.name;
  }
}

} // namespace relray_test
