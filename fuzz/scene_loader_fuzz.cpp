// libFuzzer target: the scene loader, --set overrides included (issue 13 item 3).
//
// Input: leading lines "--set path=value" (at most 8) are overrides, as `relray --set`
// passes them; the rest is the scene text. The loader may only accept the scene or throw
// SceneError with a one-line message; an accepted scene must also describe itself
// (`relray info`) without trouble.
#include "fuzz_check.h"
#include "relray/scene/scene_loader.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> overrides;
  while (overrides.size() < 8 && text.rfind("--set ", 0) == 0) {
    const std::size_t nl = text.find('\n');
    overrides.push_back(text.substr(6, nl == std::string::npos ? std::string::npos : nl - 6));
    text = nl == std::string::npos ? std::string() : text.substr(nl + 1);
  }
  try {
    const relray::scene::Scene sc =
        relray::scene::load_scene_string(text, "fuzz.json", "/nonexistent", overrides);
    const std::string d = relray::scene::describe_scene(sc);
    if (d.empty()) std::abort();
  } catch (const relray::scene::SceneError& e) {
    relray::fuzz::check_message(e.what());
  }
  return 0;
}
