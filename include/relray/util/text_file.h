// Reading a whole input file (a scene, worldline, profile, glTF or table) safely and bounded.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace relray::util {

// Reads `file` into `bytes`. Only a regular file (or a symlink to one) is read: a FIFO, a
// device such as /dev/zero, a socket or a folder is refused before reading, so that
// nothing blocks for ever or reads without end, and so is a file larger than `max_bytes`.
// Returns "" on success, else the reason (for "<file>: cannot read the <what>: <reason>").
std::string read_text_file(const std::filesystem::path& file, std::uint64_t max_bytes, std::string& bytes);

} // namespace relray::util
