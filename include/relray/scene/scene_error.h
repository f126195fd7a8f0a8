// The loader's error: its message names the file, the JSON path and what was expected.
#pragma once

#include <stdexcept>

namespace relray::scene {

class SceneError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

} // namespace relray::scene
