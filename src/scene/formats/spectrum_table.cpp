#include "relray/scene/formats/spectrum_table.h"

#include "csv_text.h"
#include "relray/util/text_file.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace relray::scene {

namespace {

std::string g10(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

bool number(const std::string& text, double& v) {
  const std::string c = detail::trim_csv(text);
  const auto r = std::from_chars(c.data(), c.data() + c.size(), v);
  return !c.empty() && r.ec == std::errc() && r.ptr == c.data() + c.size();
}

} // namespace

SpectrumTable parse_spectrum_table(const std::string& text, const std::string& name, double max_value) {
  SpectrumTable t;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  bool first = true;
  auto fail = [&](const std::string& what) {
    throw SpectrumTableError(name + ":" + std::to_string(n) + ": " + what);
  };
  constexpr size_t kMaxRows = 100000;
  while (std::getline(in, line)) {
    ++n;
    const std::string l = detail::trim_csv(line);
    if (l.empty() || l[0] == '#') continue;
    const size_t comma = l.find(',');
    double a = 0.0, b = 0.0;
    const bool two = comma != std::string::npos && l.find(',', comma + 1) == std::string::npos;
    const bool numeric = two && number(l.substr(0, comma), a) && number(l.substr(comma + 1), b);
    // The first line is the column names when it has a letter (not a row of numbers).
    const bool letters =
        std::any_of(l.begin(), l.end(), [](char c) { return std::isalpha((unsigned char)c); });
    if (first && !numeric && letters) {
      first = false;
      continue;
    }
    first = false;
    // A line that is not a row of this table (the file may be anything: a wrong path such
    // as a system file) is described, and only a short token of it is shown.
    const auto token = [](const std::string& t) {
      return "'" + util::printable(util::clip_utf8(t, 12)) + "'";
    };
    if (!two)
      fail("expected two values, wavelength_nm,value; got a line of " +
           std::to_string(1 + std::count(l.begin(), l.end(), ',')) +
           " comma-separated field(s) (not shown: is the file a spectrum table?)");
    if (!numeric) {
      const std::string wl = detail::trim_csv(l.substr(0, comma));
      fail("expected two numbers, wavelength_nm,value; got " +
           (number(wl, a) ? token(detail::trim_csv(l.substr(comma + 1))) + " as the value"
                          : token(wl) + " as the wavelength"));
    }
    if (!std::isfinite(a) || !(a > 0.0))
      fail("expected a finite wavelength > 0 nm, got " +
           detail::shown_csv(detail::trim_csv(l.substr(0, comma))));
    if (!t.nm.empty() && !(a > t.nm.back()))
      fail("expected wavelengths strictly increasing, got " +
           detail::shown_csv(detail::trim_csv(l.substr(0, comma))) + " after " +
           detail::shown_csv(g10(t.nm.back())));
    if (!std::isfinite(b) || !(b >= 0.0) || b > max_value)
      fail(std::string("expected a finite value ") +
           (max_value == 1.0 ? "in [0, 1] (a reflectance)" : ">= 0") + ", got " +
           detail::shown_csv(detail::trim_csv(l.substr(comma + 1))));
    if (t.nm.size() == kMaxRows) fail("expected at most 100000 rows");
    t.nm.push_back(a);
    t.values.push_back(b);
  }
  if (t.nm.size() < 2) {
    n = std::max(n, 1);
    fail("expected at least two rows of wavelength_nm,value; got " + std::to_string(t.nm.size()));
  }
  return t;
}

SpectrumTable load_spectrum_table_file(const std::filesystem::path& file, double max_value) {
  std::string bytes;
  const std::string err = util::read_text_file(file, 64u << 20, bytes);
  if (!err.empty()) throw SpectrumTableError(file.string() + ": cannot read the spectrum table: " + err);
  return parse_spectrum_table(bytes, file.string(), max_value);
}

} // namespace relray::scene
