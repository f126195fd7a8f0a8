#include "relray/scene/formats/ray_list_file.h"

#include "relray/scene/limits.h"
#include "relray/util/decimal.h"
#include "relray/util/text_file.h"

#include "csv_text.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <glm/geometric.hpp>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

namespace relray::scene {

namespace {

using util::g17;

constexpr const char* kColumns = "t,x,y,z,dx,dy,dz";

// "column 2 (x)": the position in the row, counted from 1 as a spreadsheet shows it, and the name.
std::string column(int i) {
  static const char* const names[7] = {"t", "x", "y", "z", "dx", "dy", "dz"};
  return "column " + std::to_string(i + 1) + " (" + names[i] + ")";
}

// Scaled by the largest component first: |(1e308, 1e308, 1e308)| overflows and
// |(1e-320, 0, 0)| underflows, yet both are directions. The components are finite, so
// after the scaling the length is in [1, sqrt(3)]. Zero for the zero vector.
glm::dvec3 unit_direction(const glm::dvec3& d) {
  const double m = std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
  if (!(m > 0.0)) return glm::dvec3(0.0);
  const glm::dvec3 unit = d / m;
  return unit / glm::length(unit);
}

} // namespace

std::string observer_ray_from_values(const double (&v)[7], ObserverRay& ray) {
  for (int i = 0; i < 7; ++i)
    if (!std::isfinite(v[i])) return "expected a finite number in " + column(i) + ", got " + g17(v[i]);
  for (int i = 0; i < 3; ++i)
    if (!(std::abs(v[1 + i]) <= kMaxCoordinate))
      return "expected a position within 1e12 scene units in " + column(1 + i) + ", got " + g17(v[1 + i]);
  const glm::dvec3 unit = unit_direction({v[4], v[5], v[6]});
  if (unit == glm::dvec3(0.0))
    return "expected a non-zero direction (dx, dy, dz), got " + g17(v[4]) + ", " + g17(v[5]) + ", " +
           g17(v[6]);
  ray.t = v[0];
  ray.position = {v[1], v[2], v[3]};
  ray.direction = unit;
  return "";
}

namespace {

std::string_view trim(std::string_view s) {
  const size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
  return a == std::string_view::npos ? std::string_view() : s.substr(a, b - a + 1);
}

std::string shown(std::string_view s) { return detail::shown_csv(std::string(s)); }

// A row (trimmed, not blank or a comment) as a ray, or what is wrong with it.
std::string parse_row(std::string_view l, ObserverRay& ray) {
  // The row's cells, kept so that a message quotes the cell it is about. Split on every
  // comma (getline would drop a trailing empty cell, so "...,dz," passed as 7 values).
  std::string_view cells[7];
  int k = 0;
  for (std::size_t start = 0;; ++k) {
    const std::size_t comma = l.find(',', start);
    if (k == 7) return "expected 7 values (t,x,y,z,dx,dy,dz), got more";
    cells[k] = trim(l.substr(start, comma == std::string_view::npos ? comma : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (k + 1 != 7) return "expected 7 values (t,x,y,z,dx,dy,dz), got " + std::to_string(k + 1);
  double v[7];
  for (int i = 0; i < 7; ++i) {
    const std::string_view c = cells[i];
    const auto r = std::from_chars(c.data(), c.data() + c.size(), v[i]);
    if (c.empty() || r.ec != std::errc() || r.ptr != c.data() + c.size() || !std::isfinite(v[i]))
      return "expected a finite number in " + column(i) + ", got " + shown(c);
  }
  ray.t = v[0];
  ray.position = {v[1], v[2], v[3]};
  for (int i = 0; i < 3; ++i)
    if (!(std::abs(ray.position[i]) <= kMaxCoordinate))
      return "expected a position within 1e12 scene units in " + column(1 + i) + ", got " +
             shown(cells[1 + i]);
  ray.direction = unit_direction({v[4], v[5], v[6]});
  if (ray.direction == glm::dvec3(0.0))
    return "expected a non-zero direction (dx, dy, dz), got " + shown(cells[4]) + ", " + shown(cells[5]) +
           ", " + shown(cells[6]);
  return "";
}

constexpr std::size_t kReadBytes = 1 << 20;
constexpr std::size_t kMaxLineBytes = 1 << 20;

} // namespace

RayListReader::RayListReader(std::string text, std::string name) : name_(std::move(name)), eof_(true) {
  buf_ = std::move(text);
  start();
}

RayListReader::RayListReader(const std::filesystem::path& file) : name_(file.string()) {
  // Only a regular file: a FIFO or a device would block or never end (as text_file.h).
  // O_NONBLOCK: if the name was swapped for a FIFO after stat, open() does not wait for
  // a writer; fstat then refuses it.
  auto refuse = [&](const std::string& why) {
    throw RayListError(name_ + ": cannot read the ray list: " + why);
  };
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) refuse(std::strerror(errno));
  if (!S_ISREG(st.st_mode)) refuse(util::describe_file_kind(st.st_mode));
  fd_ = ::open(file.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) refuse(std::strerror(errno));
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    const std::string why = S_ISREG(st.st_mode) ? std::strerror(errno) : util::describe_file_kind(st.st_mode);
    ::close(fd_);
    fd_ = -1;
    refuse(why);
  }
  try {
    start();
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
}

RayListReader::~RayListReader() {
  if (fd_ >= 0) ::close(fd_);
}

void RayListReader::fail(const std::string& what) const {
  throw RayListError(name_ + ":" + std::to_string(n_) + ": " + what);
}

bool RayListReader::next_line(std::string_view& line) {
  for (;;) {
    const std::size_t nl = buf_.find('\n', pos_);
    if ((nl == std::string::npos ? buf_.size() : nl) - pos_ > kMaxLineBytes) {
      ++n_;
      fail("expected a line of at most 1 MiB, got a longer one");
    }
    if (nl != std::string::npos) {
      line = std::string_view(buf_).substr(pos_, nl - pos_);
      pos_ = nl + 1;
      ++n_;
      return true;
    }
    if (eof_) {
      if (pos_ == buf_.size()) return false;
      line = std::string_view(buf_).substr(pos_); // the last line, without a line break
      pos_ = buf_.size();
      ++n_;
      return true;
    }
    // Keep the unfinished line, read more after it. (The views handed out before are of
    // rows already copied into a batch.)
    buf_.erase(0, pos_);
    offset_ += pos_;
    pos_ = 0;
    const std::size_t had = buf_.size();
    buf_.resize(had + kReadBytes);
    ssize_t got = 0;
    do
      got = ::read(fd_, buf_.data() + had, kReadBytes);
    while (got < 0 && errno == EINTR);
    if (got < 0) {
      const std::string why = std::strerror(errno);
      throw RayListError(name_ + ": cannot read the ray list: " + why);
    }
    buf_.resize(had + std::size_t(got));
    if (got == 0) eof_ = true;
  }
}

void RayListReader::start() {
  std::string_view line;
  const bool any = next_line(line);
  n_ = 1;
  if (!any || trim(line) != kRayListHeader)
    fail(std::string("expected the header line \"") + kRayListHeader + "\", got " + shown(trim(line)));
  while (next_line(line)) {
    const std::string_view l = trim(line);
    if (l.empty() || l[0] == '#') continue;
    std::string compact;
    for (char c : l)
      if (c != ' ' && c != '\t') compact += c;
    if (compact != kColumns)
      fail(std::string("expected the column line \"") + kColumns + "\", got " + shown(l));
    return;
  }
  fail(std::string("expected the column line \"") + kColumns + "\", got the end of the file");
}

bool RayListReader::next(Rows& rows, std::size_t max_rows) {
  rows.clear();
  std::string_view line;
  while (rows.size() < max_rows && next_line(line)) {
    const std::string_view l = trim(line);
    if (l.empty() || l[0] == '#') continue;
    rows.text.append(l);
    rows.end.push_back(rows.text.size());
    rows.line.push_back(n_);
  }
  rows_ += std::int64_t(rows.size());
  if (rows.size() == 0 && rows_ == 0) fail("expected at least one ray, got none");
  return rows.size() > 0;
}

std::string RayListReader::parse(const Rows& rows, std::size_t i, ObserverRay& ray) const {
  const std::string why = parse_row(rows.row(i), ray);
  if (!why.empty()) return name_ + ":" + std::to_string(rows.line[i]) + ": " + why;
  ray.line = rows.line[i];
  return "";
}

ObserverRay RayListReader::parse(const Rows& rows, std::size_t i) const {
  ObserverRay ray;
  const std::string why = parse(rows, i, ray);
  if (!why.empty()) throw RayListError(why);
  return ray;
}

namespace {

std::vector<ObserverRay> read_all(RayListReader& reader) {
  std::vector<ObserverRay> rays;
  RayListReader::Rows rows;
  while (reader.next(rows, 4096))
    for (std::size_t i = 0; i < rows.size(); ++i)
      rays.push_back(reader.parse(rows, i));
  return rays;
}

} // namespace

std::vector<ObserverRay> load_ray_list_string(const std::string& text, const std::string& name) {
  RayListReader reader(text, name);
  return read_all(reader);
}

std::vector<ObserverRay> load_ray_list_file(const std::filesystem::path& file) {
  RayListReader reader(file);
  return read_all(reader);
}

} // namespace relray::scene
