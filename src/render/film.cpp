#include "relray/render/film.h"

#ifdef __linux__
#include <sys/mman.h>
#endif

#include "relray/spectral/colour.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <limits>
#include <stdexcept>

namespace relray::render {

namespace {

// The Rec.709 luminance row (Y of linear Rec.709 RGB; BT.709 luma weights).
constexpr glm::dvec3 kLuminanceRow(0.2126, 0.7152, 0.0722);

} // namespace

// The AOVs, in channel order. Misses: depth +infinity, normal 0, ids 0. The column after
// `integer` is half_ok: only the unit vectors may be written as HALF (output.half_aovs):
// D reaches 1e38 and stderr is in cd/m^2 (1e11 in the paper scenes), both beyond half's
// 65504; depth and ids need float32's exactness.
const std::vector<AovSpec>& aov_table() {
  static const std::vector<AovSpec> table = {
      {.aov = scene::Aov::Doppler,
       .channels = {"doppler.D"},
       .unit = "1",
       .doc = "Doppler factor of the pixel-centre ray (lambda_obs = D lambda_world)",
       .value = [](const CentreSample& c, const PixelEstimate&, int) { return c.doppler; }},
      // D itself leaves float32 past |ln D| ~ 87 (subnormal, then 0, forward; clamped
      // backward); its logarithm, taken in double, is exact over the whole accepted range
      // (|ln D| <= 700.7 at the loader's eta cap).
      {.aov = scene::Aov::LogDoppler,
       .channels = {"doppler.lnD"},
       .unit = "1",
       .doc = "natural logarithm of the centre ray's Doppler factor, exact where D leaves float32",
       .value = [](const CentreSample& c, const PixelEstimate&,
                   int) { return c.has_ray ? std::log(c.doppler) : 0.0; }},
      {.aov = scene::Aov::Depth,
       .channels = {"Z"},
       .unit = "scene units",
       .doc = "world-frame distance to the first hit along the centre ray (+inf = no hit)",
       .needs_trace = true,
       // +infinity where nothing is hit, so that a depth composite puts the sky behind
       // everything (the convention of OpenEXR's deep and Z compositing: larger is farther).
       .value = [](const CentreSample& c, const PixelEstimate&,
                   int) { return c.hit ? c.depth : std::numeric_limits<double>::infinity(); }},
      {.aov = scene::Aov::WorldDirection,
       .channels = {"world_dir.X", "world_dir.Y", "world_dir.Z"},
       .unit = "unit vector",
       .doc = "world-frame centre direction",
       .half_ok = true,
       .value = [](const CentreSample& c, const PixelEstimate&, int k) { return c.world_direction[k]; }},
      {.aov = scene::Aov::Normal,
       .channels = {"N.X", "N.Y", "N.Z"},
       .unit = "unit vector",
       .doc = "world normal facing the viewer (0 = no hit)",
       .needs_trace = true,
       .half_ok = true,
       .value = [](const CentreSample& c, const PixelEstimate&, int k) { return c.hit ? c.normal[k] : 0.0; }},
      // Ids are whole numbers in FLOAT channels: 0 = no hit, otherwise 1 + the index, so that
      // a compositor's 0 is the background. At most 2^24 (kMaxExactId), where every integer is
      // a float32; the render plan refuses scenes with more objects or materials.
      {.aov = scene::Aov::ObjectId,
       .channels = {"object_id"},
       .unit = "1 + index",
       .doc = "1 + index into objects of the centre ray's first hit (0 = no hit)",
       .needs_trace = true,
       .integer = true,
       .value = [](const CentreSample& c, const PixelEstimate&,
                   int) { return c.hit ? double(c.object) + 1.0 : 0.0; }},
      {.aov = scene::Aov::MaterialId,
       .channels = {"material_id"},
       .unit = "1 + index",
       .doc =
           "1 + index of the hit material in the order of materials (a checker's square's own; 0 = no hit)",
       .needs_trace = true,
       .integer = true,
       .value = [](const CentreSample& c, const PixelEstimate&,
                   int) { return c.hit && c.material >= 0 ? double(c.material) + 1.0 : 0.0; }},
      // From the spread of the replica means (sampler.h); stderr.Y from the replica means'
      // luminances (channel covariances included): the per-pixel term of the image's
      // relative_noise.
      {.aov = scene::Aov::Stderr,
       .channels = {"stderr.R", "stderr.G", "stderr.B", "stderr.Y"},
       .unit = "as R, G, B; Y in cd/m^2",
       .doc = "standard error of the pixel mean per channel, and of its luminance, from the spread of "
              "relray:replicas "
              "independent replica means",
       .from_samples = true,
       .value = [](const CentreSample&, const PixelEstimate& e,
                   int k) { return k < 3 ? e.standard_error()[k] : std::sqrt(e.luminance_variance()); }},
      // The per-sample spread over sqrt(n), as if the samples were independent: stratified
      // samples are not, so this overstates the error of a pixel with an edge (by 2x at
      // 16 spp), but it cannot be fooled by replicas that agree because each drew the same
      // strata of a small feature. relray diff's per-pixel test uses it (docs/diff.md).
      {.aov = scene::Aov::SampleStderr,
       .channels = {"sample_stderr.R", "sample_stderr.G", "sample_stderr.B"},
       .unit = "as R, G, B",
       .doc = "sample standard deviation of the pixel's samples over sqrt(spp): the standard error were they "
              "independent "
              "(an upper bound under stratification)",
       .from_samples = true,
       .value = [](const CentreSample&, const PixelEstimate& e,
                   int k) { return e.sample_standard_error()[k]; }},
      // Cryptomatte (render/cryptomatte.h): no channels here, as their number follows
      // output.cryptomatte_depth; Film::add_cryptomatte adds them and the render loop
      // writes them from each sample's primary hit.
      {.aov = scene::Aov::CryptoObject,
       .channels = {},
       .unit = "id, coverage",
       .doc = "Cryptomatte of object names (CryptoObject00.R, G, B, A = id and coverage of ranks 0 and 1, "
              "CryptoObject01 ranks 2 and 3, ...): MurmurHash3 ids, coverage the fraction of samples hitting "
              "the object",
       .from_samples = true},
      {.aov = scene::Aov::CryptoMaterial,
       .channels = {},
       .unit = "id, coverage",
       .doc = "Cryptomatte of material names (CryptoMaterial00.R, G, B, A = id and coverage of ranks 0 and "
              "1, ...), as CryptoObject",
       .from_samples = true},
  };
  return table;
}

const AovSpec& aov_spec(scene::Aov aov) {
  for (const AovSpec& a : aov_table())
    if (a.aov == aov) return a;
  throw std::logic_error("film: the AOV table has no row for " + std::string(scene::to_string(aov)));
}

void check_id_count(scene::Aov aov, std::size_t count) {
  if (count <= kMaxExactId) return;
  const bool obj = aov == scene::Aov::ObjectId;
  throw std::invalid_argument(
      std::string("output.aovs: ") + scene::to_string(aov) + ": the scene has " + std::to_string(count) +
      (obj ? " objects" : " materials") +
      ", but ids are float32 channels, exact only up to 2^24 = 16777216 (id = 1 + index); "
      "leave " +
      scene::to_string(aov) + " out of output.aovs");
}

std::vector<const AovSpec*> aov_specs(const std::vector<scene::Aov>& keys) {
  for (scene::Aov k : keys)
    aov_spec(k); // every key has its row
  std::vector<const AovSpec*> out;
  for (const AovSpec& a : aov_table())
    if (std::find(keys.begin(), keys.end(), a.aov) != keys.end()) out.push_back(&a);
  return out;
}

// Var(mean of K replica means) = s^2 / K, s^2 = m2 / (K - 1) the replica means' sample
// variance: m2 / (K (K - 1)).
glm::dvec3 PixelEstimate::standard_error() const {
  const double k = double(replicas);
  return replicas > 1 ? glm::sqrt(replica_m2 / (k * (k - 1.0))) : glm::dvec3(0.0);
}

glm::dvec3 PixelEstimate::sample_standard_error() const {
  const double s = double(sample_n);
  return sample_n > 1 ? glm::sqrt(sample_m2 / (s * (s - 1.0))) : glm::dvec3(0.0);
}

double PixelEstimate::luminance_variance() const {
  const double k = double(replicas);
  return replicas > 1 ? replica_m2_y / (k * (k - 1.0)) : 0.0;
}

namespace {
// A film-sized buffer of n copies of `value`. The first touch of fresh memory costs a page
// fault per 4 KiB page, which on virtual machines such as the development machine (about
// 13 us each) made a 1920x1080 film cost 0.2 s before the first ray; where the kernel
// offers transparent huge pages on request (`madvise` mode), the buffer asks for them,
// one fault per 2 MiB. Only a hint: the contents are the same either way.
template <class T> std::vector<T> film_buffer(size_t n, T value) {
  std::vector<T> v;
  v.reserve(n);
#ifdef __linux__
  constexpr size_t kLarge = size_t(4) << 20, kPage = 4096;
  if (n * sizeof(T) >= kLarge) {
    const std::uintptr_t b = reinterpret_cast<std::uintptr_t>(v.data());
    const std::uintptr_t lo = (b + kPage - 1) & ~(kPage - 1), hi = (b + n * sizeof(T)) & ~(kPage - 1);
    if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE); // failure: 4 KiB pages
  }
#endif
  v.assign(n, value);
  return v;
}

} // namespace

