#include "relray/io/exr.h"

#include "atomic_image.h"

#include <OpenImageIO/imageio.h>
#include <atomic>
#include <cctype>
#include <cstdio>
#include <system_error>
#include <unistd.h>

namespace relray::io {

namespace {

void add_attribute(OIIO::ImageSpec& spec, const render::Attribute& a) {
  using T = render::Attribute::Type;
  switch (a.type) {
  case T::String:
    spec.attribute(a.name, a.s);
    break;
  case T::Int:
    spec.attribute(a.name, int(a.i));
    break; // EXR attributes are 32-bit ints
  case T::Double:
    spec.attribute(a.name, OIIO::TypeDesc::DOUBLE, &a.d);
    break;
  case T::FloatVector:
    spec.attribute(a.name, OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, int(a.v.size())), a.v.data());
    break;
  }
}

// relray writes scene-linear OpenEXR only: OpenImageIO would pick the format from the
// extension, and a display image needs tone mapping that does not exist yet, so any other
// extension is refused instead of writing EXR bytes (or a clipped picture) under it.
void check_exr_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext)
    c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".exr")
    throw IoError(path.string() + ": expected an .exr file name (relray writes scene-linear OpenEXR only; " +
                  (ext.empty() ? std::string("no extension given") : "'" + ext + "' is not .exr") + ")");
}

} // namespace

void write_exr(const render::Image& img, const std::filesystem::path& path) {
  check_exr_extension(path);
  if (img.width <= 0 || img.height <= 0 || img.channels.empty())
    throw IoError(path.string() + ": nothing to write (empty image)");
  const int nch = int(img.channels.size());
  OIIO::ImageSpec spec(img.width, img.height, nch, OIIO::TypeDesc::FLOAT);
  spec.channelnames.clear();
  for (const render::Channel& c : img.channels)
    spec.channelnames.push_back(c.name);
  spec.alpha_channel = -1;
  spec.z_channel = -1;
  for (int i = 0; i < nch; ++i)
    if (img.channels[size_t(i)].name == "Z") spec.z_channel = i;
  spec.attribute("compression", "zip");
  for (const render::Attribute& a : img.attributes)
    add_attribute(spec, a);

  // Interleave the planar channels.
  const size_t npix = size_t(img.width) * size_t(img.height);
  std::vector<float> buf(npix * size_t(nch));
  for (size_t p = 0; p < npix; ++p)
    for (size_t c = 0; c < size_t(nch); ++c)
      buf[p * size_t(nch) + c] = img.channels[c].data[p];

  write_image_atomically(path, spec, OIIO::TypeDesc::FLOAT, buf.data(), "openexr");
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
    const fs::path probe = temp_path_for(path);
    FILE* f = std::fopen(probe.c_str(), "wb");
    if (!f) throw IoError(path.string() + ": cannot write in " + parent.string());
    std::fclose(f);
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
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) throw IoError(path.string() + ": cannot read: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  render::Image img;
  img.width = spec.width;
  img.height = spec.height;
  const size_t npix = size_t(spec.width) * size_t(spec.height);
  std::vector<float> buf(npix * size_t(spec.nchannels));
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, buf.data()))
    throw IoError(path.string() + ": cannot read pixels: " + in->geterror());
  for (int c = 0; c < spec.nchannels; ++c) {
    render::Channel ch{spec.channelnames[size_t(c)], std::vector<float>(npix)};
    for (size_t p = 0; p < npix; ++p)
      ch.data[p] = buf[p * size_t(spec.nchannels) + size_t(c)];
    img.channels.push_back(std::move(ch));
  }
  for (const OIIO::ParamValue& p : spec.extra_attribs) {
    const std::string name = p.name().string();
    if (p.type() == OIIO::TypeDesc::STRING)
      img.attributes.push_back(render::Attribute::str(name, p.get_string()));
    else if (p.type() == OIIO::TypeDesc::INT)
      img.attributes.push_back(render::Attribute::integer(name, p.get_int()));
    else if (p.type() == OIIO::TypeDesc::DOUBLE)
      img.attributes.push_back(render::Attribute::real(name, p.get<double>()));
    else if (p.type() == OIIO::TypeDesc::FLOAT)
      img.attributes.push_back(render::Attribute::real(name, p.get<float>()));
  }
  in->close();
  return img;
}

} // namespace relray::io
