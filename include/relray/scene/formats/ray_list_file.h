// Reading `relray-rays/1` CSV ray lists for `relray trace` (docs/trace.md): one
// observer-frame ray per row, its event (t, x, y, z) in S and its viewing direction
// (dx, dy, dz) in the axes of S' (the boost-aligned images of the world axes).
//
// Strict like the worldline reader: the header line, the column line `t,x,y,z,dx,dy,dz`,
// then rows of seven finite numbers with a non-zero direction and |x| <= 1e12; blank
// lines and lines starting with # are skipped. Problems raise RayListError, one line:
// "<file>:<line>: expected ..., got ...".
#pragma once

#include <cstdint>
#include <filesystem>
#include <glm/vec3.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace relray::scene {

class RayListError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

inline constexpr const char* kRayListHeader =
    "# relray-rays/1 units: c = 1, lengths in scene units, t in scene units / c";

struct ObserverRay {
  std::int64_t line = 0; // in the file, for messages
  double t = 0.0;
  glm::dvec3 position{0.0};
  glm::dvec3 direction{0.0, 0.0, 1.0}; // unit (normalised on reading), in S'
};

// One ray from its seven numbers t, x, y, z, dx, dy, dz (a row of the Python API's ray
// array): the checks and the normalisation of a file's row. Returns "" with `ray` filled,
// or what is wrong, "expected ... in column 2 (x), got ...", with no location (the caller
// adds it; `ray.line` is left as it was).
std::string observer_ray_from_values(const double (&v)[7], ObserverRay& ray);

// A ray list read a batch of rows at a time, so that memory stays bounded at any length
// (`relray trace` streams through it). The reader does the sequential part: the header
// and column lines, blank and # lines, line numbers; the rows it hands out are parsed
// with parse(), which may run on any thread. The messages are those of
// load_ray_list_string, in the same order: a caller that parses each batch before asking
// for the next and throws the first row's error of a batch reports the first problem of
// the file.
class RayListReader {
public:
  // The rows of one batch, each trimmed, back to back.
  struct Rows {
    std::string text;
    std::vector<std::size_t> end;   // row i is text[end[i - 1], end[i]) (end[-1] = 0)
    std::vector<std::int64_t> line; // its line in the file, counted from 1
    std::size_t size() const { return line.size(); }
    std::string_view row(std::size_t i) const {
      const std::size_t b = i == 0 ? 0 : end[i - 1];
      return std::string_view(text).substr(b, end[i] - b);
    }
    void clear() {
      text.clear();
      end.clear();
      line.clear();
    }
  };
  // Opens `file` (a regular file, of any size) and reads up to its column line. Throws
  // RayListError.
  explicit RayListReader(const std::filesystem::path& file);
  // `text` as if it were the file `name`.
  RayListReader(std::string text, std::string name);
  ~RayListReader();
  RayListReader(const RayListReader&) = delete;
  RayListReader& operator=(const RayListReader&) = delete;
  // Replaces `rows` by the next at most `max_rows` rows; false (and no rows) at the end of
  // the file. Throws RayListError for a list without rows or a row longer than 1 MiB.
  bool next(Rows& rows, std::size_t max_rows);
  // Row i of `rows` as a ray (ray.line set), or throws RayListError "<name>:<line>: ...".
  ObserverRay parse(const Rows& rows, std::size_t i) const;
  // As parse, but returns the message ("" when the row is good) instead of throwing.
  std::string parse(const Rows& rows, std::size_t i, ObserverRay& ray) const;
  const std::string& name() const { return name_; }
  // Bytes of the input consumed so far (a progress measure).
  std::uint64_t bytes_read() const { return offset_ + pos_; }

private:
  void start();                           // reads the header and column lines
  bool next_line(std::string_view& line); // false at the end of the input
  [[noreturn]] void fail(const std::string& what) const;
  std::string name_;
  int fd_ = -1;
  bool eof_ = false;
  std::string buf_;
  std::size_t pos_ = 0;
  std::uint64_t offset_ = 0; // bytes dropped from the front of buf_
  std::int64_t n_ = 0;       // the lines read so far
  std::int64_t rows_ = 0;
};

std::vector<ObserverRay> load_ray_list_file(const std::filesystem::path& file);
std::vector<ObserverRay> load_ray_list_string(const std::string& text, const std::string& name);

} // namespace relray::scene