Film::Film(int width, int height, const std::vector<scene::Aov>& keys, scene::OutputColourSpace colorspace,
           bool noise_estimate)
    : width_(width), height_(height),
      xyz_to_rgb_(colorspace == scene::OutputColourSpace::AcesCg ? spectral::xyz_to_acescg_matrix()
                                                                 : spectral::xyz_to_rec709_matrix()),
      luminance_row_(kLuminanceRow) {
  // The luminance of an RGB sample: the Y row of RGB -> XYZ (for ACEScg the inverse undoes
  // the Bradford adaptation, so this is the render's own Y); Rec.709 keeps the BT.709 luma
  // weights it always used.
  if (colorspace == scene::OutputColourSpace::AcesCg) {
    const glm::dmat3 to_xyz = glm::inverse(xyz_to_rgb_);
    luminance_row_ = glm::dvec3(to_xyz[0][1], to_xyz[1][1], to_xyz[2][1]);
  }
  if (width <= 0 || height <= 0) throw std::invalid_argument("film: width and height must be >= 1");
  const size_t npix = size_t(width) * size_t(height);
  image_.width = width;
  image_.height = height;
  // R, G, B premultiplied by the coverage A (OpenEXR's convention for RGBA).
  for (const char* n : {"R", "G", "B", "A"})
    image_.channels.push_back(Channel{n, film_buffer(npix, 0.0f)});
  // Channels follow the table's order, whatever order the scene listed the keys in.
  aovs_ = aov_specs(keys);
  for (const AovSpec* a : aovs_) {
    first_channel_.push_back(image_.channels.size());
    // Depth starts at +inf, its no-hit value, so that pixels an interrupt left unrendered
    // (A = 0) lie behind everything too.
    const float initial = a->aov == scene::Aov::Depth ? std::numeric_limits<float>::infinity() : 0.0f;
    for (const char* n : a->channels)
      image_.channels.push_back(Channel{n, film_buffer(npix, initial), a->integer, a->half_ok});
    needs_centre_ray_ = needs_centre_ray_ || !a->from_samples;
    needs_centre_trace_ = needs_centre_trace_ || a->needs_trace;
  }
  sample_spread_ = std::find(keys.begin(), keys.end(), scene::Aov::SampleStderr) != keys.end();
  for (Channel& ch : image_.channels)
    data_.push_back(ch.data.data()); // moving image_ out in develop() keeps the buffers
  if (!noise_estimate) return;
  luminance_ = film_buffer(npix, 0.0);
  variance_ = film_buffer(npix, 0.0);
  samples_ = film_buffer(npix, std::uint32_t(0));
}

