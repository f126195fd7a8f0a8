// SHA-256 (FIPS 180-4) of a byte string, for the scene file hash stored in the output
// metadata. Self-contained so that the scene module needs no crypto library.
#pragma once

#include <string>
#include <string_view>

namespace relray::scene {

// Lower-case hexadecimal digest (64 characters) of `bytes`.
std::string sha256_hex(std::string_view bytes);

} // namespace relray::scene
