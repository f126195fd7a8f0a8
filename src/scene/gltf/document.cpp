// glTF 2.0 through Debian's shared tinygltf (2.7, built with stb_image and nlohmann-json:
// no implementation macros here, ../DEPENDENCIES). relray takes the container apart and
// checks the JSON's version and extensions itself (container.h, extensions.h), reads every
// buffer by its URI (files.h), and hands tinygltf a JSON whose buffers and images it
// answers for through its callbacks: tinygltf 2.7 requires a .bin of exactly byteLength
// bytes (the spec allows a longer one, section 3.6.1.1), fails on a meshopt placeholder
// buffer without a URI, decodes every image at parse time and looks files up in the
// current folder too. Everything tinygltf hands over is checked before use (indices
// against their arrays, accessors against their views and buffers, positions finite), so
// that a malformed file gives one line naming it and never reads out of bounds.
#include "document.h"

#include "container.h"
#include "extensions.h"
#include "files.h"
#include "meshopt.h"
#include "relray/scene/limits.h"
#include "relray/util/memory_limit.h"
#include "relray/util/message_text.h"
#include "relray/util/text_file.h"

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

// The names the JSON given to tinygltf uses for buffers; tinygltf asks the callbacks
// below for them, which hand over the bytes read and checked beforehand.
const std::string kBufferName = "relray-buffer-";
const std::string kImageName = "relray-image-";

// The buffer index a name stands for, or -1.
long buffer_of(const std::string& name, const Document::Parsing& p) {
  if (name.rfind(kBufferName, 0) != 0) return -1;
  const std::string digits = name.substr(kBufferName.size());
  if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos)
    return -1;
  const long i = std::stol(digits);
  return std::size_t(i) < p.buffers.size() ? i : -1;
}

// File access for tinygltf: only the buffers prepared for it. An image's name is not
// answered for: tinygltf then keeps its URI and leaves it undecoded (Document::image
// reads it when a material uses it). Nothing is written.
bool fs_exists(const std::string& name, void* user) {
  return buffer_of(name, *static_cast<Document::Parsing*>(user)) >= 0;
}
std::string fs_expand(const std::string& name, void*) { return name; }
bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& name, void* user) {
  auto& p = *static_cast<Document::Parsing*>(user);
  const long i = buffer_of(name, p);
  if (i < 0) {
    if (err) *err += "no such buffer";
    return false;
  }
  out->swap(p.buffers[std::size_t(i)]);
  return true;
}
bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing is not supported";
  return false;
}

// Images for tinygltf: kept encoded, decoded on use (Document::image). tinygltf 2.7 hands
// an image's buffer view over without checking the view against its buffer (ParseImage in
// tiny_gltf.h checks only the indices), so the view is checked here, as before decoding
// (found by fuzz/gltf_loader). A data: URI's bytes are kept; a view's stay in the buffer.
bool keep_image(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int,
                const unsigned char* bytes, int size, void* user) {
  const auto& p = *static_cast<const Document::Parsing*>(user);
  if (image->bufferView < 0) {
    if (size > 0) p.encoded->emplace(index, std::vector<unsigned char>(bytes, bytes + size));
    return true;
  }
  const tinygltf::Model& m = *p.model;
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
  return true;
}

// One line out of tinygltf's messages (they may hold several, and any byte).
std::string one_line(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' '))
    s.pop_back();
  for (std::size_t i = 0; (i = s.find('\n', i)) != std::string::npos;)
    s.replace(i, 1, "; ");
  return util::printable(s);
}

// tinygltf 2.7 refuses a primitive whose indices accessor has no buffer view ("invalid
// bufferView"), which KHR_draco_mesh_compression's accessors have not (its README,
// "accessors") and a sparse accessor on zeros need not: such primitives' "indices" are
// taken out of the JSON tinygltf parses and put back into its model afterwards.
struct MovedIndices {
  std::size_t mesh, primitive;
  int accessor;
};
std::vector<MovedIndices> hide_bufferless_indices(nlohmann::json& j) {
  std::vector<MovedIndices> out;
  if (!j.contains("meshes") || !j["meshes"].is_array() || !j.contains("accessors") ||
      !j["accessors"].is_array())
    return out;
  const nlohmann::json& acc = j["accessors"];
  for (std::size_t m = 0; m < j["meshes"].size(); ++m) {
    nlohmann::json& mesh = j["meshes"][m];
    if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
    for (std::size_t p = 0; p < mesh["primitives"].size(); ++p) {
      nlohmann::json& prim = mesh["primitives"][p];
      if (!prim.is_object() || !prim.contains("indices") || !prim["indices"].is_number_integer()) continue;
      const long long a = prim["indices"].get<long long>();
      if (a < 0 || std::size_t(a) >= acc.size() || !acc[std::size_t(a)].is_object() ||
          acc[std::size_t(a)].contains("bufferView"))
        continue; // (an index out of range is refused by tinygltf)
      out.push_back({m, p, int(a)});
      prim.erase("indices");
    }
  }
  return out;
}

