#include "relray/scene/ray_list_file.h"

#include "relray/scene/limits.h"

#include "csv_text.h"
#include "text_file.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <glm/geometric.hpp>
#include <sstream>

namespace relray::scene {

namespace {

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

std::string g17(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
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

std::vector<ObserverRay> load_ray_list_string(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  std::string line;
  int n = 0;
  auto fail = [&](const std::string& what) {
    throw RayListError(name + ":" + std::to_string(n) + ": " + what);
  };
  if (!std::getline(in, line) || detail::trim_csv(line) != kRayListHeader) {
    n = 1;
    fail(std::string("expected the header line \"") + kRayListHeader + "\", got " +
         detail::shown_csv(detail::trim_csv(line)));
  }
  n = 1;
  bool columns = false;
  std::vector<ObserverRay> rays;
  while (std::getline(in, line)) {
    ++n;
    const std::string l = detail::trim_csv(line);
    if (l.empty() || l[0] == '#') continue;
    if (!columns) {
      std::string compact;
      for (char c : l)
        if (c != ' ' && c != '\t') compact += c;
      if (compact != kColumns)
        fail(std::string("expected the column line \"") + kColumns + "\", got " + detail::shown_csv(l));
      columns = true;
      continue;
    }
    // The row's cells, kept so that a message quotes the cell it is about. Split on every
    // comma (getline would drop a trailing empty cell, so "...,dz," passed as 7 values).
    std::string cells[7];
    int k = 0;
    for (std::size_t start = 0;; ++k) {
      const std::size_t comma = l.find(',', start);
      if (k == 7) fail("expected 7 values (t,x,y,z,dx,dy,dz), got more");
      cells[k] = detail::trim_csv(l.substr(start, comma == std::string::npos ? comma : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    if (k + 1 != 7) fail("expected 7 values (t,x,y,z,dx,dy,dz), got " + std::to_string(k + 1));
    double v[7];
    for (int i = 0; i < 7; ++i) {
      const std::string& c = cells[i];
      const auto r = std::from_chars(c.data(), c.data() + c.size(), v[i]);
      if (c.empty() || r.ec != std::errc() || r.ptr != c.data() + c.size() || !std::isfinite(v[i]))
        fail("expected a finite number in " + column(i) + ", got " + detail::shown_csv(c));
    }
    ObserverRay ray;
    ray.line = n;
    ray.t = v[0];
    ray.position = {v[1], v[2], v[3]};
    for (int i = 0; i < 3; ++i)
      if (!(std::abs(ray.position[i]) <= kMaxCoordinate))
        fail("expected a position within 1e12 scene units in " + column(1 + i) + ", got " +
             detail::shown_csv(cells[1 + i]));
    ray.direction = unit_direction({v[4], v[5], v[6]});
    if (ray.direction == glm::dvec3(0.0))
      fail("expected a non-zero direction (dx, dy, dz), got " + detail::shown_csv(cells[4]) + ", " +
           detail::shown_csv(cells[5]) + ", " + detail::shown_csv(cells[6]));
    rays.push_back(ray);
  }
  if (!columns) fail(std::string("expected the column line \"") + kColumns + "\", got the end of the file");
  if (rays.empty()) fail("expected at least one ray, got none");
  return rays;
}

std::vector<ObserverRay> load_ray_list_file(const std::filesystem::path& file) {
  std::string bytes;
  const std::string err = detail::read_text_file(file, kMaxInputFileBytes, bytes);
  if (!err.empty()) throw RayListError(file.string() + ": cannot read the ray list: " + err);
  return load_ray_list_string(bytes, file.string());
}

} // namespace relray::scene
