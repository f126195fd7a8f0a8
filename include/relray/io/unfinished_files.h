// Files that are being written right now, so that a process killed by a second Ctrl-C or
// SIGTERM can still leave no temporary file behind (docs/outputs.md, "Interrupting").
#pragma once

namespace relray::io {

// Removes every temporary file that a writer has created and not yet renamed into place
// or removed. Async-signal-safe (only unlink(2) and lock-free atomics): meant for a signal
// handler that is about to _exit().
void remove_unfinished_files() noexcept;

} // namespace relray::io