SampleFate Film::add_unusual(PixelEstimate& e, const glm::dvec3& xyz_in) const {
  // (e.taken is counted by add_sample.)
  if (std::isnan(xyz_in.x) || std::isnan(xyz_in.y) || std::isnan(xyz_in.z)) return SampleFate::Dropped;
  // Overflow of double (T/D beyond double at eta ~ 700 looking forward; or an XYZ whose RGB
  // overflows): the value is larger than anything float32 can hold, so it is clamped, not
  // dropped, and as a whole, so that its colour survives (docs/outputs.md, "Numerical
  // trouble"): an infinite component is taken at its least possible size, DBL_MAX, and the
  // colour scaled as a whole so that its largest output (RGB) component is the float
  // maximum, as a pixel beyond float32 is (fit_colour). The integrator hands over an
  // overflowing sample in exactly that form (its largest component inf, the others their
  // ratio to it times DBL_MAX: render/integrator.cpp), so its colour is kept exactly. At
  // the float maximum the pixel's mean and variance stay finite in double.
  constexpr double dmax = std::numeric_limits<double>::max();
  const glm::dvec3 xyz = glm::clamp(xyz_in, glm::dvec3(-dmax), glm::dvec3(dmax));
  const double peak = std::max({std::abs(xyz.x), std::abs(xyz.y), std::abs(xyz.z)});
  glm::dvec3 rgb = xyz_to_rgb_ * (xyz / peak); // |xyz / peak| <= 1: no overflow
  const double top = std::max({std::abs(rgb.x), std::abs(rgb.y), std::abs(rgb.z)});
  if (!(top > 0.0) || !finite(rgb)) return SampleFate::Dropped; // (cannot happen: the matrix is invertible)
  for (int k = 0; k < 3; ++k) // the largest exactly at the float maximum, the rest in proportion
    rgb[k] = std::abs(rgb[k]) == top ? std::copysign(kFloatMax, rgb[k])
                                     : std::clamp(rgb[k] * (kFloatMax / top), -kFloatMax, kFloatMax);
  accumulate(e, rgb);
  return SampleFate::Clamped;
}

