#include "relray/io/display.h"

#include "file_output.h"
#include "image_plugin.h"

#include "relray/spectral/colour.h"
#include "relray/spectral/data_path.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>
#include <unistd.h>

namespace relray::io {

namespace {

constexpr const char* kDisplay = "sRGB";
constexpr const char* kSceneLinear = "lin_rec709";

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext)
    c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// The views of `kDisplay` in `config`, which the plugin validates first.
std::vector<std::string> views_of(const std::filesystem::path& config) {
  std::vector<std::string> v;
  const char* err = image_plugin().list_views(
      config.c_str(), kDisplay,
      [](void* ctx, const char* view) { static_cast<std::vector<std::string>*>(ctx)->emplace_back(view); },
      &v);
  if (err) throw IoError(config.string() + ": not a usable OpenColorIO config: " + err);
  return v;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v)
    s += (s.empty() ? "" : ", ") + x;
  return s;
}

} // namespace

struct DisplayTransform::Impl {
  std::filesystem::path config;
  std::string view;
  void* processor = nullptr; // the plugin's, released with close_view
  double white = 1.0;
  ~Impl() {
    if (processor) image_plugin().close_view(processor);
  }
  void apply(float* rgb, std::size_t pixels) const {
    if (const char* err = image_plugin().apply_view(processor, rgb, pixels))
      throw IoError(config.string() + ": view '" + view + "': " + err);
  }
};

DisplayTransform::DisplayTransform(const std::string& view)
    : DisplayTransform(spectral::find_data_file("config.ocio"), view) {}

DisplayTransform::DisplayTransform(const std::filesystem::path& config, const std::string& view)
    : impl_(std::make_unique<Impl>()) {
  impl_->config = config;
  impl_->view = view;
  const std::vector<std::string> views = views_of(config);
  if (std::find(views.begin(), views.end(), view) == views.end())
    throw IoError(config.string() + ": no view '" + view + "' on display " + kDisplay +
                  "; expected one of: " + join(views));
  if (const char* err =
          image_plugin().open_view(config.c_str(), kSceneLinear, kDisplay, view.c_str(), &impl_->processor))
    throw IoError(config.string() + ": view '" + view + "' cannot be built: " + err);
  // The white point: bisection in log2 for the lowest grey whose display value reaches 1
  // (to 1e-6). Every view here is monotone in grey.
  auto shown = [this](double g) {
    float p[3] = {float(g), float(g), float(g)};
    impl_->apply(p, 1);
    return double(p[1]);
  };
  double lo = -40.0, hi = 40.0;
  if (shown(std::exp2(hi)) < 1.0 - 1e-6)
    throw IoError(config.string() + ": view '" + view + "' never reaches display white");
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    (shown(std::exp2(mid)) >= 1.0 - 1e-6 ? hi : lo) = mid;
  }
  impl_->white = std::exp2(hi);
}

DisplayTransform::~DisplayTransform() = default;
DisplayTransform::DisplayTransform(DisplayTransform&&) noexcept = default;
DisplayTransform& DisplayTransform::operator=(DisplayTransform&&) noexcept = default;

const std::string& DisplayTransform::view() const { return impl_->view; }
const std::filesystem::path& DisplayTransform::config() const { return impl_->config; }
double DisplayTransform::white() const { return impl_->white; }

void DisplayTransform::apply(float* rgb, std::size_t pixels) const { impl_->apply(rgb, pixels); }

std::vector<std::string> display_views() { return views_of(spectral::find_data_file("config.ocio")); }

double luminance(double r, double g, double b) { return spectral::rec709_to_xyz(glm::dvec3(r, g, b)).y; }

double luminance_percentile(const render::Image& image, double percentile) {
  const render::Channel *r = image.find("R"), *g = image.find("G"), *b = image.find("B");
  if (!r || !g || !b) throw IoError("luminance_percentile: the image has no R, G, B channels");
  if (!(percentile > 0.0 && percentile <= 100.0))
    throw IoError("luminance_percentile: expected a percentile in (0, 100], got " +
                  std::to_string(percentile));
  std::vector<double> y;
  y.reserve(r->data.size());
  for (std::size_t i = 0; i < r->data.size(); ++i) {
    const double v = luminance(r->data[i], g->data[i], b->data[i]);
    if (std::isfinite(v)) y.push_back(v);
  }
  if (y.empty()) return 0.0;
  std::size_t rank = std::size_t(std::ceil(percentile / 100.0 * double(y.size())));
  rank = std::clamp<std::size_t>(rank, 1, y.size());
  std::nth_element(y.begin(), y.begin() + std::ptrdiff_t(rank - 1), y.end());
  return y[rank - 1];
}

