// glTF 2.0 through Debian's shared tinygltf (2.7, built with stb_image and nlohmann-json:
// no implementation macros here, ../DEPENDENCIES). tinygltf parses the JSON, the GLB
// container and the images; everything it hands over is checked before use (indices
// against their arrays, accessors against their buffer views and buffers, positions
// finite), so that a malformed file gives one line naming it and never reads out of bounds.
#include "document.h"

#include "../text_file.h"
#include "relray/scene/limits.h"
#include "relray/scene/message_text.h"

namespace relray::scene::detail::gltf {

void Warnings::add(const std::string& kind, const std::string& name) {
  auto [it, fresh] = kinds_.try_emplace(kind);
  if (fresh) order_.push_back(kind);
  if (name.empty()) return;
  for (const std::string& n : it->second.names)
    if (n == name) return;
  ++it->second.count;
  if (it->second.names.size() < 3) it->second.names.push_back(name);
}

std::vector<std::string> Warnings::lines(const std::string& prefix) const {
  std::vector<std::string> out;
  for (const std::string& k : order_) {
    const Kind& kind = kinds_.at(k);
    std::string line = prefix + k;
    if (kind.count > 0) {
      line += " (" + std::to_string(kind.count) + ": ";
      for (std::size_t i = 0; i < kind.names.size(); ++i)
        line += (i ? ", " : "") + kind.names[i];
      line += kind.count > kind.names.size() ? ", ...)" : ")";
    }
    out.push_back(std::move(line));
  }
  return out;
}

namespace {

// File access for tinygltf: bounded reads of regular files only (like the scene file
// itself), no shell expansion of names, and no writing.
bool fs_exists(const std::string& name, void*) {
  std::error_code ec;
  return std::filesystem::is_regular_file(name, ec);
}
std::string fs_expand(const std::string& name, void*) { return name; }
bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& name, void*) {
  std::string bytes;
  const std::string why = read_text_file(name, kMaxInputFileBytes, bytes);
  if (!why.empty()) {
    if (err) *err += "cannot read \"" + name + "\": " + why;
    return false;
  }
  out->assign(bytes.begin(), bytes.end());
  return true;
}
bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing is not supported";
  return false;
}

// Image decoding for tinygltf: its own loader (stb_image), but only on bytes that lie in
// their buffer. tinygltf 2.7 hands an image's buffer view to the decoder without checking
// the view against its buffer (ParseImage in tiny_gltf.h checks only the indices), so a
// view longer than its buffer made stb_image read past it (found by fuzz/gltf_loader).
// `model` is the model being parsed: its buffers and views are read before its images.
bool load_checked_image(tinygltf::Image* image, const int index, std::string* err, std::string* warn,
                        int width, int height, const unsigned char* bytes, int size, void* model) {
  if (image->bufferView >= 0) {
    const tinygltf::Model& m = *static_cast<const tinygltf::Model*>(model);
    // (tinygltf has checked both indices before the call; checked again, as everything it hands over.)
    const auto fail = [&](const std::string& what) {
      if (err) *err += "images[" + std::to_string(index) + "]: " + what;
      return false;
    };
    if (std::size_t(image->bufferView) >= m.bufferViews.size()) return fail("buffer view out of range");
    const tinygltf::BufferView& bv = m.bufferViews[std::size_t(image->bufferView)];
    if (bv.buffer < 0 || std::size_t(bv.buffer) >= m.buffers.size()) return fail("buffer out of range");
    const std::size_t n = m.buffers[std::size_t(bv.buffer)].data.size();
    if (bv.byteOffset > n || bv.byteLength > n - bv.byteOffset || size < 0 ||
        std::size_t(size) != bv.byteLength)
      return fail("its buffer view (offset " + std::to_string(bv.byteOffset) + ", length " +
                  std::to_string(bv.byteLength) + ") lies beyond its buffer of " + std::to_string(n) +
                  " bytes");
  }
  // tinygltf's default: no options (RGBA, as without a custom loader).
  return tinygltf::LoadImageData(image, index, err, warn, width, height, bytes, size, nullptr);
}

// One line out of tinygltf's messages (they may hold several, and any byte).
std::string one_line(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' '))
    s.pop_back();
  for (std::size_t i = 0; (i = s.find('\n', i)) != std::string::npos;)
    s.replace(i, 1, "; ");
  return printable(s);
}

} // namespace

Document::Document(const Context& ctx, const GltfRequest& request) : ctx_(ctx), req_(request) { parse(); }

void Document::fail(const std::string& where, const std::string& what) const {
  ctx_.fail(req_.path, req_.file.string() + ": " + (where.empty() ? "" : where + ": ") + what);
}

void Document::flush_warnings(Scene& scene) const {
  for (std::string& line : warnings_.lines(req_.file.string() + ": "))
    scene.warnings.push_back(std::move(line));
}

std::size_t Document::checked(int index, std::size_t size, const std::string& where, const char* noun,
                              const char* plural) const {
  if (index < 0 || std::size_t(index) >= size)
    fail(where, std::string(noun) + " index " + std::to_string(index) + " out of range (the file has " +
                    std::to_string(size) + " " + plural + ")");
  return std::size_t(index);
}

void Document::parse() {
  std::string bytes;
  const std::string why = read_text_file(req_.file, kMaxInputFileBytes, bytes);
  if (!why.empty()) fail("", "cannot open the glTF file: " + why);
  tinygltf::TinyGLTF gltf;
  tinygltf::FsCallbacks fs{&fs_exists, &fs_expand, &fs_read, &fs_write, nullptr};
  gltf.SetFsCallbacks(fs);
  gltf.SetImageLoader(&load_checked_image, &model_);
  std::string err, warn;
  const std::string base = req_.file.parent_path().string();
  bool ok;
  // A binary glTF starts with the magic "glTF" (glTF 2.0 spec, section 4.4.3.1).
  if (bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0) {
    ok = gltf.LoadBinaryFromMemory(&model_, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                   unsigned(bytes.size()), base);
  } else {
    const std::string ext = req_.file.extension().string();
    if (ext == ".glb" || ext == ".GLB")
      fail("", "not a binary glTF: the file does not start with the magic \"glTF\"");
    ok = gltf.LoadASCIIFromString(&model_, &err, &warn, bytes.data(), unsigned(bytes.size()), base);
  }
  if (!ok) fail("", "cannot read the glTF: " + (err.empty() ? std::string("tinygltf failed") : one_line(err)));
  if (model_.scenes.empty()) fail("scenes", "the file has no scene");
}

const DecodedImage& Document::image(int index, const std::string& where) {
  const std::size_t i = checked(index, model_.images.size(), where, "image", "images");
  if (auto it = images_.find(index); it != images_.end()) return it->second;
  const tinygltf::Image& im = model_.images[i];
  const std::string ip = "images[" + std::to_string(index) + "]";
  if (im.width < 1 || im.height < 1 || (im.bits != 8 && im.bits != 16) || im.component < 1 || im.component > 4)
    fail(ip, "the image was not decoded (size " + std::to_string(im.width) + "x" + std::to_string(im.height) +
                 ")");
  const std::size_t texels = std::size_t(im.width) * std::size_t(im.height);
  if (im.image.size() < texels * std::size_t(im.component) * std::size_t(im.bits / 8))
    fail(ip, "decoded image data is too short");
  DecodedImage d;
  d.width = im.width;
  d.height = im.height;
  d.channels = im.component;
  d.bits = im.bits;
  d.data = im.image;
  return images_.emplace(index, std::move(d)).first->second;
}

} // namespace relray::scene::detail::gltf
