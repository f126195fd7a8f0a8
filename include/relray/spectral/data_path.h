// Location of runtime data files (CIE tables). Search order:
// 1. $RELRAY_DATA_DIR, 2. <executable>/../share/relray, 3. share/relray in a folder above
// the shared object that holds this code (the Python module installed in
// <prefix>/lib/python3.X/dist-packages/relray/ finds <prefix>/share/relray), 4. the
// install prefix, 5. the source tree's data/ folder (so a build tree runs without
// installing).
#pragma once

#include <filesystem>
#include <string_view>

namespace relray::spectral {

// Throws std::runtime_error naming every folder searched when the file is not found.
std::filesystem::path find_data_file(std::string_view name);

} // namespace relray::spectral
