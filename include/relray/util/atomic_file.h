// The one way relray writes a file (docs/outputs.md, "How files are written"). Every
// output (EXR, PNG, JPEG, TIFF, CSV, worldline, glTF) is written by this code:
//   - the bytes go to a temporary file beside the target, ".<name>.<host>-<pid>-<n>.tmp",
//     through write(2) calls that are each checked (a full disk, a quota, an I/O error
//     all throw), then fsync(2) and close(2), both checked;
//   - only when every byte of every file of the set is on disk are the temporaries renamed
//     over their targets, in the order they were added (so that the last one, the RGB EXR
//     of a render with a spectral EXR, is the mark that the set is complete);
//   - on any failure the temporaries and any folder created for them are removed, and an
//     old file of the target's name survives untouched;
//   - a temporary that a killed process left behind for the same target is removed on the
//     next write to it (one of this host whose process no longer exists: a farm's shared
//     folder may hold live temporaries of other hosts' processes).
// Errors are FileError: "<target>: <what went wrong>", one line.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace relray::util {

class FileError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// A temporary file open for writing. write() writes every byte or throws
// std::runtime_error with the system's reason ("No space left on device"), at the latest
// from finish(): writes are gathered in a buffer of kBuffer bytes (OpenEXR writes a frame
// in thousands of small pieces, one system call each without it: 5 ms of a 40 ms frame).
class OutputFile {
public:
  explicit OutputFile(const std::filesystem::path& temp); // creates it (O_EXCL), or throws
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void write(const void* data, std::size_t n);
  void write(std::string_view s) { write(s.data(), s.size()); }
  std::uint64_t position() const { return position_; }
  void seek(std::uint64_t position); // for formats that go back to fill in an offset table
  // fsync(2) and close(2), both checked; further writes are refused.
  void finish();
  const std::filesystem::path& temp_path() const { return temp_; }

  static constexpr std::size_t kBuffer = 1 << 18;

private:
  void flush();                                 // the buffer to the file
  void write_all(const char* p, std::size_t n); // every byte, or throws
  std::filesystem::path temp_;
  int fd_ = -1;
  std::uint64_t position_ = 0; // where the next byte goes (the buffered ones counted)
  std::vector<char> buffer_;
};

// Writes a set of files that appear together or not at all (but for a kill between two
// renames, a window of microseconds; the last file renamed is the mark of completion).
class AtomicFileSet {
public:
  AtomicFileSet() = default;
  ~AtomicFileSet(); // removes whatever was not committed
  AtomicFileSet(const AtomicFileSet&) = delete;
  AtomicFileSet& operator=(const AtomicFileSet&) = delete;

  // Writes `target`'s temporary: `write` must write the whole file or throw (any
  // std::exception; its message follows "<target>: "). Throws FileError.
  void add(const std::filesystem::path& target, const std::function<void(OutputFile&)>& write);
  // Renames every temporary into place, in the order added. Throws FileError.
  void commit();

private:
  struct Entry {
    std::filesystem::path target, temp;
    int slot = -1; // remove_unfinished_files()'s registration, or -1
    bool renamed = false;
  };
  std::vector<std::unique_ptr<Entry>> entries_;
  std::vector<std::filesystem::path> created_folders_;
  bool committed_ = false;
};

// One file: AtomicFileSet with one entry.
void write_file_atomically(const std::filesystem::path& target,
                           const std::function<void(OutputFile&)>& write);
inline void write_text_file(const std::filesystem::path& target, std::string_view text) {
  write_file_atomically(target, [&](OutputFile& f) { f.write(text); });
}

// Throws FileError when the file name of `path` is longer than its folder allows.
void check_file_name_length(const std::filesystem::path& path);
// The temporary name for `target` (a fresh one at each call): its file name fits the
// folder's limit wherever the target's does (a long name's stem is shortened, never the
// unique tail).
std::filesystem::path temp_path_for(const std::filesystem::path& target);
// Removes the temporaries for `target` left by dead processes of this host; returns how
// many. Called by AtomicFileSet::add.
int remove_stale_temporaries(const std::filesystem::path& target);

// Removes every temporary file a writer has created and not yet renamed or removed.
// Async-signal-safe (unlink(2) and lock-free atomics only): for a signal handler about
// to _exit().
void remove_unfinished_files() noexcept;

} // namespace relray::util
