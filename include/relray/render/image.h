// A rendered image: named float32 channels and typed metadata attributes, ready for io
// to write. Kept free of any image library so that io is the only OpenEXR/OIIO user.
#pragma once

#include <string>
#include <vector>

namespace relray::render {

struct Channel {
  std::string name;        // e.g. "R", "A", "doppler.D", "Z", "N.X"
  std::vector<float> data; // width * height values, row-major from the top-left pixel
  // Ids (object, material) are whole numbers held exactly in float32 (<= 2^24, the
  // largest range where every integer is a float32); io writes them as FLOAT channels,
  // which every reader takes as the numbers they hold (docs/outputs.md), and refuses
  // lossy compression or HALF for them.
  bool integer = false;
  // The values fit half float without losing what they mean (unit vectors): io writes it
  // as HALF when asked (output.half_aovs); otherwise FLOAT.
  bool half_ok = false;
};

// A metadata attribute, typed as it is written to the EXR header (io/exr.h):
// String, Int (32-bit in EXR), Double, Float, FloatVector, V3d (3 doubles) and M44d (16
// doubles, row-major as Imath's M44d: m[i][j] = dv[4 i + j]). A FloatVector named
// "chromaticities" with 8 entries (red, green, blue, white x and y) is written as the
// standard chromaticities attribute, and an Int named "envmap" as the standard envmap
// attribute (0 = latlong, 1 = cube: the values of OpenEXR's Imf::Envmap).
struct Attribute {
  enum class Type { String, Int, Double, Float, FloatVector, V3d, M44d };
  std::string name;
  Type type = Type::String;
  std::string s;
  long long i = 0;
  double d = 0.0; // Double and Float
  std::vector<float> v;
  std::vector<double> dv; // V3d and M44d
  static Attribute str(std::string n, std::string value) {
    return {std::move(n), Type::String, std::move(value), 0, 0.0, {}, {}};
  }
  static Attribute integer(std::string n, long long value) {
    return {std::move(n), Type::Int, {}, value, 0.0, {}, {}};
  }
  static Attribute real(std::string n, double value) {
    return {std::move(n), Type::Double, {}, 0, value, {}, {}};
  }
  static Attribute float32(std::string n, float value) {
    return {std::move(n), Type::Float, {}, 0, double(value), {}, {}};
  }
  static Attribute floats(std::string n, std::vector<float> value) {
    return {std::move(n), Type::FloatVector, {}, 0, 0.0, std::move(value), {}};
  }
  static Attribute v3d(std::string n, double x, double y, double z) {
    return {std::move(n), Type::V3d, {}, 0, 0.0, {}, {x, y, z}};
  }
  // `m` row-major, 16 entries.
  static Attribute m44d(std::string n, std::vector<double> m) {
    return {std::move(n), Type::M44d, {}, 0, 0.0, {}, std::move(m)};
  }
};

struct Image {
  int width = 0, height = 0;
  std::vector<Channel> channels;
  std::vector<Attribute> attributes;
  const Channel* find(const std::string& name) const {
    for (const Channel& c : channels)
      if (c.name == name) return &c;
    return nullptr;
  }
  const Attribute* attribute(const std::string& name) const {
    for (const Attribute& a : attributes)
      if (a.name == name) return &a;
    return nullptr;
  }
};

} // namespace relray::render
