// librelray_oiio.so: the image plugin of src/io/image_plugin.h. The only code that
// includes OpenImageIO or OpenColorIO; relray dlopen()s it on first use, so renders that
// write only EXR never load those libraries. Every entry point catches everything: no
// exception leaves the plugin, errors come back as one-line strings.
#include "../image_plugin.h"

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <algorithm>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdlib.h>
#include <string>
#include <vector>

namespace OCIO = OCIO_NAMESPACE;

namespace {

thread_local std::string g_error;

const char* fail(const std::string& message) {
  g_error = message;
  // One line: OpenImageIO and OpenColorIO messages may span several.
  for (char& c : g_error)
    if (c == '\n' || c == '\r') c = ' ';
  while (!g_error.empty() && g_error.back() == ' ')
    g_error.pop_back();
  return g_error.c_str();
}

// A file in memory that OpenImageIO's writers write through (oiio:ioproxy). Not OIIO's
// IOVecOutput: libtiff goes back to read what it wrote, which IOVecOutput cannot do, and
// OIIO 2.4's TIFF writer then leaves the directory out (a file without ImageLength).
class MemoryFile final : public OIIO::Filesystem::IOProxy {
public:
  explicit MemoryFile(std::vector<unsigned char>& bytes) : IOProxy("", Write), bytes_(bytes) {}
  const char* proxytype() const override { return "relray-memory"; }
  size_t write(const void* buf, size_t size) override {
    const size_t n = pwrite(buf, size, m_pos);
    m_pos += int64_t(n);
    return n;
  }
  size_t pwrite(const void* buf, size_t size, int64_t offset) override {
    if (offset < 0) return 0;
    if (size_t(offset) + size > bytes_.size()) bytes_.resize(size_t(offset) + size);
    if (size > 0) std::memcpy(bytes_.data() + offset, buf, size);
    return size;
  }
  size_t read(void* buf, size_t size) override {
    const size_t n = pread(buf, size, m_pos);
    m_pos += int64_t(n);
    return n;
  }
  size_t pread(void* buf, size_t size, int64_t offset) override {
    if (offset < 0 || size_t(offset) >= bytes_.size()) return 0;
    const size_t n = std::min(size, bytes_.size() - size_t(offset));
    std::memcpy(buf, bytes_.data() + offset, n);
    return n;
  }
  size_t size() const override { return bytes_.size(); }

private:
  std::vector<unsigned char>& bytes_;
};

template <class F> const char* guarded(F&& f) {
  try {
    return f();
  } catch (const std::exception& e) {
    return fail(e.what());
  } catch (...) {
    return fail("unknown error in the image plugin");
  }
}

// TIFF cannot go through an IOProxy in OpenImageIO 2.4: with EXIF data (the sRGB
// ColorSpace tag) libtiff reads back what it wrote, which the 2.4 writer does not pass to
// the proxy, and the file comes out without its directory (OIIO pull request 4300, fixed
// after 2.4). So the TIFF is written to a private temporary folder, read back and checked
// by OpenImageIO's TIFF reader (a truncated file fails here, whatever libtiff said), and
// its bytes handed on; the temporary folder is removed.
const char* encode_through_file(OIIO::ImageOutput& out, const OIIO::ImageSpec& spec, const unsigned char* rgb,
                                std::vector<unsigned char>& bytes) {
  std::string dir = (std::filesystem::temp_directory_path() / "relray-tiff-XXXXXX").string();
  if (!::mkdtemp(dir.data())) return fail("cannot encode the TIFF: no temporary folder (" + dir + ")");
  const std::string file = dir + "/image.tif";
  struct Cleanup {
    std::string dir, file;
    ~Cleanup() {
      std::error_code ec;
      std::filesystem::remove(file, ec);
      std::filesystem::remove(dir, ec);
    }
  } cleanup{dir, file};
  if (!out.open(file, spec)) return fail("cannot encode the TIFF: " + out.geterror());
  const bool ok = out.write_image(OIIO::TypeDesc::UINT8, rgb);
  const std::string werr = ok ? std::string() : out.geterror();
  const bool closed = out.close();
  if (!ok || !closed) return fail("encoding the TIFF failed: " + (werr.empty() ? out.geterror() : werr));
  {
    auto in = OIIO::ImageInput::open(file);
    std::vector<unsigned char> check(size_t(spec.width) * size_t(spec.height) * 3);
    if (!in || in->spec().width != spec.width || in->spec().height != spec.height ||
        !in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, check.data()))
      return fail("encoding the TIFF failed: it does not read back (" + OIIO::geterror() + ")");
  }
  std::ifstream f(file, std::ios::binary);
  bytes.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  if (!f.good() && !f.eof()) return fail("encoding the TIFF failed: cannot read " + file + " back");
  return nullptr;
}

