// OpenEXR output and input through the OpenEXR C++ library (Imf): one part, scanlines, the
// compression output.compression names (ZIP by default); every channel FLOAT, ids included
// (exact integers up to 2^24: every reader, OIIO's float conversion and oiiotool included,
// takes a FLOAT as the number it holds, where OIIO 2.4 normalises UINT by 2^32 - 1), unit
// vectors HALF where asked; typed attributes (docs/outputs.md, "EXR conventions").
#include "relray/io/exr.h"

#include "exr_layout.h"
#include "exr_zip_writer.h"
#include "file_output.h"
#include "relray/scene/limits.h"
#include "relray/util/memory_limit.h"
#include "relray/util/message_text.h"

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfChromaticitiesAttribute.h>
#include <OpenEXR/ImfDoubleAttribute.h>
#include <OpenEXR/ImfEnvmapAttribute.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfFloatVectorAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfMatrixAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>
#include <OpenEXR/ImfVecAttribute.h>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <memory>
#include <system_error>
#include <unistd.h>

namespace relray::io {

namespace {

// relray writes scene-linear OpenEXR only: any other extension is refused instead of
// writing EXR bytes under it (display images are `--display`, docs/display.md).
void check_exr_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext)
    c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".exr")
    throw IoError(path.string() + ": expected an .exr file name (relray writes scene-linear OpenEXR only; " +
                  (ext.empty() ? std::string("no extension given") : "'" + ext + "' is not .exr") + ")");
}

bool is_chromaticities(const render::Attribute& a) {
  return a.type == render::Attribute::Type::FloatVector && a.name == "chromaticities" && a.v.size() == 8;
}

void add_attribute(Imf::Header& h, const render::Attribute& a) {
  using T = render::Attribute::Type;
  if (is_chromaticities(a)) {
    // The standard attribute (ImfStandardAttributes.h), which readers use to interpret R, G, B.
    const std::vector<float>& c = a.v;
    h.insert(a.name, Imf::ChromaticitiesAttribute(
                         Imf::Chromaticities({c[0], c[1]}, {c[2], c[3]}, {c[4], c[5]}, {c[6], c[7]})));
    return;
  }
  switch (a.type) {
  case T::String:
    h.insert(a.name, Imf::StringAttribute(a.s));
    break;
  case T::Int:
    if (a.name == "envmap") {
      // The standard attribute (ImfStandardAttributes.h: ENVMAP_LATLONG or ENVMAP_CUBE).
      if (a.i != Imf::ENVMAP_LATLONG && a.i != Imf::ENVMAP_CUBE)
        throw IoError("attribute envmap = " + std::to_string(a.i) + " is neither latlong (0) nor cube (1)");
      h.insert(a.name, Imf::EnvmapAttribute(Imf::Envmap(a.i)));
      break;
    }
    // EXR int attributes are 32-bit; counts that may pass 2^31 are written as Double.
    if (a.i < INT_MIN || a.i > INT_MAX)
      throw IoError("attribute " + a.name + " = " + std::to_string(a.i) + " does not fit a 32-bit EXR int");
    h.insert(a.name, Imf::IntAttribute(int(a.i)));
    break;
  case T::Double:
    h.insert(a.name, Imf::DoubleAttribute(a.d));
    break;
  case T::Float:
    h.insert(a.name, Imf::FloatAttribute(float(a.d)));
    break;
  case T::FloatVector:
    h.insert(a.name, Imf::FloatVectorAttribute(a.v));
    break;
  case T::V3d:
    if (a.dv.size() != 3) throw IoError("attribute " + a.name + ": a V3d needs 3 values");
    h.insert(a.name, Imf::V3dAttribute(Imath::V3d(a.dv[0], a.dv[1], a.dv[2])));
    break;
  case T::M44d: {
    if (a.dv.size() != 16) throw IoError("attribute " + a.name + ": an M44d needs 16 values");
    Imath::M44d m;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        m[i][j] = a.dv[size_t(4 * i + j)];
    // OpenEXR's standard camera matrices are M44f (ImfStandardAttributes.h), which is the
    // type readers (Imf::hasWorldToNDC, OIIO's "worldtondc") look for.
    if (a.name == "worldToCamera" || a.name == "worldToNDC")
      h.insert(a.name, Imf::M44fAttribute(Imath::M44f(m)));
    else
      h.insert(a.name, Imf::M44dAttribute(m));
    break;
  }
  }
}

