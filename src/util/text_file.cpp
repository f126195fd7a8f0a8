#include "relray/util/text_file.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace relray::util {

namespace {

std::string mib(std::uint64_t bytes) { return std::to_string((bytes + (1u << 20) - 1) >> 20) + " MiB"; }

struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

} // namespace

std::string describe_file_kind(mode_t m) {
  if (S_ISDIR(m)) return "it is a directory";
  if (S_ISFIFO(m)) return "it is a FIFO (named pipe), not a regular file";
  if (S_ISCHR(m) || S_ISBLK(m)) return "it is a device, not a regular file";
  if (S_ISSOCK(m)) return "it is a socket, not a regular file";
  return "it is not a regular file";
}

std::string read_text_file(const std::filesystem::path& file, std::uint64_t max_bytes, std::string& bytes) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) return std::strerror(errno);
  if (!S_ISREG(st.st_mode)) return describe_file_kind(st.st_mode);
  if (std::uint64_t(st.st_size) > max_bytes)
    return "it is " + mib(std::uint64_t(st.st_size)) + ", larger than the " + mib(max_bytes) +
           " relray reads";
  // O_NONBLOCK: if the name was swapped for a FIFO after stat, open() does not wait for a
  // writer; fstat below then refuses it.
  Fd f{::open(file.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
  if (f.fd < 0) return std::strerror(errno);
  if (::fstat(f.fd, &st) != 0) return std::strerror(errno);
  if (!S_ISREG(st.st_mode)) return describe_file_kind(st.st_mode);
  bytes.clear();
  bytes.reserve(std::size_t(st.st_size));
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(f.fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      return std::strerror(errno);
    }
    if (n == 0) break;
    // The file may grow while it is read: the bound holds for what is read, too.
    if (bytes.size() + std::size_t(n) > max_bytes)
      return "it grew beyond the " + mib(max_bytes) + " relray reads while being read";
    bytes.append(buf, std::size_t(n));
  }
  return "";
}

} // namespace relray::util
