#include "interrupt.h"

#include "relray/util/atomic_file.h"
#include "relray/util/message_text.h"

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <unistd.h>

namespace relray::cli {

namespace {

std::atomic<render::FrameControl*> g_control{nullptr};
volatile std::sig_atomic_t g_signal = 0;
static_assert(std::atomic<render::FrameControl*>::is_always_lock_free);

// Only async-signal-safe work: lock-free atomic stores, unlink(2) (inside
// remove_unfinished_files), write(2) and _exit(2).
extern "C" void on_signal(int sig) {
  if (g_signal != 0) {
    util::remove_unfinished_files();
    const char msg[] = "\nrelray: interrupted again: stopped at once, nothing written\n";
    [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, msg, sizeof msg - 1);
    ::_exit(128 + sig);
  }
  g_signal = sig;
  if (render::FrameControl* c = g_control.load()) c->stop.store(true);
}

} // namespace

void watch_interrupts(render::FrameControl* control) {
  static bool installed = false;
  g_control.store(control);
  if (control && g_signal != 0) control->stop.store(true); // a signal came between frames
  if (installed) return;
  installed = true;
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART; // a write under way goes on; the flag is read after it
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int interrupt_signal() { return int(g_signal); }

std::string signal_name(int sig) {
  if (sig == SIGINT) return "SIGINT";
  if (sig == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(sig);
}

} // namespace relray::cli

#include "relray/io/exr.h"
#include "relray/render/renderer.h"

namespace relray::cli {

void write_render(const render::RenderResult& r, const std::filesystem::path& exr,
                  const io::WriteOptions& write, const std::filesystem::path& spectral_exr) {
  // Both files are complete before either is renamed, the RGB one last: its presence
  // means the pair was written (--resume and schedulers look at it).
  if (r.spectral)
    io::write_exrs({{&*r.spectral, spectral_exr}, {&r.image, exr}}, write);
  else
    io::write_exr(r.image, exr, write);
}

int finish_interrupted(render::RenderResult& r, const std::filesystem::path& exr, bool discard,
                       const io::WriteOptions& write, const std::filesystem::path& spectral_exr) {
  const int sig = interrupt_signal();
  const std::string name = signal_name(sig);
  const render::RenderStats& st = r.stats;
  const std::string counts = std::to_string(st.pixels_rendered) + " of " + std::to_string(st.pixels_total) +
                             " pixels with all their samples";
  if (!st.partial()) {
    // The signal came after the last tile: the image is complete, and so is its file.
    write_render(r, exr, write, spectral_exr);
    std::fprintf(stderr,
                 "relray: interrupted (%s) after the render had finished: wrote the complete image -> %s\n",
                 name.c_str(), util::printable(exr.string()).c_str());
  } else if (discard || std::all_of(st.samples_reached.begin(), st.samples_reached.end(),
                                    [](std::uint32_t n) { return n == 0; })) {
    std::fprintf(stderr, "relray: interrupted (%s): %s rendered, nothing written%s\n", name.c_str(),
                 counts.c_str(), discard ? " (--on-interrupt discard)" : "");
  } else {
    r.image.attributes.push_back(render::Attribute::str("relray:interrupted_by", name));
    if (r.spectral) {
      r.spectral->attributes.push_back(render::Attribute::str("relray:interrupted_by", name));
    }
    write_render(r, exr, write, spectral_exr);
    std::fprintf(stderr,
                 "relray: interrupted (%s): wrote what was finished (%s; channel spp gives each pixel's), "
                 "marked partial (relray:partial) -> %s\n",
                 name.c_str(), counts.c_str(), util::printable(exr.string()).c_str());
  }
  return 128 + sig;
}

} // namespace relray::cli
