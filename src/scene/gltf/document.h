// Internal to the scene module: one glTF file as read for a `gltf` object: tinygltf's
// model, its messages and the checks every part of the loader shares (indices against
// their arrays, one-line failures naming the file and the glTF JSON path, warnings
// gathered by kind). document.cpp reads the file: the container and version
// (container.h), the extensions (extensions.h), the buffers and images by URI (files.h),
// tinygltf's parse of the JSON, meshopt views (meshopt.h) and images on use (image.h).
#pragma once

#include "image.h"
#include "loader.h"

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <cstddef>
#include <filesystem>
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

  // Image `index` decoded (on first use; only the images a used material needs are: an
  // external image file is read then, too). `where` is the JSON path that asked for it.
  const DecodedImage& image(int index, const std::string& where);
  // How messages and the scene name image `index`: its glTF name, else its URI as the
  // file has it (not a data: URI, which is the image itself), else "" (unnamed, embedded).
  std::string image_name(int index) const;

  // What tinygltf's callbacks reach while it parses (document.cpp).
  struct Parsing {
    const tinygltf::Model* model = nullptr;
    std::vector<std::vector<unsigned char>> buffers; // by buffer index, handed over once
    std::map<int, std::vector<unsigned char>>* encoded = nullptr;
  };

private:
  void parse();
  GltfFail failer() const;
  // The buffers' bytes (read, checked and trimmed to byteLength) into parsing_, and each
  // buffer's and image's URI replaced by a name tinygltf's callbacks answer for.
  void prepare_buffers(nlohmann::json& j, std::vector<unsigned char>& bin, bool binary);
  void prepare_images(nlohmann::json& j);
  std::vector<unsigned char> image_bytes(std::size_t i, const std::string& ip) const;

  const Context& ctx_;
  const GltfRequest& req_;
  tinygltf::Model model_;
  Warnings warnings_;
  Parsing parsing_;
  std::filesystem::path folder_;                      // the glTF file's folder
  std::vector<std::string> buffer_uris_, image_uris_; // the URIs as the file has them
  std::vector<std::filesystem::path> image_paths_;    // external images resolved ("" otherwise)
  std::map<int, std::vector<unsigned char>> encoded_; // data: URI images' encoded bytes
  std::map<int, DecodedImage> images_;
};

} // namespace relray::scene::detail::gltf
