// Text that goes into a one-line error message. Scene files, worldline files, --set values
// and file names can hold anything: control characters (a carriage return or a terminal
// escape would rewrite the user's screen), bytes that are not UTF-8, and strings of any
// length. Every error relray prints passes through message_line(), so that it stays one
// readable line of bounded length whatever the input held.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace relray::util {

// `s` with every byte that is not printable escaped: \n, \r, \t, \xNN for the other C0
// controls, DEL and bytes that are not part of valid UTF-8, \u{NN} for the C1 controls
// (U+0080 to U+009F). Valid UTF-8 text, non-ASCII included, is kept as it is.
std::string printable(std::string_view s);

// At most `max_bytes` of `s`, cut at a UTF-8 character boundary, with "..." appended when
// anything was cut (the result is then at most max_bytes + 3 bytes).
std::string clip_utf8(std::string_view s, std::size_t max_bytes);

// The text of a one-line error: printable(), every quoted part ("..." or '...') longer than
// `max_quoted` bytes clipped, and the whole at most about `max_total` bytes (the middle
// replaced by "[... N bytes ...]", keeping the start, which names the file and the path,
// and the end, which says what was expected).
std::string message_line(std::string_view s, std::size_t max_quoted = 80, std::size_t max_total = 1000);

} // namespace relray::util