std::string index_of(const char* array, std::size_t i) {
  return std::string(array) + "[" + std::to_string(i) + "]";
}

} // namespace

Document::Document(const Context& ctx, const GltfRequest& request) : ctx_(ctx), req_(request) { parse(); }

void Document::fail(const std::string& where, const std::string& what) const {
  ctx_.fail(req_.path, req_.file.string() + ": " + (where.empty() ? "" : where + ": ") + what);
}

GltfFail Document::failer() const {
  return [this](const std::string& where, const std::string& what) { fail(where, what); };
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
  const std::string why = util::read_text_file(req_.file, kMaxInputFileBytes, bytes);
  if (!why.empty()) fail("", "cannot open the glTF file: " + why);
  folder_ = req_.file.parent_path();
  const std::string ext = req_.file.extension().string();
  Container c = open_container(bytes, ext == ".glb" || ext == ".GLB", failer());
  bytes = std::string();
  nlohmann::json& j = c.json;
  check_version(j, failer(), [this](const std::string& what) { warn(what); });
  check_extensions(j, failer(), [this](const std::string& name) {
    warn("extensions relray does not implement are ignored", name);
  });
  // The default scene (section 3.5): an index of scenes when given, whatever the object
  // chooses, since a file naming a scene it does not have is malformed.
  if (const auto sc = j.find("scene"); sc != j.end()) {
    const std::size_t n = j.contains("scenes") && j["scenes"].is_array() ? j["scenes"].size() : 0;
    if (!sc->is_number_integer()) fail("scene", "expected a scene index (an integer)");
    checked(sc->get<long long>() > INT32_MAX ? -1 : int(sc->get<long long>()), n, "scene", "scene", "scenes");
  }
  prepare_buffers(j, c.bin, c.binary);
  prepare_images(j);
  const auto moved = hide_bufferless_indices(j);
  const std::string text = j.dump();
  j = nlohmann::json();

  tinygltf::TinyGLTF gltf;
  tinygltf::FsCallbacks fs{&fs_exists, &fs_expand, &fs_read, &fs_write, &parsing_};
  gltf.SetFsCallbacks(fs);
  parsing_.model = &model_;
  parsing_.encoded = &encoded_;
  gltf.SetImageLoader(&keep_image, &parsing_);
  std::string err, warn_text;
  // No base folder: every file name tinygltf sees is one of the callbacks' names.
  const bool ok = gltf.LoadASCIIFromString(&model_, &err, &warn_text, text.data(), unsigned(text.size()), "");
  if (!ok)
    fail("", "cannot read the glTF: " + (err.empty() ? std::string("tinygltf failed") : one_line(err)));
  parsing_ = Parsing();
  // The URIs as the file has them (texture names, relray info).
  for (std::size_t i = 0; i < model_.buffers.size() && i < buffer_uris_.size(); ++i)
    model_.buffers[i].uri = buffer_uris_[i];
  for (std::size_t i = 0; i < model_.images.size() && i < image_uris_.size(); ++i)
    model_.images[i].uri = image_uris_[i];
  for (const MovedIndices& m : moved)
    if (m.mesh < model_.meshes.size() && m.primitive < model_.meshes[m.mesh].primitives.size())
      model_.meshes[m.mesh].primitives[m.primitive].indices = m.accessor;
  if (model_.scenes.empty()) fail("scenes", "the file has no scene");
  decode_meshopt(model_, failer());
}

