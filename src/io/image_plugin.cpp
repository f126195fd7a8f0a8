#include "image_plugin.h"

#include "relray/io/exr.h"

#include <dlfcn.h>
#include <filesystem>
#include <mutex>
#include <string>
#include <system_error>
#include <vector>

namespace relray::io {

namespace {

constexpr const char* kPluginFile = "librelray_oiio.so";

// Where to look, in order: beside the executable (the build tree puts the plugin next to
// build/relray), the executable's ../lib/relray (an installed tree, even after moving
// it), then the configured install prefix.
std::vector<std::filesystem::path> plugin_candidates() {
  std::vector<std::filesystem::path> dirs;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec && !exe.empty()) {
    dirs.push_back(exe.parent_path());
    dirs.push_back(exe.parent_path().parent_path() / "lib" / "relray");
  }
  dirs.emplace_back(RELRAY_INSTALL_PLUGIN_DIR);
  std::vector<std::filesystem::path> out;
  for (const std::filesystem::path& d : dirs)
    out.push_back(d / kPluginFile);
  return out;
}

const RelrayImagePlugin* check_table(const RelrayImagePlugin* t, const std::string& where) {
  if (!t) throw IoError(where + ": the image plugin returned no function table");
  if (t->version != kImagePluginVersion)
    throw IoError(where + ": image plugin interface version " + std::to_string(t->version) + ", expected " +
                  std::to_string(kImagePluginVersion) + " (a plugin from another relray build)");
  return t;
}

const RelrayImagePlugin* load() {
  // Linked in (the test binary links the plugin directly): no file to find.
  if (void* sym = ::dlsym(RTLD_DEFAULT, RELRAY_IMAGE_PLUGIN_ENTRY))
    return check_table(reinterpret_cast<RelrayImagePluginEntry>(sym)(), "linked image plugin");
  std::string tried;
  for (const std::filesystem::path& p : plugin_candidates()) {
    std::error_code ec;
    if (!std::filesystem::exists(p, ec)) {
      tried += (tried.empty() ? "" : ", ") + p.string();
      continue;
    }
    // RTLD_LOCAL: OpenImageIO's symbols stay inside the plugin's own namespace.
    // RTLD_LAZY, as the loader does for an executable's own libraries: RTLD_NOW would bind
    // every symbol of OpenImageIO's ~260 libraries up front (measured: +1 s of CPU).
    void* h = ::dlopen(p.c_str(), RTLD_LAZY | RTLD_LOCAL);
    if (!h) {
      const char* e = ::dlerror();
      throw IoError(p.string() + ": cannot load the image plugin: " + (e ? e : "unknown dlopen error"));
    }
    void* sym = ::dlsym(h, RELRAY_IMAGE_PLUGIN_ENTRY);
    if (!sym) throw IoError(p.string() + ": not a relray image plugin (no " RELRAY_IMAGE_PLUGIN_ENTRY ")");
    // Never dlclose()d: the table and OpenImageIO's state live until the process ends.
    return check_table(reinterpret_cast<RelrayImagePluginEntry>(sym)(), p.string());
  }
  throw IoError(std::string(kPluginFile) +
                ": the image plugin (display images and colour views, through OpenImageIO and OpenColorIO) "
                "was not found; looked for " +
                tried);
}

} // namespace

const RelrayImagePlugin& image_plugin() {
  static std::once_flag once;
  static const RelrayImagePlugin* table = nullptr;
  static std::string error;
  std::call_once(once, [] {
    try {
      table = load();
    } catch (const IoError& e) {
      error = e.what();
    }
  });
  if (!table) throw IoError(error);
  return *table;
}

} // namespace relray::io

namespace relray::io {

std::string encode_image(const char* format, int width, int height, const unsigned char* rgb,
                         const std::vector<RelrayPluginAttribute>& attributes) {
  std::string bytes;
  auto take = [](void* context, const unsigned char* data, std::size_t size) {
    static_cast<std::string*>(context)->assign(reinterpret_cast<const char*>(data), size);
  };
  if (const char* err = image_plugin().encode_rgb8(format, width, height, rgb, attributes.data(),
                                                   int(attributes.size()), take, &bytes))
    throw IoError(err);
  return bytes;
}

} // namespace relray::io
