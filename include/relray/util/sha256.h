// SHA-256 (FIPS 180-4) of a byte string, for the scene file hash stored in the output
// metadata and the digests of long arrays in the header's compact scene. Computed by
// OpenSSL's libcrypto (EVP), which uses the CPU's SHA instructions where there are any.
#pragma once

#include <memory>
#include <string>
#include <string_view>

namespace relray::util {

// Lower-case hexadecimal digest (64 characters) of `bytes`.
std::string sha256_hex(std::string_view bytes);

// The same digest computed piecewise: update() with consecutive parts of the message, then
// hex() once. Movable, not copyable.
class Sha256 {
public:
  Sha256();
  ~Sha256();
  Sha256(Sha256&&) noexcept;
  Sha256& operator=(Sha256&&) noexcept;
  void update(std::string_view bytes);
  std::string hex(); // the object is finished afterwards

private:
  struct Context;
  std::unique_ptr<Context> ctx_;
};

} // namespace relray::util