void Document::prepare_buffers(nlohmann::json& j, std::vector<unsigned char>& bin, bool binary) {
  const auto bs = j.find("buffers");
  if (bs == j.end()) return;
  if (!bs->is_array()) fail("buffers", "expected an array");
  // A buffer without a URI is the .glb's BIN chunk (buffer 0, section 4.4.3.3) or a
  // meshopt placeholder whose bytes the compressed views decode into (the meshopt
  // extensions' "Fallback buffers"), given as zeros.
  const bool meshopt = [&] {
    for (const char* key : {"extensionsUsed", "extensionsRequired"})
      if (j.contains(key) && j[key].is_array())
        for (const auto& e : j[key])
          if (e == kMeshoptExtensions[0] || e == kMeshoptExtensions[1]) return true;
    return false;
  }();
  parsing_.buffers.resize(bs->size());
  buffer_uris_.assign(bs->size(), "");
  for (std::size_t i = 0; i < bs->size(); ++i) {
    nlohmann::json& b = (*bs)[i];
    const std::string bp = index_of("buffers", i);
    if (!b.is_object()) fail(bp, "expected an object");
    const auto bl = b.find("byteLength");
    if (bl == b.end() || !bl->is_number_integer() || bl->get<long long>() < 1)
      fail(bp + ".byteLength", "expected an integer >= 1");
    const std::uint64_t length = bl->get<std::uint64_t>();
    std::vector<unsigned char>& data = parsing_.buffers[i];
    const auto uri = b.find("uri");
    if (uri != b.end() && !uri->is_string()) fail(bp + ".uri", "expected a string");
    const std::string u = uri == b.end() ? "" : uri->get<std::string>();
    buffer_uris_[i] = u;
    if (uri != b.end() && is_data_uri(u)) continue; // tinygltf decodes it
    if (uri == b.end() && binary && i == 0) {
      // The chunk may be up to 3 bytes longer (padding to 4 bytes, section 4.4.3.3).
      if (length > bin.size())
        fail(bp + ".byteLength", "the buffer is " + std::to_string(length) + " bytes, more than the " +
                                     std::to_string(bin.size()) + " of the .glb's BIN chunk");
      bin.resize(std::size_t(length));
      data.swap(bin);
    } else if (uri == b.end()) {
      if (!meshopt && !meshopt_fallback(b))
        fail(bp,
             binary ? "expected a \"uri\" (only buffer 0 of a .glb may have none)" : "expected a \"uri\"");
      // Bounded like any decoded data: by memory, and by 4 GiB where memory is unknown.
      const util::MemoryLimit lim = util::available_memory();
      if (length > (lim.bytes != 0 ? lim.bytes : 4ull << 30))
        fail(bp + ".byteLength",
             "the placeholder buffer of " + util::format_bytes(length) + " is more than the " +
                 (lim.bytes != 0 ? util::format_bytes(lim.bytes) + " available (" + lim.source + ")"
                                 : std::string("4 GiB relray allocates without a known memory limit")));
      data.assign(std::size_t(length), 0);
    } else {
      const std::filesystem::path path =
          resolve_uri(u, folder_, req_.allow_outside_folder, bp + ".uri", failer());
      data = read_uri_file(path, u, bp + ".uri", failer());
      // A file longer than byteLength is allowed (section 3.6.1.1: the buffer is its
      // first byteLength bytes); a shorter one is not.
      if (data.size() < length)
        fail(bp, "\"" + util::printable(u) + "\" (resolved to " + util::printable(path.string()) + ") has " +
                     std::to_string(data.size()) + " bytes, fewer than the buffer's byteLength " +
                     std::to_string(length));
      data.resize(std::size_t(length));
    }
    b["uri"] = kBufferName + std::to_string(i);
  }
}

void Document::prepare_images(nlohmann::json& j) {
  const auto is = j.find("images");
  if (is == j.end() || !is->is_array()) return;
  image_uris_.assign(is->size(), "");
  image_paths_.assign(is->size(), {});
  for (std::size_t i = 0; i < is->size(); ++i) {
    nlohmann::json& im = (*is)[i];
    if (!im.is_object() || !im.contains("uri")) continue;
    const std::string ip = index_of("images", i) + ".uri";
    if (!im["uri"].is_string()) fail(ip, "expected a string");
    const std::string u = im["uri"].get<std::string>();
    if (is_data_uri(u)) continue; // decoded from base64 by tinygltf, kept by keep_image
    image_uris_[i] = u;
    // Resolved (and confined to the folder) now, read when a material uses it.
    image_paths_[i] = resolve_uri(u, folder_, req_.allow_outside_folder, ip, failer());
    im["uri"] = kImageName + std::to_string(i);
  }
}

std::vector<unsigned char> Document::image_bytes(std::size_t i, const std::string& ip) const {
  const tinygltf::Image& im = model_.images[i];
  if (im.bufferView >= 0) {
    // Checked by keep_image against its buffer.
    const tinygltf::BufferView& bv = model_.bufferViews[std::size_t(im.bufferView)];
    const auto& data = model_.buffers[std::size_t(bv.buffer)].data;
    return std::vector<unsigned char>(data.begin() + std::ptrdiff_t(bv.byteOffset),
                                      data.begin() + std::ptrdiff_t(bv.byteOffset + bv.byteLength));
  }
  if (i < image_paths_.size() && !image_paths_[i].empty())
    return read_uri_file(image_paths_[i], image_uris_[i], ip + ".uri", failer());
  if (const auto it = encoded_.find(int(i)); it != encoded_.end()) return it->second;
  fail(ip, "the image has no data");
}

const DecodedImage& Document::image(int index, const std::string& where) {
  const std::size_t i = checked(index, model_.images.size(), where, "image", "images");
  if (auto it = images_.find(index); it != images_.end()) return it->second;
  const std::string ip = "images[" + std::to_string(index) + "]";
  const std::vector<unsigned char> bytes = image_bytes(i, ip);
  return images_.emplace(index, decode_image(bytes.data(), bytes.size(), ip, image_name(index), failer()))
      .first->second;
}

std::string Document::image_name(int index) const {
  if (index < 0 || std::size_t(index) >= model_.images.size()) return "";
  const std::size_t i = std::size_t(index);
  if (!model_.images[i].name.empty()) return "'" + model_.images[i].name + "'";
  // tinygltf holds the name prepare_images gave an external image; the file's URI is kept.
  if (i < image_uris_.size() && !image_uris_[i].empty()) return "'" + image_uris_[i] + "'";
  return "";
}

} // namespace relray::scene::detail::gltf
