// Writing `relray-worldline/1` CSV files (worldline_file.h; docs/worldlines.md).
#include "relray/relativity/acceleration_profile.h"
#include "relray/scene/formats/worldline_file.h"
#include "relray/scene/limits.h"
#include "relray/util/atomic_file.h"
#include "relray/util/memory_limit.h"

#include <charconv>
#include <cstring>
#include <fstream>
#include <system_error>
#include <unistd.h>

namespace relray::scene {

namespace {

// The generator's row limit is what the reader's file limit holds: rows of at most 300
// bytes (12 doubles of at most 24 characters, commas, a newline) and 4 KiB of the rest.
static_assert(std::uint64_t(relativity::kMaxProfileRows) * 300 + 4096 <= kMaxInputFileBytes);

// Shortest text that reads back as the same double (std::to_chars without a precision).
void put(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

} // namespace

std::string format_worldline_file(const std::vector<relativity::WorldlineRow>& rows,
                                  const std::vector<std::string>& comments) {
  bool with_q = !rows.empty();
  for (const auto& r : rows)
    with_q = with_q && r.orientation.has_value();
  std::string out = std::string(kWorldlineHeader) + "\n";
  for (const std::string& c : comments) {
    // One comment line per entry: a line break inside would start a row.
    std::string line = c;
    for (char& ch : line)
      if (ch == '\n' || ch == '\r') ch = ' ';
    out += "# " + line + "\n";
  }
  out += with_q ? "tau,t,x,y,z,ux,uy,uz,qw,qx,qy,qz\n" : "tau,t,x,y,z,ux,uy,uz\n";
  for (const auto& r : rows) {
    const double v[8] = {r.tau, r.event.t, r.event.x.x, r.event.x.y, r.event.x.z, r.u.x, r.u.y, r.u.z};
    for (int i = 0; i < 8; ++i) {
      if (i) out += ',';
      put(out, v[i]);
    }
    if (with_q) {
      const glm::dquat& q = *r.orientation;
      for (double c : {q.w, q.x, q.y, q.z}) {
        out += ',';
        put(out, c);
      }
    }
    out += '\n';
  }
  return out;
}

void write_worldline_file(const std::filesystem::path& file,
                          const std::vector<relativity::WorldlineRow>& rows,
                          const std::vector<std::string>& comments) {
  const std::string name = file.string();
  const std::string text = format_worldline_file(rows, comments);
  // relray's readers take at most kMaxInputFileBytes: a larger file would be written only
  // to be refused by `relray render --worldline`.
  if (text.size() > kMaxInputFileBytes)
    throw WorldlineFileError(name + ": refusing to write a worldline file of " +
                             util::format_bytes(text.size()) + " (" + std::to_string(rows.size()) +
                             " rows): relray reads at most " + util::format_bytes(kMaxInputFileBytes));
  // The reader's verdict first, on the exact text: a file relray would refuse is not written.
  try {
    (void)load_worldline_string(text, name);
  } catch (const WorldlineFileError& e) {
    throw WorldlineFileError(std::string("refusing to write a worldline file the reader rejects: ") +
                             e.what());
  }
  try {
    util::write_text_file(file, text);
  } catch (const util::FileError& e) {
    throw WorldlineFileError(e.what());
  }
}

} // namespace relray::scene