// Reads the attributes relray knows the types of; other types (box2i, compression,
// channel lists and the like, which the header describes itself) are skipped.
void read_attribute(render::Image& img, const std::string& name, const Imf::Attribute& attr) {
  using render::Attribute;
  if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&attr))
    img.attributes.push_back(Attribute::str(name, s->value()));
  else if (const auto* i = dynamic_cast<const Imf::IntAttribute*>(&attr))
    img.attributes.push_back(Attribute::integer(name, i->value()));
  else if (const auto* d = dynamic_cast<const Imf::DoubleAttribute*>(&attr))
    img.attributes.push_back(Attribute::real(name, d->value()));
  else if (const auto* f = dynamic_cast<const Imf::FloatAttribute*>(&attr))
    img.attributes.push_back(Attribute::float32(name, f->value()));
  else if (const auto* v = dynamic_cast<const Imf::FloatVectorAttribute*>(&attr))
    img.attributes.push_back(Attribute::floats(name, v->value()));
  else if (const auto* v3 = dynamic_cast<const Imf::V3dAttribute*>(&attr))
    img.attributes.push_back(Attribute::v3d(name, v3->value().x, v3->value().y, v3->value().z));
  else if (const auto* m = dynamic_cast<const Imf::M44dAttribute*>(&attr)) {
    std::vector<double> dv(16);
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        dv[size_t(4 * r + c)] = m->value()[r][c];
    img.attributes.push_back(Attribute::m44d(name, std::move(dv)));
  } else if (const auto* mf = dynamic_cast<const Imf::M44fAttribute*>(&attr)) {
    std::vector<double> dv(16);
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        dv[size_t(4 * r + c)] = double(mf->value()[r][c]);
    img.attributes.push_back(Attribute::m44d(name, std::move(dv)));
  } else if (const auto* ev = dynamic_cast<const Imf::EnvmapAttribute*>(&attr)) {
    img.attributes.push_back(Attribute::integer(name, ev->value()));
  } else if (const auto* ch = dynamic_cast<const Imf::ChromaticitiesAttribute*>(&attr)) {
    const Imf::Chromaticities& c = ch->value();
    img.attributes.push_back(Attribute::floats(
        name, {c.red.x, c.red.y, c.green.x, c.green.y, c.blue.x, c.blue.y, c.white.x, c.white.y}));
  }
}

// Ids are whole numbers in [0, 2^24], the range where float32 holds every integer (the
// film's kMaxExactId); anything else in an id channel is a bug upstream, refused here.
void check_id(float v, const std::string& channel) {
  if (!(v >= 0.0f && v <= 16777216.0f) || std::floor(v) != v)
    throw IoError("channel " + channel + " is marked integer but holds " + std::to_string(v) +
                  ", not a whole number in [0, 2^24]");
}

Imf::Compression to_imf(scene::ExrCompression c) {
  using C = scene::ExrCompression;
  switch (c) {
  case C::None:
    return Imf::NO_COMPRESSION;
  case C::Rle:
    return Imf::RLE_COMPRESSION;
  case C::Zips:
    return Imf::ZIPS_COMPRESSION;
  case C::Zip:
    return Imf::ZIP_COMPRESSION;
  case C::Piz:
    return Imf::PIZ_COMPRESSION;
  case C::Dwaa:
    return Imf::DWAA_COMPRESSION;
  case C::Dwab:
    return Imf::DWAB_COMPRESSION;
  }
  return Imf::ZIP_COMPRESSION;
}

