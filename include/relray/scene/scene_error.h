// The loader's error: its message names the file, the JSON path and what was expected.
#pragma once

#include "relray/util/message_text.h"

#include <stdexcept>
#include <string>

namespace relray::scene {

class SceneError : public std::runtime_error {
public:
  // The message is made one printable line of bounded length (message_line): it can hold
  // strings from the scene file and the command line.
  explicit SceneError(const std::string& message) : std::runtime_error(util::message_line(message)) {}
};

} // namespace relray::scene
