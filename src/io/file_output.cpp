#include "file_output.h"

#include <stdexcept>

namespace relray::io {

void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(util::OutputFile&)>& write) {
  try {
    util::write_file_atomically(path, write);
  } catch (const util::FileError& e) {
    throw IoError(e.what());
  }
}

void check_file_name_length(const std::filesystem::path& path) {
  try {
    util::check_file_name_length(path);
  } catch (const util::FileError& e) {
    throw IoError(e.what());
  }
}

void ExrStream::write(const char c[], int n) {
  try {
    f_.write(c, std::size_t(n));
  } catch (const std::exception& e) {
    if (error_.empty()) error_ = e.what();
    throw;
  }
}

void ExrStream::seekp(uint64_t pos) {
  try {
    f_.seek(pos);
  } catch (const std::exception& e) {
    if (error_.empty()) error_ = e.what();
    throw;
  }
}

void ExrStream::rethrow_error() const {
  if (!error_.empty()) throw std::runtime_error(error_);
}

} // namespace relray::io
