// Reading `relray-worldline/1` CSV files (docs/worldlines.md).
//
// The reader is strict: a wrong header or column line, a value that is not a finite
// number, tau not strictly increasing, a spacelike step, a four-velocity that disagrees
// with the events, a non-unit orientation or fewer than two rows each raise
// WorldlineFileError, whose what() is one line: "<file>:<line>: expected ..., got ...".
#pragma once

#include "relray/relativity/worldline.h"
#include "relray/util/message_text.h"

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace relray::scene {

class WorldlineFileError : public std::runtime_error {
public:
  // One printable line of bounded length (message_line): the file's text is echoed.
  explicit WorldlineFileError(const std::string& message) : std::runtime_error(util::message_line(message)) {}
};

// The first line of every worldline file, exactly (trailing spaces aside).
inline constexpr const char* kWorldlineHeader =
    "# relray-worldline/1 units: c = 1, lengths in scene units, tau and t in scene units / c";

// `initial_orientation` (body axes -> S' axes) starts the Fermi-Walker transport when the
// file has no qw, qx, qy, qz columns; it is ignored when it has them.
relativity::Worldline load_worldline_file(const std::filesystem::path& file,
                                          const glm::dquat& initial_orientation = glm::dquat(1.0, 0.0, 0.0,
                                                                                             0.0));
// The same, with the SHA-256 of the bytes that were read (lower-case hex) in `sha256`: a
// sequence records it in every frame, and `--resume` keeps a frame only of the same file.
relativity::Worldline load_worldline_file(const std::filesystem::path& file, std::string& sha256,
                                          const glm::dquat& initial_orientation = glm::dquat(1.0, 0.0, 0.0,
                                                                                             0.0));
// The same from text; `name` stands for the file in messages.
relativity::Worldline load_worldline_string(const std::string& text, const std::string& name,
                                            const glm::dquat& initial_orientation = glm::dquat(1.0, 0.0, 0.0,
                                                                                               0.0));

// The text of a worldline file: the header, `comments` (each line written as "# ..."),
// the column line tau,t,x,y,z,ux,uy,uz (plus qw,qx,qy,qz when every row has an
// orientation) and one line per row, every value in its shortest round-trip form
// (std::to_chars), so that reading the file gives back the same doubles.
std::string format_worldline_file(const std::vector<relativity::WorldlineRow>& rows,
                                  const std::vector<std::string>& comments = {});
// Writes that text to `file` atomically: to a temporary name in the same folder, read back
// with load_worldline_string (so no file the reader refuses is ever written), then renamed
// over `file`. Throws WorldlineFileError naming the file; on any error neither `file` nor
// the temporary name is left behind (an existing `file` is untouched).
void write_worldline_file(const std::filesystem::path& file,
                          const std::vector<relativity::WorldlineRow>& rows,
                          const std::vector<std::string>& comments = {});

} // namespace relray::scene