// The channels a lossy (DWA) file may hold: colour and coverage. OpenEXR's DWA compresses
// R, G, B (and any channel named *.R, *.Y, ...) with a lossy DCT and A losslessly
// (ImfDwaCompressor's channel rules), so AOVs would be damaged by name: they are refused.
bool lossy_allowed(const render::Channel& c) {
  return !c.integer && (c.name == "R" || c.name == "G" || c.name == "B" || c.name == "A");
}

} // namespace

void round_as_stored(render::Image& image, const WriteOptions& options) {
  if (!options.half_aovs) return;
  for (render::Channel& c : image.channels)
    if (c.half_ok && !c.integer)
      for (float& v : c.data)
        v = float(half(v)); // the conversion prepare_exr writes
}

namespace {

// An image ready to be written: its header and a frame buffer over its channels (and the
// HALF copies of the channels written as half).
struct PreparedExr {
  Imf::Header header;
  Imf::FrameBuffer fb;
  std::vector<std::vector<half>> halves;
  int height = 0;
};

std::unique_ptr<PreparedExr> prepare_exr(const render::Image& img, const std::filesystem::path& path,
                                         const WriteOptions& options) {
  check_exr_extension(path);
  if (img.width <= 0 || img.height <= 0 || img.channels.empty())
    throw IoError(path.string() + ": nothing to write (empty image)");
  const std::size_t npix = std::size_t(img.width) * std::size_t(img.height);
  auto p = std::make_unique<PreparedExr>();
  p->header = Imf::Header(img.width, img.height);
  p->height = img.height;
  Imf::Header& header = p->header;
  header.compression() = to_imf(options.compression);
  // zlib level 1 for ZIP and ZIPS by default, not OpenEXR 3.1's 4 (WriteOptions). Set
  // here, so that the bytes do not follow a library's default either.
  if (options.zip_level < 1 || options.zip_level > 9)
    throw IoError(path.string() + ": zip level " + std::to_string(options.zip_level) + " is not in 1-9");
  header.zipCompressionLevel() = options.zip_level;
  // The HALF copies of the half_ok channels where asked; float channels are written from
  // their own storage (planar, so a slice is the channel's vector with a stride of one float).
  Imf::FrameBuffer& fb = p->fb;
  try {
    for (const render::Attribute& a : img.attributes)
      add_attribute(header, a);
    for (const render::Channel& c : img.channels) {
      if (c.data.size() != npix)
        throw IoError("channel " + c.name + " has " + std::to_string(c.data.size()) + " values, expected " +
                      std::to_string(npix));
      if (header.channels().findChannel(c.name)) throw IoError("channel " + c.name + " appears twice");
      if (scene::is_lossy(options.compression) && !lossy_allowed(c))
        throw IoError(std::string(scene::to_string(options.compression)) +
                      " is lossy, for colour only: refused for channel " + c.name +
                      " (AOVs and ids are written losslessly)");
      if (c.integer)
        for (float v : c.data)
          check_id(v, c.name);
      if (options.half_aovs && c.half_ok && !c.integer) {
        std::vector<half>& hv = p->halves.emplace_back(npix);
        for (std::size_t i = 0; i < npix; ++i)
          hv[i] = half(c.data[i]);
        header.channels().insert(c.name, Imf::Channel(Imf::HALF));
        fb.insert(c.name, Imf::Slice(Imf::HALF, reinterpret_cast<char*>(hv.data()), sizeof(half),
                                     sizeof(half) * std::size_t(img.width)));
      } else {
        header.channels().insert(c.name, Imf::Channel(Imf::FLOAT));
        fb.insert(c.name,
                  Imf::Slice(Imf::FLOAT, const_cast<char*>(reinterpret_cast<const char*>(c.data.data())),
                             sizeof(float), sizeof(float) * std::size_t(img.width)));
      }
    }
  } catch (const IoError& e) {
    throw IoError(path.string() + ": " + e.what());
  } catch (const std::exception& e) { // an attribute name Imf refuses (empty, say)
    throw IoError(path.string() + ": " + e.what());
  }
  return p;
}

void write_prepared(util::OutputFile& f, const PreparedExr& p, int threads,
                    WriteOptions::ZipEncoder encoder) {
  const Imf::Compression c = p.header.compression();
  if (encoder != WriteOptions::ZipEncoder::OpenExrZlib &&
      (c == Imf::ZIP_COMPRESSION || c == Imf::ZIPS_COMPRESSION)) {
    // libdeflate: its streams are a function of the block alone. ISA-L, about 3.4 times as
    // fast at level 1, is not relray's encoder: in relray's process the same block
    // sometimes compresses to another valid stream (docs/outputs.md), so the same render
    // would not always write the same bytes.
    const bool isal = encoder == WriteOptions::ZipEncoder::IsalLevel1 && c == Imf::ZIP_COMPRESSION &&
                      p.header.zipCompressionLevel() == 1;
    write_zip_exr(f, p.header, p.fb, threads,
                  isal ? util::DeflateEncoder::Isal : util::DeflateEncoder::Libdeflate);
    return;
  }
  ExrStream stream(f);
  {
    Imf::OutputFile out(stream, p.header, threads);
    out.setFrameBuffer(p.fb);
    out.writePixels(p.height);
  } // the destructor writes the line-offset table
  stream.rethrow_error();
}

} // namespace

