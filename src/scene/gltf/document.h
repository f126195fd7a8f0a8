// Internal to the scene module: one glTF file as read for a `gltf` object: tinygltf's
// model, its messages and the checks every part of the loader shares (indices against
// their arrays, one-line failures naming the file and the glTF JSON path, warnings
// gathered by kind). The file reading and parsing itself is document.cpp.
#pragma once

#include "loader.h"

#include <tiny_gltf.h>

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace relray::scene::detail::gltf {

// Warnings of one file, one line per kind when printed: "<kind>" alone, or
// "<kind> (N: first, second, third, ...)" when the kind names the things it is about.
class Warnings {
public:
  void add(const std::string& kind, const std::string& name = "");
  // The lines, each prefixed with `prefix` ("<glTF file>: "), in the order kinds first came.
  std::vector<std::string> lines(const std::string& prefix) const;

private:
  struct Kind {
    std::vector<std::string> names; // distinct, in order of first use
    std::size_t count = 0;          // distinct names
  };
  std::vector<std::string> order_;
  std::map<std::string, Kind> kinds_;
};

// A decoded image: 8- or 16-bit samples, 1-4 channels, row-major from the top row.
struct DecodedImage {
  int width = 0, height = 0, channels = 0, bits = 8;
  std::vector<unsigned char> data; // little-endian 16-bit samples when bits == 16
};

class Document {
public:
  // Reads and parses request.file; every failure is a SceneError through ctx.
  Document(const Context& ctx, const GltfRequest& request);
  Document(const Document&) = delete;
  Document& operator=(const Document&) = delete;

  const tinygltf::Model& model() const { return model_; }
  const GltfRequest& request() const { return req_; }
  const Context& context() const { return ctx_; }

  // "<scene>: <object's file key>: <glTF file>: <where>: <what>".
  [[noreturn]] void fail(const std::string& where, const std::string& what) const;
  void warn(const std::string& kind, const std::string& name = "") { warnings_.add(kind, name); }
  // Appends the gathered warnings to the scene's (one line per kind).
  void flush_warnings(Scene& scene) const;

  // `index` checked against an array of `size` elements (`plural`: "meshes", ...), at JSON
  // path `where`: "<plural> index 7 out of range (the file has 3 <plural>)" otherwise.
  std::size_t checked(int index, std::size_t size, const std::string& where, const char* noun,
                      const char* plural) const;

  // Image `index` decoded (on first use; only the images a used material needs are).
  // `where` is the JSON path that asked for it, for messages.
  const DecodedImage& image(int index, const std::string& where);

private:
  void parse();

  const Context& ctx_;
  const GltfRequest& req_;
  tinygltf::Model model_;
  Warnings warnings_;
  std::map<int, DecodedImage> images_;
};

} // namespace relray::scene::detail::gltf