const char* encode_rgb8(const char* format, int width, int height, const unsigned char* rgb,
                        const RelrayPluginAttribute* attributes, int n_attributes,
                        void (*emit)(void*, const unsigned char*, std::size_t), void* context) {
  return guarded([&]() -> const char* {
    OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
    spec.channelnames = {"R", "G", "B"};
    for (int k = 0; k < n_attributes; ++k) {
      const RelrayPluginAttribute& a = attributes[k];
      if (a.type == RelrayPluginAttribute::String)
        spec.attribute(a.name, a.s);
      else if (a.type == RelrayPluginAttribute::Int)
        spec.attribute(a.name, a.i);
      else
        spec.attribute(a.name, OIIO::TypeDesc::DOUBLE, &a.d);
    }
    auto out = OIIO::ImageOutput::create(format);
    if (!out) return fail(std::string("OpenImageIO has no ") + format + " writer: " + OIIO::geterror());
    if (!out->supports("ioproxy"))
      return fail(std::string("OpenImageIO's ") + format + " writer cannot write to memory");
    std::vector<unsigned char> bytes;
    if (std::string(format) == "tiff") {
      if (const char* err = encode_through_file(*out, spec, rgb, bytes)) return err;
    } else {
      // Into memory through an IOProxy: libpng and libjpeg never touch the disk, so none
      // of their write errors (libjpeg's own message on a full disk) can escape; the
      // caller writes the bytes with its checked writer.
      MemoryFile proxy(bytes);
      OIIO::Filesystem::IOProxy* p = &proxy;
      spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &p);
      const std::string name = std::string("memory.") + format;
      if (!out->open(name, spec)) return fail("cannot encode: " + out->geterror());
      const bool ok = out->write_image(OIIO::TypeDesc::UINT8, rgb);
      const std::string werr = ok ? std::string() : out->geterror();
      const bool closed = out->close();
      if (!ok || !closed) return fail("encoding failed: " + (werr.empty() ? out->geterror() : werr));
    }
    if (bytes.empty()) return fail(std::string("encoding gave no bytes (") + format + ")");
    emit(context, bytes.data(), bytes.size());
    return nullptr;
  });
}

OCIO::ConstConfigRcPtr load_config(const char* config) {
  OCIO::ConstConfigRcPtr c = OCIO::Config::CreateFromFile(config);
  c->validate();
  return c;
}

const char* list_views(const char* config, const char* display, void (*emit)(void*, const char*),
                       void* context) {
  return guarded([&]() -> const char* {
    const OCIO::ConstConfigRcPtr c = load_config(config);
    for (int i = 0; i < c->getNumViews(display); ++i)
      emit(context, c->getView(display, i));
    return nullptr;
  });
}

// The processor behind the opaque handle.
struct View {
  OCIO::ConstCPUProcessorRcPtr cpu;
};

const char* open_view(const char* config, const char* source, const char* display, const char* view,
                      void** processor) {
  *processor = nullptr;
  return guarded([&]() -> const char* {
    const OCIO::ConstConfigRcPtr c = load_config(config);
    OCIO::DisplayViewTransformRcPtr t = OCIO::DisplayViewTransform::Create();
    t->setSrc(source);
    t->setDisplay(display);
    t->setView(view);
    auto* v = new View{c->getProcessor(t)->getDefaultCPUProcessor()};
    *processor = v;
    return nullptr;
  });
}

const char* apply_view(const void* processor, float* rgb, std::size_t pixels) {
  return guarded([&]() -> const char* {
    if (pixels == 0) return nullptr;
    OCIO::PackedImageDesc desc(rgb, long(pixels), 1, 3);
    static_cast<const View*>(processor)->cpu->apply(desc);
    return nullptr;
  });
}

void close_view(void* processor) { delete static_cast<View*>(processor); }

const RelrayImagePlugin kTable = {kImagePluginVersion, encode_rgb8, list_views,
                                  open_view,           apply_view,  close_view};

} // namespace

extern "C" __attribute__((visibility("default"))) const RelrayImagePlugin* relray_image_plugin() {
  return &kTable;
}
