// The file form of RgbToSpectrumTable (rgb_upsampling.h; data/SOURCES.md describes the
// shipped copy). Layout, all little-endian:
//   0  char[8]  magic "RLRYRGBT"
//   8  uint32   version (1)
//  12  uint32   resolution R (32)
//  16  float64  first wavelength of the normalised t = (lambda - first) / span, nm (360)
//  24  float64  span, nm (470)
//  32  float64  3 R^3 cells [block][z][y][x] of 3 coefficients (a, b, c) in t
// Doubles bit for bit, so a loaded table equals the fitted one exactly. The header's
// normalisation is checked against the fit's (rgb_fit.h): coefficients fitted in another t
// would give other spectra.
#include "relray/spectral/rgb_upsampling.h"

#include "rgb_fit.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

namespace relray::spectral {

namespace {

constexpr char kMagic[8] = {'R', 'L', 'R', 'Y', 'R', 'G', 'B', 'T'};
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kHeaderBytes = 32;
constexpr std::size_t kCells = std::size_t(3) * RgbToSpectrumTable::kResolution *
                               RgbToSpectrumTable::kResolution * RgbToSpectrumTable::kResolution;
constexpr std::size_t kFileBytes = kHeaderBytes + kCells * 3 * 8;

void put_u64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i)
    out.push_back(char((v >> (8 * i)) & 0xff));
}
void put_u32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i)
    out.push_back(char((v >> (8 * i)) & 0xff));
}
void put_f64(std::string& out, double d) {
  std::uint64_t v;
  std::memcpy(&v, &d, 8);
  put_u64(out, v);
}
std::uint64_t get_u(const std::string& in, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i)
    v |= std::uint64_t(static_cast<unsigned char>(in[at + std::size_t(i)])) << (8 * i);
  return v;
}
double get_f64(const std::string& in, std::size_t at) {
  const std::uint64_t v = get_u(in, at, 8);
  double d;
  std::memcpy(&d, &v, 8);
  return d;
}

} // namespace

void RgbToSpectrumTable::save(const std::filesystem::path& file) const {
  std::string out;
  out.reserve(kFileBytes);
  out.append(kMagic, sizeof kMagic);
  put_u32(out, kVersion);
  put_u32(out, kResolution);
  put_f64(out, detail::kFitFirstNm);
  put_f64(out, detail::kFitSpanNm);
  for (const std::array<double, 3>& c : coefficients_)
    for (double v : c)
      put_f64(out, v);
  std::ofstream f(file, std::ios::binary | std::ios::trunc);
  f.write(out.data(), std::streamsize(out.size()));
  f.close();
  if (!f) throw std::runtime_error(file.string() + ": cannot write the RGB upsampling table");
}

RgbToSpectrumTable RgbToSpectrumTable::load(const std::filesystem::path& file) {
  const std::string what = file.string() + ": not a valid RGB upsampling table (";
  std::ifstream f(file, std::ios::binary);
  if (!f) throw std::runtime_error(file.string() + ": cannot open the RGB upsampling table");
  // In one read, not byte by byte through stream iterators (which cost ~12 ms of a short
  // render's CPU for the 2.4 MB file).
  std::string in;
  f.seekg(0, std::ios::end);
  const std::streamoff size = f.tellg();
  f.seekg(0, std::ios::beg);
  if (size < 0 || !f) throw std::runtime_error(file.string() + ": cannot read the RGB upsampling table");
  in.resize(std::size_t(size));
  if (!f.read(in.data(), size))
    throw std::runtime_error(file.string() + ": cannot read the RGB upsampling table");
  if (in.size() != kFileBytes)
    throw std::runtime_error(what + std::to_string(in.size()) + " bytes, expected " +
                             std::to_string(kFileBytes) +
                             "; regenerate it with make_rgb_table, data/SOURCES.md)");
  if (std::memcmp(in.data(), kMagic, sizeof kMagic) != 0) throw std::runtime_error(what + "bad magic)");
  if (get_u(in, 8, 4) != kVersion)
    throw std::runtime_error(what + "version " + std::to_string(get_u(in, 8, 4)) + ", expected 1)");
  if (get_u(in, 12, 4) != std::uint64_t(kResolution))
    throw std::runtime_error(what + "resolution " + std::to_string(get_u(in, 12, 4)) + ", expected " +
                             std::to_string(kResolution) + ")");
  if (get_f64(in, 16) != detail::kFitFirstNm || get_f64(in, 24) != detail::kFitSpanNm)
    throw std::runtime_error(what + "wavelength normalisation is not t = (lambda - 360 nm) / 470 nm)");
  RgbToSpectrumTable t;
  std::size_t at = kHeaderBytes;
  for (std::size_t i = 0; i < kCells; ++i)
    for (int k = 0; k < 3; ++k, at += 8) {
      const double v = get_f64(in, at);
      if (!std::isfinite(v))
        throw std::runtime_error(what + "coefficient " + std::to_string(3 * i + std::size_t(k)) +
                                 " is not finite)");
      t.coefficients_[i][std::size_t(k)] = v;
    }
  return t;
}

} // namespace relray::spectral
