#include "relray/scene/formats/worldline_file.h"

#include "relray/scene/limits.h"
#include "relray/util/sha256.h"
#include "relray/util/text_file.h"

#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

namespace relray::scene {

namespace {

// Column order inside a parsed row: the eight required, then the optional quaternion.
constexpr std::array<const char*, 12> kColumns = {"tau", "t",  "x",  "y",  "z",  "ux",
                                                  "uy",  "uz", "qw", "qx", "qy", "qz"};
constexpr size_t kRequired = 8;

std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t c = s.find(',', start);
    out.push_back(trim(s.substr(start, c == std::string::npos ? std::string::npos : c - start)));
    if (c == std::string::npos) break;
    start = c + 1;
  }
  return out;
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

class Reader {
public:
  explicit Reader(std::string name) : name_(std::move(name)) {}

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw WorldlineFileError(name_ + ":" + std::to_string(line) + ": " + what);
  }

  relativity::Worldline read(const std::string& text, const glm::dquat& initial) {
    std::vector<std::string> lines;
    {
      std::string cur;
      std::istringstream in(text);
      while (std::getline(in, cur)) {
        if (!cur.empty() && cur.back() == '\r') cur.pop_back();
        lines.push_back(cur);
      }
    }
    const std::string header = lines.empty() ? "" : trim(lines[0]);
    if (header != kWorldlineHeader) {
      if (header.rfind("# relray-worldline/", 0) == 0 && header.rfind("# relray-worldline/1 ", 0) != 0 &&
          header != "# relray-worldline/1")
        fail(1,
             "expected format relray-worldline/1 (the only version this relray reads), got '" + header + "'");
      fail(1, std::string("expected the header line '") + kWorldlineHeader + "', got " +
                  (lines.empty() ? std::string("an empty file") : "'" + header + "'"));
    }
    std::vector<int> col; // parsed column -> index into kColumns
    int column_line = 0;
    std::vector<relativity::WorldlineRow> rows;
    int last_line = 1;
    for (size_t li = 1; li < lines.size(); ++li) {
      const int ln = int(li) + 1;
      const std::string s = trim(lines[li]);
      if (s.empty() || s[0] == '#') continue;
      last_line = ln;
      if (column_line == 0) {
        column_line = ln;
        col = read_columns(s, ln);
        continue;
      }
      rows.push_back(read_row(s, ln, col));
      if (rows.size() >= 2)
        if (auto p = relativity::worldline_step_problem(rows[rows.size() - 2], rows.back())) fail(ln, *p);
    }
    if (column_line == 0)
      fail(last_line,
           "expected a column line (tau,t,x,y,z,ux,uy,uz[,qw,qx,qy,qz]) after the header, got the end "
           "of the file");
    if (rows.size() < 2)
      fail(last_line,
           "expected at least two rows, got " + std::to_string(rows.size()) + " before the end of the file");
    try {
      return relativity::Worldline(std::move(rows), initial);
    } catch (const relativity::WorldlineError& e) {
      throw WorldlineFileError(name_ + ": " + e.what()); // the checks above should have caught it
    }
  }

private:
  std::vector<int> read_columns(const std::string& s, int ln) const {
    std::vector<int> col;
    std::array<bool, kColumns.size()> seen{};
    for (const std::string& name : split(s)) {
      int idx = -1;
      for (size_t k = 0; k < kColumns.size(); ++k)
        if (name == kColumns[k]) idx = int(k);
      if (idx < 0)
        fail(ln, "expected column names from tau,t,x,y,z,ux,uy,uz,qw,qx,qy,qz, got '" + name + "' in '" + s +
                     "'");
      if (seen[size_t(idx)]) fail(ln, "expected each column once, got '" + name + "' twice in '" + s + "'");
      seen[size_t(idx)] = true;
      col.push_back(idx);
    }
    for (size_t k = 0; k < kRequired; ++k)
      if (!seen[k]) fail(ln, std::string("expected a column '") + kColumns[k] + "', got '" + s + "'");
    const int q = int(seen[8]) + int(seen[9]) + int(seen[10]) + int(seen[11]);
    if (q != 0 && q != 4) fail(ln, "expected all of qw,qx,qy,qz or none of them, got '" + s + "'");
    return col;
  }

  relativity::WorldlineRow read_row(const std::string& s, int ln, const std::vector<int>& col) const {
    const std::vector<std::string> f = split(s);
    if (f.size() != col.size())
      fail(ln, "expected " + std::to_string(col.size()) + " comma-separated values, got " +
                   std::to_string(f.size()));
    std::array<double, kColumns.size()> v{};
    for (size_t i = 0; i < f.size(); ++i) {
      const char* name = kColumns[size_t(col[i])];
      const std::string& text = f[i];
      double x = 0.0;
      const auto r = std::from_chars(text.data(), text.data() + text.size(), x);
      if (text.empty() || r.ptr != text.data() + text.size() || r.ec == std::errc::invalid_argument)
        fail(ln, std::string("expected a number in column '") + name + "', got '" + text + "'");
      if (r.ec == std::errc::result_out_of_range)
        fail(ln, std::string("expected a finite double in column '") + name + "', got '" + text +
                     "' (out of range)");
      if (!std::isfinite(x))
        fail(ln, std::string("expected a finite number in column '") + name + "', got '" + text + "'");
      v[size_t(col[i])] = x;
    }
    relativity::WorldlineRow row;
    row.tau = v[0];
    row.event = relativity::FourVector{v[1], {v[2], v[3], v[4]}};
    row.u = {v[5], v[6], v[7]};
    try {
      (void)relativity::Velocity::from_proper_velocity_vector(row.u);
    } catch (const relativity::VelocityError& e) {
      fail(ln, std::string("expected a four-velocity (ux, uy, uz) of rapidity <= 700: ") + e.what());
    }
    if (col.size() > kRequired) {
      const glm::dquat q(v[8], v[9], v[10], v[11]);
      const double len = std::sqrt(glm::dot(q, q));
      if (!(std::abs(len - 1.0) <= 1e-6))
        fail(ln, "expected a unit orientation quaternion (|q| = 1 within 1e-6), got |q| = " + fmt(len));
      row.orientation = q;
    }
    return row;
  }

  std::string name_;
};

} // namespace

relativity::Worldline load_worldline_string(const std::string& text, const std::string& name,
                                            const glm::dquat& initial_orientation) {
  return Reader(name).read(text, initial_orientation);
}

relativity::Worldline load_worldline_file(const std::filesystem::path& file,
                                          const glm::dquat& initial_orientation) {
  std::string sha256;
  return load_worldline_file(file, sha256, initial_orientation);
}

relativity::Worldline load_worldline_file(const std::filesystem::path& file, std::string& sha256,
                                          const glm::dquat& initial_orientation) {
  const std::string name = file.string();
  if (name.empty()) throw WorldlineFileError("cannot open the worldline file: the file name is empty");
  std::string bytes;
  const std::string err = util::read_text_file(file, kMaxInputFileBytes, bytes);
  if (!err.empty()) throw WorldlineFileError(name + ": cannot open the worldline file: " + err);
  sha256 = util::sha256_hex(bytes);
  return load_worldline_string(bytes, name, initial_orientation);
}

} // namespace relray::scene
