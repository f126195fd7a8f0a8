// The scene's named choices as enums: strings are read once, at the loader, and
// everything downstream compares enums (docs/scene-format.md). Each list here is the one
// place its names are written.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace relray::scene {

// render.spectral.method: "auto" evaluates the quadrature through each spectrum's exact
// closed form where one exists; "exact" (alias "quadrature") is direct quadrature.
enum class SpectralMethod { Auto, Exact };
const char* to_string(SpectralMethod m);

// render.observer: the CIE standard observer whose colour-matching functions the render
// integrates against (docs/physics.md section 4).
enum class ColourObserver { Cie1931_2deg, Cie1964_10deg };
const char* to_string(ColourObserver o);

// output.colorspace: the RGB space of the EXR (docs/outputs.md).
enum class OutputColourSpace { Rec709, AcesCg };
const char* to_string(OutputColourSpace c);

// output.compression: the EXR's compression (OpenEXR's methods of the same names).
// Dwaa and Dwab are lossy (preview outputs only, docs/outputs.md); the rest are lossless.
enum class ExrCompression { None, Rle, Zips, Zip, Piz, Dwaa, Dwab };
const std::vector<ExrCompression>& all_compressions();
const char* to_string(ExrCompression c);
std::optional<ExrCompression> compression_from_string(const std::string& name);
inline bool is_lossy(ExrCompression c) { return c == ExrCompression::Dwaa || c == ExrCompression::Dwab; }

// output.aovs keys, in the order of their EXR channels (render/film.cpp has the table of
// channels, units and meanings per AOV). CryptoObject and CryptoMaterial are Cryptomatte
// layers (render/cryptomatte.h), output.cryptomatte_depth ranks each.
enum class Aov {
  Doppler,
  LogDoppler,
  Depth,
  WorldDirection,
  Normal,
  ObjectId,
  MaterialId,
  Stderr,
  SampleStderr,
  CryptoObject,
  CryptoMaterial
};
inline bool is_cryptomatte(Aov a) { return a == Aov::CryptoObject || a == Aov::CryptoMaterial; }
const std::vector<Aov>& all_aovs();
const char* to_string(Aov a);
std::optional<Aov> aov_from_string(const std::string& key);

} // namespace relray::scene
