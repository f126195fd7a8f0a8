// Text stored compressed in a metadata string (the scene JSON of a large scene in the EXR
// header, docs/outputs.md): a zlib stream (RFC 1950, deflate at level 9) written as
// base64 (RFC 4648, standard alphabet, '=' padding, no line breaks). Decode with, e.g.,
// python3 -c "import base64,zlib,sys; print(zlib.decompress(base64.b64decode(sys.argv[1])).decode())" TEXT
#pragma once

#include <string>
#include <string_view>

namespace relray::util {

std::string deflate_base64(std::string_view text);

// The inverse; throws std::runtime_error for text that is not such a stream.
std::string inflate_base64(std::string_view encoded);

} // namespace relray::util
