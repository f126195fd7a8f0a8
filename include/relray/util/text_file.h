// Reading a whole input file (a scene, worldline, profile, glTF or table) safely and bounded.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <sys/types.h>

namespace relray::util {

// Reads `file` into `bytes`. Only a regular file (or a symlink to one) is read: a FIFO, a
// device such as /dev/zero, a socket or a folder is refused before reading, so that
// nothing blocks for ever or reads without end, and so is a file larger than `max_bytes`.
// Returns "" on success, else the reason (for "<file>: cannot read the <what>: <reason>").
std::string read_text_file(const std::filesystem::path& file, std::uint64_t max_bytes, std::string& bytes);

// Why a file of stat() mode `m` that is not a regular file is refused ("it is a directory",
// "it is a FIFO (named pipe), not a regular file", ...), for the same messages everywhere.
std::string describe_file_kind(mode_t m);

} // namespace relray::util