double auto_exposure_ev(double y, double target) {
  if (!(y > 0.0) || !std::isfinite(y)) return 0.0;
  return std::log2(target / y);
}

std::string DisplayStats::summary(const std::filesystem::path& output) const {
  char buf[512];
  std::string ev;
  if (automatic) {
    std::snprintf(buf, sizeof buf,
                  "exposure EV %.4f (auto: Y at percentile %g = %.4g -> 1; reuse with --exposure %.4f)",
                  exposure_ev, percentile, percentile_luminance, exposure_ev);
    ev = buf;
  } else {
    std::snprintf(buf, sizeof buf, "exposure EV %.4f", exposure_ev);
    ev = buf;
  }
  std::snprintf(buf, sizeof buf,
                "%zu of %zu pixels out of gamut (negative component), %zu clipped (> 1 after the view)",
                out_of_gamut, pixels, clipped);
  std::string counts = buf;
  if (nonfinite > 0) counts += ", " + std::to_string(nonfinite) + " not finite (shown black)";
  return "display: view " + view + ", " + ev + ", " + counts + " -> " + output.string();
}

DisplayImage make_display(const render::Image& image, const DisplayTransform& view,
                          const DisplaySettings& settings, const std::string& source) {
  const render::Channel *r = image.find("R"), *g = image.find("G"), *b = image.find("B");
  if (!r || !g || !b) {
    std::string found;
    for (const render::Channel& c : image.channels)
      found += (found.empty() ? "" : ", ") + c.name;
    throw IoError(source + ": expected channels R, G, B for a display image (found: " +
                  (found.empty() ? std::string("none") : found) + ")");
  }
  DisplayImage out;
  out.width = image.width;
  out.height = image.height;
  DisplayStats& st = out.stats;
  st.view = view.view();
  st.white = view.white();
  if (settings.exposure_ev) {
    st.exposure_ev = *settings.exposure_ev;
  } else {
    st.automatic = true;
    st.percentile = settings.percentile;
    st.percentile_luminance = luminance_percentile(image, settings.percentile);
    // Y_P -> scene-linear 1, display white in the standard view, in every view (the
    // filmic view then rolls off what lies above instead of clipping it). Rounded to the 4 decimals the
    // summary prints, so that --exposure with the printed value gives the same image.
    st.exposure_ev = std::round(auto_exposure_ev(st.percentile_luminance, 1.0) * 1e4) / 1e4;
  }
  const double scale = std::exp2(st.exposure_ev);
  const std::size_t n = std::size_t(image.width) * std::size_t(image.height);
  st.pixels = n;
  std::vector<float> buf(3 * n);
  const std::vector<float>* ch[3] = {&r->data, &g->data, &b->data};
  for (std::size_t p = 0; p < n; ++p) {
    bool negative = false, clip = false, bad = false;
    for (int c = 0; c < 3; ++c) {
      const double v = (*ch[c])[p];
      if (!std::isfinite(v)) {
        bad = true;
        continue;
      }
      negative |= v < 0.0;
      const double e = v * scale;
      clip |= e > st.white;
      buf[3 * p + std::size_t(c)] = float(std::clamp(e, -double(FLT_MAX), double(FLT_MAX)));
    }
    if (bad) {
      buf[3 * p] = buf[3 * p + 1] = buf[3 * p + 2] = 0.0f;
      ++st.nonfinite;
      continue;
    }
    st.out_of_gamut += negative;
    st.clipped += clip;
  }
  view.apply(buf.data(), n);
  out.rgb.resize(3 * n);
  for (std::size_t i = 0; i < 3 * n; ++i) {
    const float v = std::isfinite(buf[i]) ? std::clamp(buf[i], 0.0f, 1.0f) : 0.0f;
    out.rgb[i] = std::uint8_t(std::lround(double(v) * 255.0));
  }
  return out;
}

