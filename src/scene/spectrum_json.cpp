// A standalone spectrum through the scene loader's parser (spectrum_parser.cpp), so that
// `relray spectrum` accepts exactly the forms and bounds a scene file does.
#include "relray/scene/spectrum_json.h"

#include "relray/scene/limits.h"
#include "relray/scene/scene_error.h"
#include "relray/util/text_file.h"
#include "sections.h"
#include "json/json_text.h"

#include <functional>

namespace relray::scene {

namespace {

SpectrumDesc guarded(const std::string& name, const std::function<SpectrumDesc()>& f) {
  try {
    return f();
  } catch (const SceneError&) {
    throw;
  } catch (const detail::Json::exception& e) {
    throw SceneError(name + ": internal error while reading the spectrum: " + e.what());
  } catch (const std::filesystem::filesystem_error& e) {
    throw SceneError(name + ": " + e.what());
  }
}

} // namespace

SpectrumDesc parse_spectrum_json(const std::string& json_text, const std::string& source,
                                 const std::filesystem::path& base_dir, SpectrumRole role) {
  return guarded(source, [&] {
    const detail::Json root = detail::parse_json_text(json_text, source);
    const detail::Context ctx(source, {}, base_dir);
    return detail::parse_spectrum(ctx, root, "",
                                  role == SpectrumRole::Reflectance ? detail::SpectrumUse::Reflectance
                                                                    : detail::SpectrumUse::Emission);
  });
}

SpectrumDesc load_spectrum_json_file(const std::filesystem::path& file, SpectrumRole role) {
  const std::string name = file.string();
  if (name.empty()) throw SceneError("cannot open the spectrum file: the file name is empty");
  std::string bytes;
  const std::string err = util::read_text_file(file, kMaxInputFileBytes, bytes);
  if (!err.empty()) throw SceneError(name + ": cannot open the spectrum file: " + err);
  return parse_spectrum_json(bytes, name, file.parent_path(), role);
}

} // namespace relray::scene
