// util/atomic_file.h, the one writer of every relray output: a set of files appears
// together or not at all, a failed write leaves the old file and no temporary, and the
// temporaries of dead processes on this host are removed on the next write to the target.
#include "relray/util/atomic_file.h"

#include <fstream>
#include <gtest/gtest.h>
#include <iterator>
#include <sys/wait.h>
#include <unistd.h>

namespace relray::util {
namespace {

std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::path(RELRAY_TEST_TMP) / "atomic_file" / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}
std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}
std::size_t entries(const std::filesystem::path& d) {
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(d)) {
    (void)e;
    ++n;
  }
  return n;
}
// A pid that no process has: a child that has exited and been reaped.
pid_t dead_pid() {
  const pid_t p = ::fork();
  if (p == 0) ::_exit(0);
  int status = 0;
  ::waitpid(p, &status, 0);
  return p;
}
// temp_path_for(target) with another pid in place of ours.
std::filesystem::path temp_of_pid(const std::filesystem::path& target, long pid) {
  std::string name = temp_path_for(target).filename().string();
  const std::string mine = "-" + std::to_string(::getpid()) + "-";
  const std::size_t at = name.rfind(mine);
  EXPECT_NE(at, std::string::npos) << name;
  name.replace(at, mine.size(), "-" + std::to_string(pid) + "-");
  return target.parent_path() / name;
}

TEST(AtomicFile, WritesTheWholeFileAndReplacesTheOldOne) {
  const auto d = fresh_dir("whole");
  const auto t = d / "a.csv";
  write_text_file(t, "old");
  write_file_atomically(t, [](OutputFile& f) {
    f.write("0123456789");
    EXPECT_EQ(f.position(), 10u);
    f.seek(2);
    f.write("ab"); // a format that goes back to fill in an offset
    EXPECT_EQ(f.position(), 4u);
  });
  EXPECT_EQ(slurp(t), "01ab456789");
  EXPECT_EQ(entries(d), 1u);
}

TEST(AtomicFile, AFailedWriteKeepsTheOldFileAndRemovesTheTemporaryAndNewFolders) {
  const auto d = fresh_dir("fail");
  const auto t = d / "a.csv";
  write_text_file(t, "old");
  EXPECT_THROW(write_file_atomically(t,
                                     [](OutputFile& f) {
                                       f.write("partial");
                                       throw std::runtime_error("encoder failed");
                                     }),
               FileError);
  EXPECT_EQ(slurp(t), "old");
  EXPECT_EQ(entries(d), 1u);
  // Folders made for the file are removed again.
  try {
    write_file_atomically(d / "new" / "deeper" / "b.csv",
                          [](OutputFile&) { throw std::runtime_error("no"); });
    FAIL() << "no error";
  } catch (const FileError& e) {
    EXPECT_EQ(std::string(e.what()), (d / "new" / "deeper" / "b.csv").string() + ": no");
  }
  EXPECT_FALSE(std::filesystem::exists(d / "new"));
}

TEST(AtomicFile, ASetIsRenamedOnlyWhenEveryFileWasWritten) {
  const auto d = fresh_dir("set");
  write_text_file(d / "spectral.exr", "old spectral");
  write_text_file(d / "rgb.exr", "old rgb");
  {
    AtomicFileSet set;
    set.add(d / "spectral.exr", [](OutputFile& f) { f.write("new spectral"); });
    EXPECT_THROW(set.add(d / "rgb.exr", [](OutputFile&) { throw std::runtime_error("disk full"); }),
                 FileError);
  } // never committed
  EXPECT_EQ(slurp(d / "spectral.exr"), "old spectral");
  EXPECT_EQ(slurp(d / "rgb.exr"), "old rgb");
  EXPECT_EQ(entries(d), 2u);
  AtomicFileSet set;
  set.add(d / "spectral.exr", [](OutputFile& f) { f.write("new spectral"); });
  set.add(d / "rgb.exr", [](OutputFile& f) { f.write("new rgb"); });
  EXPECT_EQ(slurp(d / "rgb.exr"), "old rgb"); // nothing renamed before commit
  set.commit();
  EXPECT_EQ(slurp(d / "spectral.exr"), "new spectral");
  EXPECT_EQ(slurp(d / "rgb.exr"), "new rgb");
  EXPECT_EQ(entries(d), 2u);
}

TEST(AtomicFile, TemporariesOfDeadProcessesOfThisHostAreRemovedOnTheNextWrite) {
  const auto d = fresh_dir("stale");
  const auto t = d / "frame.0001.exr";
  const auto stale = temp_of_pid(t, dead_pid());
  const auto live = temp_of_pid(t, 1); // init: alive
  write_text_file(stale, "left by a killed render");
  write_text_file(live, "being written by a live process");
  // Another host's temporary (a farm's shared folder): its pid means nothing here.
  // Its name: ".frame.0001.exr.<host>-<pid>-<n>.tmp"; the 8 hex digits of the host changed.
  std::string other = stale.filename().string();
  const std::size_t host_at = std::string(".frame.0001.exr.").size();
  other.replace(host_at, 8, other.substr(host_at, 8) == "00000000" ? "11111111" : "00000000");
  write_text_file(d / other, "another host's");
  write_text_file(d / ".frame.0002.exr.notours.tmp", "not a relray temporary of this target");
  EXPECT_EQ(entries(d), 4u);
  write_text_file(t, "frame");
  EXPECT_FALSE(std::filesystem::exists(stale));
  EXPECT_TRUE(std::filesystem::exists(live));
  EXPECT_TRUE(std::filesystem::exists(d / other));
  EXPECT_TRUE(std::filesystem::exists(d / ".frame.0002.exr.notours.tmp"));
  EXPECT_EQ(slurp(t), "frame");
}

TEST(AtomicFile, TemporaryNamesFitTheFolderLimitForLongNames) {
  const auto d = fresh_dir("long");
  const std::string name = std::string(251, 'n') + ".csv"; // 255 bytes: the limit
  const auto t = d / name;
  EXPECT_LE(temp_path_for(t).filename().string().size(), 255u);
  write_text_file(t, "x");
  EXPECT_EQ(slurp(t), "x");
  // A stale temporary of the long name is found by the same shortened prefix.
  const auto stale = temp_of_pid(t, dead_pid());
  write_text_file(stale, "stale");
  write_text_file(t, "y");
  EXPECT_FALSE(std::filesystem::exists(stale));
  EXPECT_THROW(check_file_name_length(d / (std::string(256, 'n'))), FileError);
}

} // namespace
} // namespace relray::util