glm::dvec3 Film::fit_colour(const glm::dvec3& v, double& factor, std::uint64_t& clamped) {
  // The pixel's colour as a whole (docs/outputs.md, "Numerical trouble"): beyond the float
  // range it is scaled by one factor, so that its largest component is the float maximum
  // and the ratios between the channels (its chromaticity, the sign of its luminance) are
  // kept; clamping each channel alone would turn an out-of-gamut red beyond float32
  // (R > 0 > G, B) into +-3.4e38 and a negative luminance. A mean that overflowed double
  // (finite samples near DBL_MAX summed) is taken at DBL_MAX, as a sample is.
  factor = 1.0;
  if (std::abs(v.x) <= kFloatMax && std::abs(v.y) <= kFloatMax && std::abs(v.z) <= kFloatMax) return v;
  constexpr double dmax = std::numeric_limits<double>::max();
  glm::dvec3 c = v;
  for (int k = 0; k < 3; ++k)
    if (std::isnan(c[k])) c[k] = 0.0; // (+inf + -inf in a sum: no colour left in that channel)
  c = glm::clamp(c, glm::dvec3(-dmax), glm::dvec3(dmax));
  const double peak = std::max({std::abs(c.x), std::abs(c.y), std::abs(c.z)});
  factor = kFloatMax / peak;
  clamped += 3; // all three values are written other than as computed
  glm::dvec3 out;
  for (int k = 0; k < 3; ++k) // the largest exactly at the float maximum, the rest in proportion
    out[k] = std::abs(c[k]) == peak ? std::copysign(kFloatMax, c[k])
                                    : std::clamp(c[k] * factor, -kFloatMax, kFloatMax);
  return out;
}

SampleFate Film::commit_general(int x, int y, const glm::dvec3& xyz) {
  PixelEstimate e;
  const SampleFate fate = add_sample(e, xyz);
  commit(x, y, e, CentreSample{});
  return fate;
}

void Film::add_no_ray(PixelEstimate& e) const {
  add_sample(e, glm::dvec3(0.0));
  ++e.no_ray;
}

