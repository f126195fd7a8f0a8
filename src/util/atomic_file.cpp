#include "relray/util/atomic_file.h"

#include <array>
#include <atomic>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <system_error>
#include <unistd.h>

namespace relray::util {

namespace {

std::string os_error(int err) { return std::strerror(err); }

// Temporary files being written, readable from a signal handler: a slot's path is written
// before the slot is marked used (release), and the handler reads only used slots.
constexpr std::size_t kSlots = 32;
struct Slot {
  std::atomic<bool> claimed{false};
  std::atomic<bool> used{false};
  char path[PATH_MAX] = {};
};
std::array<Slot, kSlots> g_slots;
static_assert(std::atomic<bool>::is_always_lock_free, "signal handlers need lock-free atomics");

// Registers a temporary for remove_unfinished_files() while it exists. A path that does
// not fit, or no free slot, is not registered: the normal paths still remove the file;
// only a second signal during that write could leave it (and the next write to the same
// target removes it then, remove_stale_temporaries).
int register_unfinished(const std::filesystem::path& tmp) {
  const std::string& s = tmp.native();
  if (s.size() >= PATH_MAX) return -1;
  for (std::size_t i = 0; i < kSlots; ++i) {
    bool expected = false;
    if (g_slots[i].claimed.compare_exchange_strong(expected, true)) {
      std::memcpy(g_slots[i].path, s.c_str(), s.size() + 1);
      g_slots[i].used.store(true, std::memory_order_release);
      return int(i);
    }
  }
  return -1;
}
void unregister_unfinished(int slot) {
  if (slot < 0) return;
  g_slots[size_t(slot)].used.store(false, std::memory_order_release);
  g_slots[size_t(slot)].claimed.store(false, std::memory_order_release);
}

// The longest file name the folder allows (255 bytes on every Linux file system relray
// targets; pathconf can say otherwise).
std::size_t name_max(const std::filesystem::path& folder) {
  const long n = ::pathconf(folder.empty() ? "." : folder.c_str(), _PC_NAME_MAX);
  return n > 0 ? std::size_t(n) : 255;
}

// Eight hex digits naming this host (FNV-1a of its host name), so that a temporary's pid
// is only ever judged on the host whose pid it is.
const std::string& host_tag() {
  static const std::string tag = [] {
    char name[256] = {};
    if (::gethostname(name, sizeof name - 1) != 0) std::strcpy(name, "unknown");
    std::uint32_t h = 2166136261u;
    for (const char* p = name; *p; ++p)
      h = (h ^ std::uint8_t(*p)) * 16777619u;
    char out[9];
    std::snprintf(out, sizeof out, "%08x", h);
    return std::string(out);
  }();
  return tag;
}

// ".<name>." where <name> is the target's file name, shortened (at a UTF-8 character
// boundary) so that the prefix plus the longest tail fits the folder's limit.
std::string temp_prefix(const std::filesystem::path& target) {
  constexpr std::size_t kTail = 8 + 1 + 10 + 1 + 10 + 4; // "<host>-<pid>-<n>.tmp"
  std::string name = target.filename().string();
  const std::size_t limit = name_max(target.parent_path());
  if (2 + name.size() + kTail > limit) {
    std::size_t keep = limit > 2 + kTail ? limit - 2 - kTail : 0;
    while (keep > 0 && (static_cast<unsigned char>(name[keep]) & 0xC0) == 0x80)
      --keep;
    name.resize(keep);
  }
  return "." + name + ".";
}

// Folders create_directories() is about to make, outermost first.
std::vector<std::filesystem::path> missing_folders(const std::filesystem::path& folder) {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  for (std::filesystem::path p = folder;
       !p.empty() && !std::filesystem::exists(p, ec) && p != p.parent_path(); p = p.parent_path())
    out.insert(out.begin(), p);
  return out;
}

// Removes folders a failed write created, innermost first, if they are empty.
void remove_created(const std::vector<std::filesystem::path>& created) {
  std::error_code ec;
  for (auto it = created.rbegin(); it != created.rend(); ++it)
    if (std::filesystem::is_empty(*it, ec)) std::filesystem::remove(*it, ec);
}

} // namespace

// ---------------------------------------------------------------------------------------
// OutputFile

OutputFile::OutputFile(const std::filesystem::path& temp) : temp_(temp) {
  // O_EXCL: never write through a name that someone else created (a symlink planted at
  // the temporary's name, a second writer).
  fd_ = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd_ < 0) throw std::runtime_error("cannot create a file in its folder: " + os_error(errno));
}

OutputFile::~OutputFile() {
  if (fd_ >= 0) ::close(fd_);
}

void OutputFile::write_all(const char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd_, p, n);
    if (w < 0) {
      if (errno == EINTR) continue; // a signal: the flag it set is read after the write
      throw std::runtime_error("cannot write: " + os_error(errno));
    }
    if (w == 0) throw std::runtime_error("cannot write: the file system accepted no bytes");
    p += w;
    n -= std::size_t(w);
  }
}

void OutputFile::flush() {
  // Cleared first: after a failed write the file is abandoned, never written again.
  std::vector<char> pending;
  pending.swap(buffer_);
  write_all(pending.data(), pending.size());
  pending.clear();
  buffer_.swap(pending); // keeps the capacity
}

