#include "relray/scene/ray_list_file.h"

#include "relray/scene/limits.h"

#include "csv_text.h"
#include "text_file.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <glm/geometric.hpp>
#include <sstream>

namespace relray::scene {

namespace {

constexpr const char* kColumns = "t,x,y,z,dx,dy,dz";

} // namespace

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
    double v[7];
    std::stringstream cells(l);
    std::string cell;
    int k = 0;
    while (std::getline(cells, cell, ',')) {
      if (k == 7) fail("expected 7 values (t,x,y,z,dx,dy,dz), got more");
      const std::string c = detail::trim_csv(cell);
      const auto r = std::from_chars(c.data(), c.data() + c.size(), v[k]);
      if (c.empty() || r.ec != std::errc() || r.ptr != c.data() + c.size() || !std::isfinite(v[k]))
        fail("expected a finite number in column " + std::to_string(k + 1) + ", got " + detail::shown_csv(c));
      ++k;
    }
    if (k != 7) fail("expected 7 values (t,x,y,z,dx,dy,dz), got " + std::to_string(k));
    ObserverRay ray;
    ray.line = n;
    ray.t = v[0];
    ray.position = {v[1], v[2], v[3]};
    for (int i = 0; i < 3; ++i)
      if (!(std::abs(ray.position[i]) <= kMaxCoordinate))
        fail("expected a position within 1e12 scene units, got " + detail::shown_csv(cell));
    const glm::dvec3 d(v[4], v[5], v[6]);
    const double len = glm::length(d);
    if (!(len > 0.0) || !std::isfinite(len)) fail("expected a non-zero direction (dx, dy, dz)");
    ray.direction = d / len;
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
