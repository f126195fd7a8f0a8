// The film: where pixels live (docs/outputs.md). It owns the channel layout (R, G, B, the
// coverage A, then the AOVs), the table of
// AOVs (the one place their keys, channel names, units and meanings are written), the
// per-pixel estimate and its standard error, the image's noise estimate, the float32
// clamping and its count, and the conversion of XYZ to the output colour space
// (scene-linear Rec.709 with D65 white, or ACEScg). develop() hands an Image to io.
//
// Threads: each pixel is written by one thread (commit), so tiles run in any order and
// the developed bytes do not depend on the thread count.
#pragma once

#include "relray/render/cryptomatte.h"
#include "relray/render/image.h"
#include "relray/render/spectral_film.h"
#include "relray/scene/choices.h"

#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace relray::render {

// What the pixel-centre ray gives the AOVs (docs/outputs.md): its Doppler factor and world
// direction, and its first hit where a trace was asked for.
struct CentreSample {
  bool has_ray = false; // the projection has a ray through the pixel centre
  double doppler = 0.0;
  glm::dvec3 world_direction{0.0};
  bool hit = false;
  double depth = 0.0;
  glm::dvec3 normal{0.0};
  int object = -1;   // index into the scene's objects, -1 = no hit
  int material = -1; // index into its materials (the checker square's), -1 = no hit
};

struct PixelEstimate;

// One row of the AOV table (film.cpp writes each with designated initializers: the flags
// that are not false, by name).
struct AovSpec {
  scene::Aov aov;                    // its output.aovs key: scene::to_string(aov)
  std::vector<const char*> channels; // EXR channel names (none for Cryptomatte: Film::add_cryptomatte)
  const char* unit;                  // for docs and `relray info`
  const char* doc;                   // meaning, as written into the metadata
  bool needs_trace = false;          // needs the centre ray's first hit
  bool from_samples = false;         // filled from the samples, not the centre ray
  bool integer = false;              // an id: whole numbers < 2^24, exact in a float32 channel
  bool half_ok = false;              // output.half_aovs may write it as HALF (|v| <= 1, unit vectors)
  // Channel k's value (nullptr: none).
  double (*value)(const CentreSample&, const PixelEstimate&, int k) = nullptr;
};
const std::vector<AovSpec>& aov_table();

// The largest id an id channel holds exactly: 2^24, past which float32 skips odd integers
// (ids are float channels, docs/outputs.md). An id is 1 + an index, so `count` objects or
// materials fit when count <= 2^24.
inline constexpr std::size_t kMaxExactId = std::size_t(1) << 24;
// Throws std::invalid_argument naming the AOV when `count` ids do not fit (kMaxExactId).
void check_id_count(scene::Aov aov, std::size_t count);
const AovSpec& aov_spec(scene::Aov aov);
// The rows of `keys` in the table's (channel) order: the film's channel order, and the
// plan's AOV list.
std::vector<const AovSpec*> aov_specs(const std::vector<scene::Aov>& keys);

// One pixel's estimate: the sum of its finite samples' RGB, and the spread of its replica
// means (sampler.h, PixelSampler: the spp samples are `replicas` independently
// scrambled CMJ patterns). The variance of the pixel mean is the sample variance of the K
// replica means over K: unbiased, where a per-sample variance overstates the error of
// stratified samples (docs/outputs.md, "Error estimate"). The luminance's variance comes
// from the replica means' luminances, so the channels' covariances are in it.
struct PixelEstimate {
  glm::dvec3 sum{0.0};      // finite samples of the replicas ended so far
  std::uint32_t n = 0;      // samples in the mean (all but the NaN ones)
  std::uint32_t taken = 0;  // film points sampled, with or without a ray, NaN included
  std::uint32_t no_ray = 0; // of those, points where the projection has no ray
  // The replica being added to: its finite samples' sum and count.
  glm::dvec3 replica_sum{0.0};
  std::uint32_t replica_n = 0;
  // Welford's running mean and sum of squares of the ended replicas' means (RGB and Y).
  std::uint32_t replicas = 0;
  glm::dvec3 replica_mean{0.0}, replica_m2{0.0};
  double replica_mean_y = 0.0, replica_m2_y = 0.0;
  // Welford's mean and sum of squares of the samples themselves (only for a film with the
  // sample_stderr AOV: Film::sample_spread_).
  std::uint32_t sample_n = 0;
  glm::dvec3 sample_mean{0.0}, sample_m2{0.0};

