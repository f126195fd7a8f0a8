#include "relray/scene/choices.h"

namespace relray::scene {

const char* to_string(SpectralMethod m) { return m == SpectralMethod::Auto ? "auto" : "exact"; }

const char* to_string(ColourObserver o) {
  return o == ColourObserver::Cie1931_2deg ? "cie1931_2deg" : "cie1964_10deg";
}

const char* to_string(OutputColourSpace c) { return c == OutputColourSpace::Rec709 ? "rec709" : "acescg"; }

const std::vector<ExrCompression>& all_compressions() {
  static const std::vector<ExrCompression> all = {
      ExrCompression::None, ExrCompression::Rle,  ExrCompression::Zips, ExrCompression::Zip,
      ExrCompression::Piz,  ExrCompression::Dwaa, ExrCompression::Dwab};
  return all;
}

const char* to_string(ExrCompression c) {
  switch (c) {
  case ExrCompression::None:
    return "none";
  case ExrCompression::Rle:
    return "rle";
  case ExrCompression::Zips:
    return "zips";
  case ExrCompression::Zip:
    return "zip";
  case ExrCompression::Piz:
    return "piz";
  case ExrCompression::Dwaa:
    return "dwaa";
  case ExrCompression::Dwab:
    return "dwab";
  }
  return "?";
}

std::optional<ExrCompression> compression_from_string(const std::string& name) {
  for (ExrCompression c : all_compressions())
    if (name == to_string(c)) return c;
  return std::nullopt;
}

const std::vector<Aov>& all_aovs() {
  static const std::vector<Aov> all = {
      Aov::Doppler,  Aov::LogDoppler, Aov::Depth,  Aov::WorldDirection, Aov::Normal,
      Aov::ObjectId, Aov::MaterialId, Aov::Stderr, Aov::SampleStderr, Aov::CryptoObject,   Aov::CryptoMaterial};
  return all;
}

const char* to_string(Aov a) {
  switch (a) {
  case Aov::Doppler:
    return "doppler";
  case Aov::LogDoppler:
    return "log_doppler";
  case Aov::Depth:
    return "depth";
  case Aov::WorldDirection:
    return "world_direction";
  case Aov::Normal:
    return "normal";
  case Aov::ObjectId:
    return "object_id";
  case Aov::MaterialId:
    return "material_id";
  case Aov::Stderr:
    return "stderr";
  case Aov::SampleStderr:
    return "sample_stderr";
  case Aov::CryptoObject:
    return "cryptomatte_object";
  case Aov::CryptoMaterial:
    return "cryptomatte_material";
  }
  return "?";
}

std::optional<Aov> aov_from_string(const std::string& key) {
  for (Aov a : all_aovs())
    if (key == to_string(a)) return a;
  return std::nullopt;
}

} // namespace relray::scene