void Film::add_cryptomatte(scene::Aov aov, std::vector<float> ids, int depth) {
  if (!cryptomatte_) cryptomatte_ = std::make_unique<CryptomatteFilm>();
  const size_t npix = size_t(width_) * size_t(height_);
  std::vector<float*> channels;
  for (std::string& n : cryptomatte_channels(cryptomatte_layer(aov), depth)) {
    image_.channels.push_back(Channel{std::move(n), film_buffer(npix, 0.0f)});
    channels.push_back(image_.channels.back().data.data()); // kept when image_ grows or moves
  }
  cryptomatte_->add(aov, std::move(ids), depth, std::move(channels));
}

void Film::add_spectral_output(std::vector<double> nm, const spectral::ColorMatchingFunctions& cmf) {
  spectral_ = std::make_unique<SpectralFilm>(width_, height_, std::move(nm), cmf, xyz_to_rgb_);
}

std::uint64_t Film::commit(int x, int y, PixelEstimate e, const CentreSample& c,
                           const std::vector<double>* spectrum) {
  end_replica(e);
  const size_t p = size_t(y) * size_t(width_) + size_t(x);
  std::uint64_t clamped = 0;
  double factor = 1.0; // the colour's scale to the float range (fit_colour), 1 for nearly every pixel
  const glm::dvec3 mean = e.mean(), colour = fit_colour(mean, factor, clamped);
  for (int k = 0; k < 3; ++k)
    data_[size_t(k)][p] = float(colour[k]);
  data_[3][p] = float(e.coverage());
  // Luminance and the variance of its pixel mean (from the replica means' luminances), for
  // the image's noise estimate; both are exact functions of this pixel's samples.
  if (!luminance_.empty()) {
    luminance_[p] = glm::dot(luminance_row_, mean);
    variance_[p] = e.luminance_variance();
    samples_[p] = e.replicas;
  }
  for (size_t i = 0; i < aovs_.size(); ++i) {
    const AovSpec& a = *aovs_[i];
    for (size_t k = 0; k < a.channels.size(); ++k) {
      double v = a.value(c, e, int(k));
      // The AOVs from the samples are the pixel's error estimates, in its colour's units:
      // where the colour was scaled to fit float32 they are scaled with it, so that the
      // written error relative to the written value stays the pixel's (counted, as the
      // colour is).
      if (factor != 1.0 && a.from_samples && v != 0.0) {
        v *= factor;
        if (std::abs(v) <= kFloatMax) ++clamped; // (beyond it to_float32 counts it)
      }
      // Depth's no-hit +inf is a value, not an overflow: written as it is, not clamped.
      data_[first_channel_[i] + k][p] =
          v == std::numeric_limits<double>::infinity() && a.aov == scene::Aov::Depth
              ? std::numeric_limits<float>::infinity()
              : to_float32(v, clamped);
    }
  }
  if (spectral_ && spectrum)
    clamped += spectral_->commit(p, *spectrum, e.n, float(e.coverage()));
  else if (spectral_)
    spectral_->commit(p, std::vector<double>(spectral_->size(), 0.0), 0, float(e.coverage()));
  if (clamped > 0) clamped_ += clamped; // rare: no contention in the common case
  return clamped;
}

double Film::relative_noise() const {
  // Sums are scaled by the brightest pixel so that they cannot overflow.
  bool some_variance = false;
  for (std::uint32_t n : samples_)
    some_variance = some_variance || n > 1;
  if (!some_variance || luminance_.empty()) return -1.0;
  double peak = 0.0;
  for (double y : luminance_)
    peak = std::max(peak, std::abs(y));
  if (!(peak > 0.0) || !std::isfinite(peak)) return -1.0;
  double sum_y = 0.0, sum_var = 0.0;
  for (size_t p = 0; p < luminance_.size(); ++p) {
    sum_y += luminance_[p] / peak;
    sum_var += variance_[p] / peak / peak;
  }
  const double n = double(luminance_.size());
  const double r = std::sqrt(sum_var / n) / (sum_y / n);
  return std::isfinite(r) && r >= 0.0 ? r : -1.0;
}

FilmOutput Film::develop() && {
  FilmOutput out;
  out.image = std::move(image_);
  out.relative_noise = relative_noise();
  out.clamped_values = clamped_.load();
  if (spectral_) {
    out.clamped_values += spectral_->clamped();
    out.spectral = std::move(*spectral_).develop();
  }
  return out;
}

} // namespace relray::render