  // The pixel mean: the mean of every finite sample (of ended replicas: Film::end_replica).
  glm::dvec3 mean() const { return n > 0 ? sum / double(n) : glm::dvec3(0.0); }
  // The alpha channel: the fraction of the pixel's film points that have a ray (0 for a
  // pixel never sampled, such as an unfinished tile's).
  // (Every point with a ray, the common case: 1 without the division, which gives 1 too.)
  double coverage() const {
    return no_ray == 0 ? (taken > 0 ? 1.0 : 0.0) : double(taken - no_ray) / double(taken);
  }
  // Standard error of the mean per channel, from the replica means (0 for fewer than two).
  glm::dvec3 standard_error() const;
  // Variance of the pixel's mean luminance, from the replica means (0 for fewer than two).
  double luminance_variance() const;
  // The per-sample standard deviation over sqrt(n) (sample_stderr; 0 without it).
  glm::dvec3 sample_standard_error() const;
};

// What Film::add_sample did with a sample.
enum class SampleFate {
  Added,   // finite, added as it is
  Clamped, // overflowed double (some XYZ component infinite, none NaN): added clamped to
           // the float32 maximum, and counted
  Dropped  // NaN: left out of the mean, and counted
};

struct FilmOutput {
  Image image;                      // channels only: metadata is added by the caller
  double relative_noise = -1.0;     // see Film::relative_noise
  std::uint64_t clamped_values = 0; // values clamped to the float32 range, over all commits
  std::optional<Image> spectral;    // the spectral image, where one was asked for
};