void check_display_name(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  const std::string ext = lower_extension(path);
  if (ext != ".png" && ext != ".jpg" && ext != ".jpeg" && ext != ".tif" && ext != ".tiff")
    throw IoError(path.string() +
                  ": expected a display image name ending in .png, .jpg, .jpeg, .tif or .tiff (" +
                  (ext.empty() ? std::string("no extension given") : "'" + ext + "' is none of them") + ")");
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw IoError(path.string() + ": is a folder, expected a file name");
  check_file_name_length(path);
  fs::path a = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  // The nearest existing ancestor must be a folder we may write in; write_display creates
  // the missing folders (nothing is created now, so a failed render leaves nothing).
  while (!a.empty() && !fs::exists(a, ec) && a != a.parent_path())
    a = a.parent_path();
  if (a.empty()) a = ".";
  if (!fs::is_directory(a, ec)) throw IoError(path.string() + ": " + a.string() + " is not a folder");
  if (::access(a.c_str(), W_OK | X_OK) != 0) throw IoError(path.string() + ": cannot write in " + a.string());
}

void write_display(const DisplayImage& img, const std::filesystem::path& path, const render::Image* source,
                   const std::vector<std::pair<std::string, std::string>>& extra) {
  check_display_name(path);
  if (img.width <= 0 || img.height <= 0 ||
      img.rgb.size() != 3 * std::size_t(img.width) * std::size_t(img.height))
    throw IoError(path.string() + ": nothing to write (empty display image)");
  // Strings stay alive in `text` while `attrs` points at them.
  std::vector<std::pair<std::string, std::string>> text = {{"oiio:ColorSpace", "sRGB"},
                                                           {"Software", "relray " RELRAY_VERSION},
                                                           {"relray:display_view", img.stats.view}};
  // In this order whatever the source's (a render's metadata, or an EXR read back, whose
  // attributes come sorted by name), so the same frame gives the same bytes either way.
  if (source)
    for (const char* want : {"relray:version", "relray:scene_file", "relray:scene_sha256", "DateTime"})
      for (const render::Attribute& a : source->attributes) {
        if (a.type != render::Attribute::Type::String) continue;
        // The EXR's capture date as the TIFF/PNG DateTime (same "YYYY:MM:DD HH:MM:SS"
        // form): a --reproducible EXR's fixed date keeps the display image byte-identical
        // too, where OpenImageIO would stamp the TIFF with the current time.
        const std::string name = a.name == "capDate" ? std::string("DateTime") : a.name;
        if (name == want) {
          text.emplace_back(name, a.s);
          break;
        }
      }
  text.insert(text.end(), extra.begin(), extra.end());
  const std::string ext = lower_extension(path);
  const bool png = ext == ".png", jpeg = ext == ".jpg" || ext == ".jpeg";
  // The EV as a double where the format has a typed attribute for it; PNG keeps only text
  // chunks, so there it is text, the shortest that reads back to the same double.
  char ev[32];
  *std::to_chars(ev, ev + sizeof ev - 1, img.stats.exposure_ev).ptr = '\0';
  if (png) text.insert(text.begin() + 3, {"relray:display_exposure_ev", ev});
  // TIFF and JPEG keep no attribute OpenImageIO does not know (it writes only TIFF tags,
  // EXIF, IPTC and XMP of known names): there the relray:* attributes go into the image
  // description (the TIFF ImageDescription tag, the JPEG comment), one `name=value` a line.
  std::string description;
  if (!png) {
    for (const auto& [name, value] : text) {
      if (name.rfind("relray:", 0) != 0) continue;
      std::string v = value;
      for (char& c : v) // one line each
        if (c == '\n' || c == '\r') c = ' ';
      description += name + "=" + v + "\n";
      // The EV after the view, where PNG has it too.
      if (name == "relray:display_view")
        description += "relray:display_exposure_ev=" + std::string(ev) + "\n";
    }
    text.emplace_back("ImageDescription", description);
  }
  std::vector<RelrayPluginAttribute> attrs;
  for (const auto& [name, value] : text)
    attrs.push_back({name.c_str(), RelrayPluginAttribute::String, value.c_str(), 0, 0.0});
  if (!png)
    attrs.push_back(
        {"relray:display_exposure_ev", RelrayPluginAttribute::Double, nullptr, 0, img.stats.exposure_ev});
  if (jpeg) attrs.push_back({"CompressionQuality", RelrayPluginAttribute::Int, nullptr, 95, 0.0});
  const char* format = png ? "png" : jpeg ? "jpeg" : "tiff";
  const std::string bytes = encode_image(format, img.width, img.height, img.rgb.data(), attrs);
  write_file_atomically(path, [&](util::OutputFile& f) { f.write(bytes); });
}

} // namespace relray::io