void write_exr(const render::Image& img, const std::filesystem::path& path, const WriteOptions& options) {
  write_exrs({{&img, path}}, options);
}

void write_exrs(const std::vector<std::pair<const render::Image*, std::filesystem::path>>& files,
                const WriteOptions& options) {
  std::vector<std::unique_ptr<PreparedExr>> prepared;
  for (const auto& [img, path] : files)
    prepared.push_back(prepare_exr(*img, path, options));
  // Line blocks are compressed on `nt` threads (relray's ZIP writer on a TBB arena, the
  // other methods on OpenEXR's global thread pool); each block is compressed on its own
  // and the blocks are written in order, so the file does not depend on the count.
  const int nt = options.threads > 1 ? options.threads : 0;
  if (nt > 0 && Imf::globalThreadCount() != nt) Imf::setGlobalThreadCount(nt);
  try {
    util::AtomicFileSet set;
    for (std::size_t i = 0; i < files.size(); ++i)
      set.add(files[i].second,
              [&](util::OutputFile& f) { write_prepared(f, *prepared[i], nt, options.zip_encoder); });
    set.commit();
  } catch (const util::FileError& e) {
    throw IoError(e.what());
  }
}

void check_writable(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw IoError(path.string() + ": is a folder, expected a file name");
  check_exr_extension(path);
  check_file_name_length(path);
  const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  if (fs::is_directory(parent, ec)) {
    // Probe with a real file: permissions, read-only mounts and quotas all show up here.
    const fs::path probe = util::temp_path_for(path);
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0)
      throw IoError(path.string() + ": cannot write in " + parent.string() + ": " + std::strerror(errno));
    ::close(fd);
    fs::remove(probe, ec);
    return;
  }
  // The folder does not exist yet: write_exr will create it. Check that the nearest
  // existing ancestor is a folder we may write in, without creating anything now (a
  // failed render must leave nothing behind).
  fs::path a = parent;
  while (!a.empty() && !fs::exists(a, ec) && a != a.parent_path())
    a = a.parent_path();
  if (a.empty()) a = ".";
  if (!fs::is_directory(a, ec))
    throw IoError(path.string() + ": cannot create folder " + parent.string() + ": " + a.string() +
                  " is not a folder");
  if (::access(a.c_str(), W_OK | X_OK) != 0)
    throw IoError(path.string() + ": cannot create folder " + parent.string() + " in " + a.string());
}

