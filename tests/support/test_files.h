// Scratch folders and file contents for tests that write files (under RELRAY_TEST_TMP,
// which the OutputScan test walks after the suite).
#pragma once

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace relray::test {

// RELRAY_TEST_TMP/area/name, emptied and created.
inline std::filesystem::path fresh_dir(const std::string& area, const std::string& name) {
  const auto d = std::filesystem::path(RELRAY_TEST_TMP) / area / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// A file's bytes ("" if it cannot be read).
inline std::string file_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

} // namespace relray::test
