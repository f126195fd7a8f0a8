#include "relray/scene/text_output.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <system_error>
#include <unistd.h>

namespace relray::scene {

std::string write_text_file_atomically(const std::filesystem::path& file, const std::string& text) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) return "it is a directory";
  const std::filesystem::path dir = file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
  const std::filesystem::path tmp =
      dir / ("." + file.filename().string() + ".tmp" + std::to_string(::getpid()));
  auto cleanup = [&] {
    std::error_code ec2;
    std::filesystem::remove(tmp, ec2);
  };
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return std::strerror(errno);
    out << text;
    out.flush();
    if (!out) {
      cleanup();
      return "write failed (disk full?)";
    }
  }
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    cleanup();
    return ec.message();
  }
  return "";
}

} // namespace relray::scene
