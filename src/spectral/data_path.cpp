#include "relray/spectral/data_path.h"

#include <cstdlib>
#include <dlfcn.h>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace relray::spectral {

std::filesystem::path find_data_file(std::string_view name) {
  namespace fs = std::filesystem;
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("RELRAY_DATA_DIR"); env && *env) dirs.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back(exe.parent_path().parent_path() / "share" / "relray");
  // The object this function is linked into: the executable itself for relray, the
  // extension module for `import relray` (whose /proc/self/exe is the Python interpreter).
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&find_data_file), &info) != 0 && info.dli_fname != nullptr) {
    const fs::path object = fs::absolute(info.dli_fname, ec);
    if (!ec && object != exe) {
      fs::path up = object.parent_path();
      for (int i = 0; i < 5 && up.has_relative_path(); ++i, up = up.parent_path())
        if (fs::is_directory(up / "share" / "relray", ec)) {
          dirs.push_back(up / "share" / "relray");
          break;
        }
    }
  }
  dirs.emplace_back(RELRAY_INSTALL_DATA_DIR);
  dirs.emplace_back(RELRAY_SOURCE_DATA_DIR);
  std::string searched;
  for (const fs::path& d : dirs) {
    const fs::path p = d / fs::path(name);
    if (fs::is_regular_file(p, ec)) return p;
    searched += (searched.empty() ? "" : ", ") + d.string();
  }
  throw std::runtime_error("data file '" + std::string(name) + "' not found; searched: " + searched +
                           " (set RELRAY_DATA_DIR to the folder that holds it)");
}

} // namespace relray::spectral
