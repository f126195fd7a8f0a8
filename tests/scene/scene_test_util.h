// Helpers shared by the scene loader tests.
#pragma once

#include "relray/scene/scene_loader.h"
#include "relray/spectral/spectrum.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace relray::scene::test {

using Json = nlohmann::json;

// RELRAY_TEST_TMP/scene, created on first use.
inline std::filesystem::path temp_dir() {
  const std::filesystem::path dir = std::filesystem::path(RELRAY_TEST_TMP) / "scene";
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::filesystem::path write_file(const std::string& name, const std::string& text) {
  const std::filesystem::path p = temp_dir() / name;
  std::ofstream out(p, std::ios::binary);
  out << text;
  return p;
}

// The smallest valid scene, as a base for tests that change one thing.
inline Json minimal_scene() {
  return Json::parse(R"({
    "format": "relray-scene/1",
    "camera": { "resolution": [32, 24] },
    "materials": { "white": { "type": "lambert", "reflectance": 0.8 } },
    "objects": [ { "type": "sphere", "center": [0, 0, 5], "radius": 1, "material": "white" } ]
  })");
}

// What a SpectrumDesc holds, for assertions: the kind of spectrum the loader built
// ("constant", "planck", "rayleigh_jeans", "lines", or "other"), its temperature (Planck
// and Rayleigh-Jeans, else NaN) and its constant value (grey, else NaN).
inline std::string kind_of(const SpectrumDesc& d) {
  if (d.is_lines()) return "lines";
  if (dynamic_cast<const spectral::ConstantSpectrum*>(d.smooth.get())) return "constant";
  if (dynamic_cast<const spectral::PlanckSpectrum*>(d.smooth.get())) return "planck";
  if (dynamic_cast<const spectral::RayleighJeansSpectrum*>(d.smooth.get())) return "rayleigh_jeans";
  return "other";
}
inline double temperature_of(const SpectrumDesc& d) {
  if (const auto* p = dynamic_cast<const spectral::PlanckSpectrum*>(d.smooth.get())) return p->temperature();
  if (const auto* r = dynamic_cast<const spectral::RayleighJeansSpectrum*>(d.smooth.get()))
    return r->temperature();
  return std::nan("");
}
inline double value_of(const SpectrumDesc& d) {
  return d.smooth ? d.smooth->constant_value().value_or(std::nan("")) : std::nan("");
}

inline Scene load(const Json& j, const std::vector<std::string>& overrides = {}) {
  return load_scene_string(j.dump(), "test.json", "/scenes", overrides);
}

// The message of the SceneError that loading `text` raises ("" if it loads).
inline std::string error_of_text(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    load_scene_string(text, "test.json", "/scenes", overrides);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

inline std::string error_of(const Json& j, const std::vector<std::string>& overrides = {}) {
  return error_of_text(j.dump(2), overrides);
}

// Every message starts with the file and the JSON path, then says what was expected.
#define EXPECT_SCENE_ERROR(message, path, hint)                                                              \
  do {                                                                                                       \
    const std::string msg_ = (message);                                                                      \
    EXPECT_EQ(msg_.rfind(std::string("test.json: ") + (path) + ": ", 0), 0u) << "message: " << msg_;         \
    EXPECT_NE(msg_.find(hint), std::string::npos) << "message: " << msg_ << "\nexpected hint: " << (hint);   \
  } while (0)

} // namespace relray::scene::test
