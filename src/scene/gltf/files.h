// Internal to the scene module: the files a glTF names by URI (glTF 2.0 section 2.8:
// relative references resolved against the glTF file's location, reserved characters
// percent-encoded), confined to the model's folder.
#pragma once

#include "accessor.h"

#include <filesystem>
#include <string>
#include <vector>

namespace relray::scene::detail::gltf {

// True for a data: URI (section 2.8: embedded base64 data), which tinygltf decodes.
bool is_data_uri(const std::string& uri);

// The file `uri` names, `uri` being the value at JSON path `where` (buffers[0].uri, ...):
// percent-decoded and resolved against `folder` (the glTF file's). Unless
// `allow_outside` (the object's "allow_outside_folder": true), the file must lie in the
// folder or below it once symbolic links are followed: "../x.bin", an absolute path or a
// link that leads out is refused by name. URIs with a scheme (http:, file:, ...) are
// refused always: relray reads local files only.
std::filesystem::path resolve_uri(const std::string& uri, const std::filesystem::path& folder,
                                  bool allow_outside, const std::string& where, const GltfFail& fail);

// The bytes of `path` (a regular file of at most 256 MiB, like the scene file), named
// `uri` at `where` in messages ("... \"tex.png\" not found (resolved to /x/tex.png)").
std::vector<unsigned char> read_uri_file(const std::filesystem::path& path, const std::string& uri,
                                         const std::string& where, const GltfFail& fail);

} // namespace relray::scene::detail::gltf
