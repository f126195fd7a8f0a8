// Reading spectrum tables: CSV files of (wavelength in nm, value) rows for the scene's
// {"table": {"file": ...}} spectra (docs/scene-format.md, "Spectra").
//
// Format: an optional first line of column names (any text that is not two numbers, such
// as `wavelength_nm,value`), then rows `nm,value`; blank lines and lines starting with #
// are skipped. Wavelengths finite, > 0 and strictly increasing; values finite, >= 0 (and
// <= 1 for a reflectance); at least two rows. Problems raise SpectrumTableError, one line:
// "<file>:<line>: expected ..., got ...".
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace relray::scene {

class SpectrumTableError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

struct SpectrumTable {
  std::vector<double> nm, values;
};

// `max_value`: 1 for reflectances, infinity otherwise.
SpectrumTable parse_spectrum_table(const std::string& text, const std::string& name, double max_value);
SpectrumTable load_spectrum_table_file(const std::filesystem::path& file, double max_value);

} // namespace relray::scene