class Film {
public:
  // Channels follow the AOV table's order, whatever the order of `aovs`.
  // `colorspace`: the RGB space XYZ is converted to (spectral/colour.h).
  // `noise_estimate`: keep the per-pixel luminance and variance that relative_noise()
  // reduces. A render of one sample per pixel has no variance anywhere (relative_noise is
  // -1 whatever the pixels), so it leaves them out: 20 of the 36 bytes per pixel that
  // each commit writes (render_frame refuses spp > 1 on a film without them).
  Film(int width, int height, const std::vector<scene::Aov>& aovs,
       scene::OutputColourSpace colorspace = scene::OutputColourSpace::Rec709, bool noise_estimate = true);
  Film(const Film&) = delete;
  Film& operator=(const Film&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<const AovSpec*>& aovs() const { return aovs_; }
  bool needs_centre_ray() const { return needs_centre_ray_; }
  bool needs_centre_trace() const { return needs_centre_trace_; }
  bool noise_estimate() const { return !luminance_.empty(); }
  // Adds the spectral image (docs/outputs.md, "Spectral EXR") at these observer
  // wavelengths (nm, increasing), before rendering.
  void add_spectral_output(std::vector<double> wavelengths_nm, const spectral::ColorMatchingFunctions& cmf);
  const SpectralFilm* spectral() const { return spectral_.get(); }
  // Adds a Cryptomatte AOV's channels (render/cryptomatte.h: `depth` ranks, `ids` the id of
  // each object or material index), before rendering; the cryptomatte keys of `aovs` have
  // no channels until then. The render loop commits them (CryptomatteFilm::commit).
  void add_cryptomatte(scene::Aov aov, std::vector<float> ids, int depth);
  const CryptomatteFilm* cryptomatte() const { return cryptomatte_.get(); }

  // Adds one XYZ sample to a pixel's estimate, in the output colour space. A sample that
  // overflowed double (+-inf components, or an RGB beyond double) is scaled as a whole,
  // an infinite component taken as DBL_MAX, so that its largest XYZ component is the
  // float maximum 3.4e38 and its colour is kept: the brightest pixels come out at the
  // float maximum, not black. A NaN sample is dropped. The caller counts both (SampleFate).
  // Inline: the render loop adds every sample; finite samples (the common case) are added
  // here, the rest by add_unusual.
  SampleFate add_sample(PixelEstimate& e, const glm::dvec3& xyz) const {
    ++e.taken;
    const glm::dvec3 rgb = xyz_to_rgb_ * xyz;
    if (!(finite(xyz) && finite(rgb))) return add_unusual(e, xyz);
    accumulate(e, rgb);
    return SampleFate::Added;
  }
  // add_sample for `count` samples in a row, xyz[0] .. xyz[count - 1], of one replica (no
  // end_replica between them): the same sums, with the replica's sum and count kept in
  // registers between samples. Adds the samples clamped and dropped (SampleFate) to the
  // counts given.
  void add_samples(PixelEstimate& e, const glm::dvec3* xyz, std::uint32_t count, std::uint64_t& clamped,
                   std::uint64_t& dropped) const {
    const auto tally = [&](SampleFate f) {
      clamped += f == SampleFate::Clamped ? 1 : 0;
      dropped += f == SampleFate::Dropped ? 1 : 0;
    };
    if (sample_spread_) {
      for (std::uint32_t k = 0; k < count; ++k)
        tally(add_sample(e, xyz[k]));
      return;
    }
    const std::uint32_t taken = e.taken;
    glm::dvec3 sum = e.replica_sum;
    std::uint32_t n = e.replica_n;
    const glm::dmat3 m = xyz_to_rgb_; // (in registers: e's stores may alias the film's)
    for (std::uint32_t k = 0; k < count; ++k) {
      const glm::dvec3 rgb = m * xyz[k];
      // (v - v is +0 for finite v and NaN otherwise: one test for all six components.)
      const glm::dvec3 f = (xyz[k] - xyz[k]) + (rgb - rgb);
      if (f.x + f.y + f.z == 0.0) [[likely]] {
        sum += rgb;
        ++n;
        continue;
      }
      e.replica_sum = sum; // add_sample's unusual path, on e as it would be now
      e.replica_n = n;
      e.taken = taken + k;
      tally(add_sample(e, xyz[k]));
      sum = e.replica_sum;
      n = e.replica_n;
    }
    e.replica_sum = sum;
    e.replica_n = n;
    e.taken = taken + count;
  }
  // A pixel's only sample, added and committed at once (the 1-spp render loop): the same
  // pixel as add_sample on a fresh estimate, then commit without a centre sample. A plain
  // film (no AOVs, noise estimate or spectral image) with a finite sample writes its
  // colour and coverage straight from registers; everything else takes that general path.
  SampleFate commit_only_sample(int x, int y, const glm::dvec3& xyz) {
    const glm::dvec3 rgb = xyz_to_rgb_ * xyz;
    // (v - v is +0 for finite v and NaN otherwise: one test for all six components.)
    const glm::dvec3 f = (xyz - xyz) + (rgb - rgb);
    // (A colour beyond float32 is scaled as a whole there: commit.)
    if (!(plain() && f.x + f.y + f.z == 0.0 && std::abs(rgb.x) <= kFloatMax && std::abs(rgb.y) <= kFloatMax &&
          std::abs(rgb.z) <= kFloatMax))
      return commit_general(x, y, xyz);
    // accumulate()'s first sample and commit()'s writes (0 + rgb, then / 1: -0 becomes +0
    // as there); the coverage of one film point with a ray is 1.
    const glm::dvec3 zero(0.0), mean = zero + rgb;
    const size_t p = size_t(y) * size_t(width_) + size_t(x);
    data_[0][p] = float(mean.x);
    data_[1][p] = float(mean.y);
    data_[2][p] = float(mean.z);
    data_[3][p] = 1.0f;
    return SampleFate::Added;
  }
  // A film point with no ray (outside a fisheye's circle): a black sample, so that the
  // colour is the footprint average premultiplied by coverage, as OpenEXR's RGBA is.
  void add_no_ray(PixelEstimate& e) const;
  // Writes pixel (x, y): its estimate and, where the film has AOVs, its centre sample. A
  // colour beyond the float32 range is scaled as a whole to fit (fit_colour), its error
  // AOVs with it; other values beyond it are clamped. Each value written other than as
  // computed is counted; returns how many this pixel had.
  // `spectrum`: with a spectral image, the sum of the samples' spectral radiances
  // (SpectralFilm::add_sample) over the same samples as `e` (nullptr: 0).
  // `e`'s open replica is ended first (end_replica).
  std::uint64_t commit(int x, int y, PixelEstimate e, const CentreSample& c,
                       const std::vector<double>* spectrum = nullptr);

  // Moves the image out (no copy of a full-size film): the film is spent afterwards.
  FilmOutput develop() &&;

  // The rms standard error of pixel luminance over the mean pixel luminance (the error a
  // viewer of the image sees, with the box filter's own sampling); -1 where no estimate
  // exists (fewer than 2 samples in every pixel, a black image, non-finite sums).
  double relative_noise() const;

private:
  static bool finite(const glm::dvec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
  }
  // One more finite sample in the pixel's current replica.
  void accumulate(PixelEstimate& e, const glm::dvec3& rgb) const {
    e.replica_sum += rgb;
    ++e.replica_n;
    if (!sample_spread_) return;
    const glm::dvec3 d = rgb - e.sample_mean;
    e.sample_mean += d / double(++e.sample_n);
    e.sample_m2 += d * (rgb - e.sample_mean);
  }

public:
  // Ends the pixel's current replica (no-op for a replica without finite samples, such as
  // one of NaN only): its sum joins the pixel's, its mean the replicas' running variance.
  // commit() ends the last one itself.
  void end_replica(PixelEstimate& e) const {
    if (e.replica_n == 0) return;
    e.sum += e.replica_sum;
    e.n += e.replica_n;
    const glm::dvec3 m = e.replica_sum / double(e.replica_n);
    const double y = glm::dot(luminance_row_, m);
    const double inv_k = 1.0 / double(++e.replicas);
    const glm::dvec3 d = m - e.replica_mean;
    const double dy = y - e.replica_mean_y;
    e.replica_mean += d * inv_k;
    e.replica_m2 += d * (m - e.replica_mean);
    e.replica_mean_y += dy * inv_k;
    e.replica_m2_y += dy * (y - e.replica_mean_y);
    e.replica_sum = glm::dvec3(0.0);
    e.replica_n = 0;
  }

private:
  // add_sample for a sample with a NaN or infinite component (xyz or its RGB).
  SampleFate add_unusual(PixelEstimate& e, const glm::dvec3& xyz) const;
  // A pixel colour v within float32: v itself, or beyond it v scaled as a whole so that its
  // largest |component| is the float maximum (`factor` the scale, 1 when none; 3 added to
  // `clamped` then).
  static glm::dvec3 fit_colour(const glm::dvec3& v, double& factor, std::uint64_t& clamped);
  static constexpr double kFloatMax = double(std::numeric_limits<float>::max());
  // No AOVs, noise estimate or spectral image: commit writes R, G, B, A only.
  bool plain() const { return aovs_.empty() && luminance_.empty() && !spectral_; }
  // commit_only_sample through add_sample and commit.
  SampleFate commit_general(int x, int y, const glm::dvec3& xyz);

  int width_, height_;
  glm::dmat3 xyz_to_rgb_;
  glm::dvec3 luminance_row_; // Y of an RGB sample (film.cpp)
  std::vector<const AovSpec*> aovs_;
  std::vector<size_t> first_channel_; // per aovs_ entry
  bool needs_centre_ray_ = false, needs_centre_trace_ = false;
  bool sample_spread_ = false; // the sample_stderr AOV: keep each pixel's per-sample spread
  Image image_;
  std::vector<float*> data_; // image_'s channels' pixels, in channel order (commit writes them)
  // Per-pixel luminance and variance of its mean, reduced in pixel order by develop()
  // (empty without the noise estimate).
  std::vector<double> luminance_, variance_;
  std::vector<std::uint32_t> samples_; // per pixel, its replicas with finite samples (likewise)
  std::atomic<std::uint64_t> clamped_{0};
  std::unique_ptr<SpectralFilm> spectral_;
  std::unique_ptr<CryptomatteFilm> cryptomatte_;
};

} // namespace relray::render
