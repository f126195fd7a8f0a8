// Writing a whole text file atomically (worldline files, `relray trace` answers): the text
// goes to a temporary name in the same folder and is renamed over `file` only once it is
// complete, so an error leaves neither a partial file nor the temporary name, and an
// existing `file` is untouched.
#pragma once

#include <filesystem>
#include <string>

namespace relray::scene {

// Returns "" on success, else the reason ("it is a directory", "disk full?", an OS message)
// for the caller's "<file>: cannot write the <what>: <reason>".
std::string write_text_file_atomically(const std::filesystem::path& file, const std::string& text);

} // namespace relray::scene
