// Deterministic, counter-based sampling: every random number is a pure function of
// (seed, pixel, sample, dimension), so an image does not depend on the thread count or
// the order in which tiles run.
#pragma once

#include <cstdint>
#include <glm/vec2.hpp>

namespace relray::render {

// 64-bit mixing hash of a key (the SplitMix64 / MurmurHash3 finaliser). Inline: the
// render loop hashes every pixel and sample.
inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
// The scramble of pixel p's CMJ pattern (p = y * width + x) under a render seed: every
// loop that samples pixel p takes its pattern from here.
inline std::uint32_t pixel_pattern(std::uint64_t seed, std::uint64_t p) {
  return std::uint32_t(mix64(seed ^ mix64(p)));
}
// Sample s of n of a correlated multi-jittered pattern in [0, 1)^2 (Kensler 2013,
// "Correlated Multi-Jittered Sampling"): stratified in x and y jointly and in each
// dimension on its own, for any n. `pattern` selects an independent scramble.
glm::dvec2 cmj_sample(std::uint32_t s, std::uint32_t n, std::uint32_t pattern);

// The jitter of sample s in a pattern scrambled by p: 53 hashed bits, in [0, 1).
inline double cmj_jitter(std::uint32_t s, std::uint32_t p) {
  return double(mix64((std::uint64_t(p) << 32) | s) >> 11) * 0x1.0p-53;
}

// The same pattern with its grid (m columns, k rows, from n) worked out once, for the
// render loop: sample(s, pattern) == cmj_sample(s, n, pattern), bit for bit.
class CmjPattern {
public:
  explicit CmjPattern(std::uint32_t n);
  glm::dvec2 sample(std::uint32_t s, std::uint32_t pattern) const {
    // One sample per pixel: s = sx = sy = 0 and the divisions are by 1, so the point is
    // (0 + (0 + jx)) and (0 + jy): the jitters themselves (in [0, 1), where 0 + j is j).
    // Inline: the render loop takes one per pixel.
    if (n_ == 1) return {cmj_jitter(0, pattern * 0x967a889bu), cmj_jitter(0, pattern * 0x368cc8b7u)};
    return stratified(s, pattern);
  }

private:
  glm::dvec2 stratified(std::uint32_t s, std::uint32_t pattern) const; // n > 1
  std::uint32_t n_, m_, k_;                                            // samples, columns, rows
};

// How many independent replicas a pixel's spp samples are split into (docs/outputs.md,
// "Error estimate"): the largest divisor of spp that is at most `requested`, so that the
// replicas are of equal size; where spp has no divisor in [2, requested], spp itself (one
// sample per replica). 1 for spp = 1 or requested = 1 (one pattern: no noise estimate).
std::uint32_t replica_count(std::uint32_t spp, std::uint32_t requested);

// The scramble of replica r of a pixel whose pattern is `pattern`: replica 0 keeps the
// pixel's own (so one replica is the plain CMJ pattern of spp samples), the others are
// independent hashes of (pattern, r).
inline std::uint32_t replica_pattern(std::uint32_t pattern, std::uint32_t r) {
  return r == 0 ? pattern : std::uint32_t(mix64((std::uint64_t(pattern) << 32) ^ (0x5bd1e995ull + r)) >> 32);
}

// A pixel's spp film points (pbrt's sampler shape: start a pixel, then ask for its samples
// by index), as `replicas` independently scrambled CMJ patterns of spp / replicas points
// each (sample s belongs to replica s / replica_size()). Each replica's mean is an unbiased
// estimate of the pixel's integral, independent of the others', so the spread of the
// replica means gives the variance of the pixel mean without the bias a per-sample
// variance has under stratification (which overstates it: stratified samples are not
// independent). Every point is a pure function of (seed, pixel, sample); the object only
// keeps the pixel's scrambles between calls. Header-inline, one per thread: the render
// loop takes every sample from it.
class PixelSampler {
public:
  // `width`: the film's, for the pixel index p = y * width + x of pixel_pattern.
  PixelSampler(std::uint32_t spp, std::uint32_t replicas, std::uint64_t seed, int width)
      : seed_(seed), width_(std::uint64_t(width)), replicas_(replica_count(spp, replicas)),
        size_(spp / replicas_), cmj_(size_) {}
  std::uint32_t spp() const { return size_ * replicas_; }
  std::uint32_t replicas() const { return replicas_; }
  std::uint32_t replica_size() const { return size_; } // film points per replica

  // Makes (x, y) the pixel whose samples film_point gives.
  void start_pixel(int x, int y) {
    x_ = x;
    y_ = y;
    pattern_ = pixel_pattern(seed_, std::uint64_t(y) * width_ + std::uint64_t(x));
    first_ = 0;
    scramble_ = replica_pattern(pattern_, 0);
  }
  // Sample s of the pixel: a film point in [x, x + 1) x [y, y + 1). Any s < spp in any
  // order; the render loops take them in order, so the replica's scramble is worked out
  // once per replica.
  glm::dvec2 film_point(std::uint32_t s) {
    if (s - first_ >= size_) { // another replica (unsigned: also s < first_)
      const std::uint32_t r = s / size_;
      first_ = r * size_;
      scramble_ = replica_pattern(pattern_, r);
    }
    const glm::dvec2 u = cmj_.sample(s - first_, scramble_);
    return {x_ + u.x, y_ + u.y};
  }
  // Whether sample s is the last of its replica (where the film closes a replica mean).
  bool replica_end(std::uint32_t s) const { return (s + 1) % size_ == 0; }
  // The pixel's pattern (pixel_pattern of its index), for tests.
  std::uint32_t pattern() const { return pattern_; }

private:
  std::uint64_t seed_, width_;
  std::uint32_t replicas_, size_;
  CmjPattern cmj_;
  int x_ = 0, y_ = 0;
  std::uint32_t pattern_ = 0;  // the pixel's
  std::uint32_t first_ = 0;    // the first sample of the replica scramble_ belongs to
  std::uint32_t scramble_ = 0; // replica_pattern(pattern_, first_ / size_)
};

} // namespace relray::render
