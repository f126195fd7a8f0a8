#include "atomic_image.h"

#include <atomic>
#include <system_error>
#include <unistd.h>

namespace relray::io {

std::filesystem::path temp_path_for(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  const std::string name = "." + path.stem().string() + ".tmp" + std::to_string(::getpid()) + "-" +
                           std::to_string(counter.fetch_add(1)) + path.extension().string();
  return path.parent_path() / name;
}

void write_image_atomically(const std::filesystem::path& path, const OIIO::ImageSpec& spec,
                            OIIO::TypeDesc type, const void* data, const std::string& format) {
  std::error_code ec;
  if (!path.parent_path().empty()) std::filesystem::create_directories(path.parent_path(), ec);
  if (ec) throw IoError(path.string() + ": cannot create folder: " + ec.message());
  const std::filesystem::path tmp = temp_path_for(path);
  auto out = OIIO::ImageOutput::create(format.empty() ? tmp.string() : format);
  if (!out) throw IoError(path.string() + ": OpenImageIO has no writer for it: " + OIIO::geterror());
  if (!out->open(tmp.string(), spec)) {
    const std::string err = out->geterror();
    std::filesystem::remove(tmp, ec);
    throw IoError(path.string() + ": cannot write: " + err);
  }
  const bool ok = out->write_image(type, data);
  const std::string werr = ok ? std::string() : out->geterror();
  const bool closed = out->close();
  if (!ok || !closed) {
    std::filesystem::remove(tmp, ec);
    throw IoError(path.string() + ": writing failed: " + (werr.empty() ? out->geterror() : werr));
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ec2;
    std::filesystem::remove(tmp, ec2);
    throw IoError(path.string() + ": cannot move the finished file into place: " + ec.message());
  }
}

} // namespace relray::io