void OutputFile::write(const void* data, std::size_t n) {
  if (fd_ < 0) throw std::runtime_error("write after the file was finished");
  const char* p = static_cast<const char*>(data);
  if (buffer_.size() + n > kBuffer) {
    flush();
    if (n >= kBuffer) { // large pieces go straight through
      write_all(p, n);
      position_ += n;
      return;
    }
  }
  if (buffer_.capacity() < kBuffer) buffer_.reserve(kBuffer);
  buffer_.insert(buffer_.end(), p, p + n);
  position_ += n;
}

void OutputFile::seek(std::uint64_t position) {
  if (fd_ < 0) throw std::runtime_error("seek after the file was finished");
  flush();
  if (::lseek(fd_, off_t(position), SEEK_SET) < 0)
    throw std::runtime_error("cannot seek: " + os_error(errno));
  position_ = position;
}

void OutputFile::finish() {
  if (fd_ < 0) return;
  flush();
  // fsync: a write-back error (or a network file system's quota) shows up here, before the
  // rename makes the file visible under its final name.
  const int synced = ::fsync(fd_);
  const int sync_err = errno;
  const int closed = ::close(fd_);
  const int close_err = errno;
  fd_ = -1;
  if (synced != 0 && sync_err != EINVAL && sync_err != EROFS) // EINVAL: a file that cannot sync
    throw std::runtime_error("cannot write: " + os_error(sync_err));
  if (closed != 0) throw std::runtime_error("cannot write: " + os_error(close_err));
}

// ---------------------------------------------------------------------------------------
// AtomicFileSet

AtomicFileSet::~AtomicFileSet() {
  std::error_code ec;
  for (const auto& e : entries_) {
    if (!e->renamed) std::filesystem::remove(e->temp, ec);
    unregister_unfinished(e->slot);
  }
  if (!committed_) remove_created(created_folders_);
}

void AtomicFileSet::add(const std::filesystem::path& target, const std::function<void(OutputFile&)>& write) {
  if (committed_) throw FileError(target.string() + ": the file set was already committed");
  std::error_code ec;
  if (std::filesystem::is_directory(target, ec))
    throw FileError(target.string() + ": is a folder, expected a file name");
  check_file_name_length(target);
  const std::filesystem::path folder = target.parent_path();
  const std::vector<std::filesystem::path> missing = missing_folders(folder);
  if (!missing.empty()) {
    std::filesystem::create_directories(folder, ec);
    created_folders_.insert(created_folders_.end(), missing.begin(), missing.end());
    if (ec) throw FileError(target.string() + ": cannot create folder: " + ec.message());
  } else {
    remove_stale_temporaries(target);
  }
  auto e = std::make_unique<Entry>();
  e->target = target;
  e->temp = temp_path_for(target);
  e->slot = register_unfinished(e->temp);
  Entry& entry = *e;
  entries_.push_back(std::move(e)); // from here on the destructor removes the temporary
  try {
    OutputFile f(entry.temp);
    write(f);
    f.finish();
  } catch (const std::exception& x) {
    throw FileError(target.string() + ": " + x.what());
  }
}

void AtomicFileSet::commit() {
  if (committed_) return;
  for (const auto& e : entries_) {
    std::error_code ec;
    std::filesystem::rename(e->temp, e->target, ec);
    if (ec)
      throw FileError(e->target.string() + ": cannot move the finished file into place: " + ec.message());
    e->renamed = true;
  }
  committed_ = true;
}

void write_file_atomically(const std::filesystem::path& target,
                           const std::function<void(OutputFile&)>& write) {
  AtomicFileSet set;
  set.add(target, write);
  set.commit();
}

// ---------------------------------------------------------------------------------------
// Names

void check_file_name_length(const std::filesystem::path& path) {
  const std::string name = path.filename().string();
  const std::size_t limit = name_max(path.parent_path());
  if (name.size() > limit)
    throw FileError(path.string() + ": the file name is " + std::to_string(name.size()) +
                    " bytes long; the file system allows at most " + std::to_string(limit));
}

std::filesystem::path temp_path_for(const std::filesystem::path& target) {
  static std::atomic<unsigned> counter{0};
  return target.parent_path() / (temp_prefix(target) + host_tag() + "-" + std::to_string(::getpid()) + "-" +
                                 std::to_string(counter.fetch_add(1)) + ".tmp");
}

int remove_stale_temporaries(const std::filesystem::path& target) {
  const std::string prefix = temp_prefix(target) + host_tag() + "-";
  const std::filesystem::path folder = target.parent_path().empty() ? "." : target.parent_path();
  std::error_code ec;
  std::filesystem::directory_iterator it(folder, ec), end;
  int removed = 0;
  for (; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() + 4 || name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - 4, 4, ".tmp") != 0)
      continue;
    // "<pid>-<n>.tmp" after the prefix: judged only when it parses completely.
    const std::string rest = name.substr(prefix.size(), name.size() - prefix.size() - 4);
    const std::size_t dash = rest.find('-');
    if (dash == 0 || dash == std::string::npos || dash + 1 == rest.size()) continue;
    if (rest.find_first_not_of("0123456789-") != std::string::npos ||
        rest.find('-', dash + 1) != std::string::npos)
      continue;
    const long long pid = std::strtoll(rest.substr(0, dash).c_str(), nullptr, 10);
    if (pid <= 0 || pid > INT_MAX || pid == ::getpid()) continue;
    // No such process: its writer died before renaming or removing it.
    if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;
    if (it->is_regular_file(ec) && std::filesystem::remove(it->path(), ec)) ++removed;
  }
  return removed;
}

void remove_unfinished_files() noexcept {
  for (Slot& s : g_slots)
    if (s.used.load(std::memory_order_acquire)) ::unlink(s.path);
}

} // namespace relray::util