render::Image read_exr(const std::filesystem::path& path) {
  render::Image img;
  // A FIFO or device would block or never end: only regular files are read.
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(st) && !std::filesystem::is_regular_file(st))
    throw IoError(path.string() + ": cannot read: not a regular file (a folder, FIFO or device)");
  try {
    // The data window, the chunk tables against the file's size and every chunk that will
    // be read, before Imf allocates its tables (exr_layout.h).
    if (!ec && std::filesystem::exists(st)) {
      const std::uint64_t size = std::filesystem::file_size(path, ec);
      if (ec) throw IoError("its size cannot be read: " + ec.message());
      detail::check_exr_layout(path, size);
    }
    Imf::InputFile in(path.c_str());
    const Imf::Header& h = in.header();
    const Imath::Box2i dw = h.dataWindow();
    const long long w = (long long)dw.max.x - dw.min.x + 1, hgt = (long long)dw.max.y - dw.min.y + 1;
    // Checked by check_exr_layout from the core library's parse of the same header; Imf's
    // parse is not trusted to agree before memory is allocated for it.
    if (w < 1 || hgt < 1 || w * hgt > scene::kMaxPixels)
      throw IoError("its data window is " + std::to_string(w) + "x" + std::to_string(hgt) +
                    " pixels; relray reads images of 1 to 8192 x 8192 pixels");
    img.width = int(w);
    img.height = int(hgt);
    const std::size_t npix = std::size_t(img.width) * std::size_t(img.height);
    // Imf addresses a slice by absolute pixel coordinates: the base is moved back by the
    // data window's origin (in integers, as the pointer would lie outside the buffer).
    const std::ptrdiff_t origin = std::ptrdiff_t(dw.min.x) + std::ptrdiff_t(dw.min.y) * img.width;
    auto base = [origin](void* p, std::size_t size) {
      return reinterpret_cast<char*>(reinterpret_cast<std::uintptr_t>(p) -
                                     std::uintptr_t(origin * std::ptrdiff_t(size)));
    };
    std::vector<std::vector<std::uint32_t>> ids;
    std::vector<std::size_t> uint_channels; // the indices of the channels `ids` holds, in order
    Imf::FrameBuffer fb;
    for (auto it = h.channels().begin(); it != h.channels().end(); ++it) {
      if (it.channel().xSampling != 1 || it.channel().ySampling != 1)
        throw IoError(std::string("channel ") + it.name() + " is subsampled, which relray does not read");
      render::Channel& c = img.channels.emplace_back();
      c.name = it.name();
      c.data.resize(npix);
      // The id AOVs are FLOAT channels of whole numbers (UINT in files written before).
      c.integer = c.name == "object_id" || c.name == "material_id";
      if (it.channel().type == Imf::UINT) {
        c.integer = true;
        uint_channels.push_back(img.channels.size() - 1);
        std::vector<std::uint32_t>& u = ids.emplace_back(npix);
        fb.insert(c.name, Imf::Slice(Imf::UINT, base(u.data(), sizeof(std::uint32_t)), sizeof(std::uint32_t),
                                     sizeof(std::uint32_t) * std::size_t(img.width)));
      } else {
        // HALF and FLOAT channels are read as float (Imf converts).
        fb.insert(c.name, Imf::Slice(Imf::FLOAT, base(c.data.data(), sizeof(float)), sizeof(float),
                                     sizeof(float) * std::size_t(img.width)));
      }
    }
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);
    for (std::size_t k = 0; k < uint_channels.size(); ++k)
      for (std::size_t p = 0; p < npix; ++p)
        img.channels[uint_channels[k]].data[p] = float(ids[k][p]);
    for (auto it = h.begin(); it != h.end(); ++it)
      read_attribute(img, it.name(), it.attribute());
  } catch (const IoError& e) {
    throw IoError(path.string() + ": cannot read: " + e.what());
  } catch (const std::exception& e) {
    // Imf's messages can quote the file's bytes (an attribute name, a type): one printable line.
    throw IoError(path.string() + ": cannot read: " + util::message_line(e.what()));
  }
  return img;
}

} // namespace relray::io
