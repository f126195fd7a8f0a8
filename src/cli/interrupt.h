// Ctrl-C and SIGTERM during a render (docs/outputs.md, "Interrupting a render"). The
// first signal asks the render to stop: no new tile starts, and relray writes what is
// finished as an EXR marked partial (or nothing, with --on-interrupt discard) and exits
// with 128 + the signal number. A second signal ends the process at once, after removing
// any temporary file a writer had open, so that not even then is a partial file or a
// temporary file left behind.
#pragma once

#include "relray/io/exr.h"
#include "relray/render/render_frame.h"

#include <filesystem>
#include <string>

namespace relray::cli {

// Installs the handlers for SIGINT and SIGTERM; `control` is the frame being rendered
// (nullptr between frames). May be called again to point at another frame.
void watch_interrupts(render::FrameControl* control);
// 0, or the first of SIGINT/SIGTERM received.
int interrupt_signal();
// "SIGINT", "SIGTERM".
std::string signal_name(int sig);

} // namespace relray::cli

namespace relray::render {
struct RenderResult;
}

namespace relray::cli {

// Writes a render's EXR, and its spectral EXR where it has one, as one set
// (io::write_exrs: both complete before either is renamed, the RGB EXR last).
void write_render(const render::RenderResult& result, const std::filesystem::path& exr,
                  const io::WriteOptions& write, const std::filesystem::path& spectral_exr = {});

// After a render that a signal interrupted (interrupt_signal() != 0): writes the finished
// part to `exr` marked partial, unless `discard` or nothing was finished, prints one line
// saying what was done and returns the exit code, 128 + the signal. The spectral image,
// where the render has one, goes to `spectral_exr` the same way.
int finish_interrupted(render::RenderResult& result, const std::filesystem::path& exr, bool discard,
                       const io::WriteOptions& write, const std::filesystem::path& spectral_exr = {});

} // namespace relray::cli
