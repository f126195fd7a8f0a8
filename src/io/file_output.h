// Writing relray's outputs (private to src/io): util/atomic_file.h's one writer, with its
// errors as IoError, and an OpenEXR stream over it (docs/outputs.md, "How files are
// written").
#pragma once

#include "relray/io/exr.h"
#include "relray/util/atomic_file.h"

#include <OpenEXR/ImfIO.h>
#include <filesystem>
#include <functional>
#include <string>

namespace relray::io {

// util::write_file_atomically, throwing IoError.
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(util::OutputFile&)>& write);

// util::check_file_name_length, throwing IoError.
void check_file_name_length(const std::filesystem::path& path);

// An Imf::OStream writing to an OutputFile. OpenEXR writes its line-offset table from the
// OutputFile destructor, which swallows exceptions: the first error is kept here, so that
// rethrow_error() can report it once the Imf::OutputFile is gone.
class ExrStream : public Imf::OStream {
public:
  explicit ExrStream(util::OutputFile& f) : Imf::OStream(f.temp_path().c_str()), f_(f) {}
  void write(const char c[], int n) override;
  uint64_t tellp() override { return f_.position(); }
  void seekp(uint64_t pos) override;
  void rethrow_error() const;

private:
  util::OutputFile& f_;
  std::string error_;
};

} // namespace relray::io
