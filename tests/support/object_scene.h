// A scene of the given objects (a JSON array) with one grey Lambert material "m", for
// the geometry tests: the real loader, so that the objects are checked as a user's are.
#pragma once

#include "relray/scene/scene_loader.h"

#include <string>

namespace relray_test {

inline relray::scene::Scene object_scene(const std::string& objects, const std::string& name) {
  return relray::scene::load_scene_string(
      R"({ "format": "relray-scene/1", "camera": { "resolution": [4, 4] },
    "materials": { "m": { "type": "lambert", "reflectance": 0.5 } }, "objects": )" +
          objects + " }",
      name, ".");
}

// Planes hit, missed and grazed, a sphere, a box and a triangle mesh: the geometry tests'
// mixed scene (the floor y = 0, a tilted plane near z = 30, the rest in front of z = 0).
inline constexpr const char* kMixedObjects = R"([
  { "type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "m" },
  { "type": "plane", "point": [0, 0, 30], "normal": [0.1, 0, -1], "material": "m" },
  { "type": "sphere", "center": [0, 1, 7], "radius": 1, "material": "m" },
  { "type": "box", "min": [2, 0, 5], "max": [4, 2, 7], "material": "m" },
  { "type": "mesh", "vertices": [[-4, 0, 3], [-2, 0, 3], [-3, 3, 4]], "triangles": [[0, 1, 2]], "material": "m" }
])";

} // namespace relray_test
