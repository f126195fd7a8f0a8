// Deterministic, counter-based sampling: every random number is a pure function of
// (seed, pixel, sample), so an image does not depend on the thread count or the order in
// which tiles run.
#pragma once

#include <algorithm>
#include <cstdint>
#include <glm/vec2.hpp>
#include <vector>

namespace relray::render {

// 64-bit mixing hash of a key (the SplitMix64 / MurmurHash3 finaliser).
inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
// wyrand (Wang Yi, the generator of wyhash; Go's runtime uses it): a Weyl counter, state
// += kWyIncrement, and this output function, so its stream from state `key` is
// wymix(key + i kWyIncrement), i = 1, 2, ...: any element in 5 instructions.
inline constexpr std::uint64_t kWyIncrement = 0xa0761d6478bd642full;
inline std::uint64_t wymix(std::uint64_t state) {
#if defined(__x86_64__) && defined(__GNUC__)
  // The same product by one mulq: GCC 12 spills an unsigned __int128's halves to the stack
  // inside the sampler's loops (three instructions a sample).
  std::uint64_t lo = state ^ 0xe7037ed1a0b428dbull, hi;
  asm("mulq %2" : "+a"(lo), "=d"(hi) : "r"(state) : "cc");
  return hi ^ lo;
#else
  const unsigned __int128 t = static_cast<unsigned __int128>(state) * (state ^ 0xe7037ed1a0b428dbull);
  return std::uint64_t(t >> 64) ^ std::uint64_t(t);
#endif
}

// How many independent replicas a pixel's spp samples are split into (docs/outputs.md,
// "Error estimate"): the largest divisor of spp that is at most `requested`, so that the
// replicas are of equal size; where spp has no divisor in [2, requested], spp itself (one
// sample per replica). 1 for spp = 1 or requested = 1 (one pattern: no noise estimate).
std::uint32_t replica_count(std::uint32_t spp, std::uint32_t requested);

// A pixel's spp film points (pbrt's sampler shape: start a pixel, then ask for its samples
// by index), as `replicas` independently scrambled correlated multi-jittered patterns
// (Kensler 2013, "Correlated Multi-Jittered Sampling", for any n) of n = spp / replicas
// points each; sample s belongs to replica s / n. Point j of a replica, with m = floor(
// sqrt n) columns, k = ceil(n / m) rows, c = j % m and r = j / m:
//   x = (X[c] k + Y[r] + jx) / (m k),   y = (j + jy) / n,
// X and Y random permutations of [0, m) and [0, k) drawn per replica, jx and jy jitters
// uniform in [0, 1). So y is stratified over n strata and x over m k substrata (never two
// points in one), and for n = m k each cell of the m x k grid has one point. Kensler's
// outer permutation of j over n is left out: it only reorders a replica's points, and its
// mean is over all of them (a pixel stopped during a replica keeps that replica's first
// y strata: docs/outputs.md). Each point is uniform in x and uniform in its y stratum, so
// each replica's mean is an unbiased estimate of the pixel's integral, independent of the
// others' (their permutations and jitters hash different inputs); the spread of the
// replica means gives the variance of the pixel mean without the bias a per-sample
// variance has under stratification (which overstates it: stratified samples are not
// independent).
//
// Every number is a wyrand output at an index of its own: sample s of pixel p (p = y width
// + x) has wymix(K + (p 2^24 + s + 1) kWyIncrement), its high bits the jitter in x and its
// low bits in y; replica r's permutations are drawn from wymix(K' + (p 2^24 + r + 1)
// kWyIncrement), K and K' hashes of the seed. The object keeps the pixel's index
// and its current replica's permutations (drawn when a sample of another replica is asked
// for: once per n samples in the render loops, which take them in order), so a sample
// costs one hash, a table read and a few multiply-adds; for n <= 16 a replica's
// permutation pair is one of all m! k!, listed once per sampler, so its set-up is one
// hash, and up to 4096 points a replica's cells are laid out in sample order when it is
// drawn. film_points takes batches of 8 or more two points at a time (SSE2), fewer or
// replicas of 2 or 3 points inline one at a time (whole replicas unrolled). The render
// loops take a tile row's whole pixels that fit in a batch by one pixel_row_points call (a
// pixel's set-up a few additions; replicas of up to 16 points unrolled with their pick, of
// 17 to 24 points a grid row at a time from cells in registers) and only the pixels a
// batch splits by start_pixel and film_points: at most 40 instructions a point at any spp
// and replica count (tools/sampler-instructions.sh, GCC 12; docs/architecture.md).
// One per thread (copy it): the render loops take every sample from it.
class PixelSampler {
public:
  // At most 2^24 samples per pixel (scene::kMaxSpp): s < 2^24 in the hash index, and at
  // most 2^25 cells for the fixed-point jitter (point()). `width`: the film's, for the
  // pixel index p = y * width + x.
  PixelSampler(std::uint32_t spp, std::uint32_t replicas, std::uint64_t seed, int width);
  std::uint32_t spp() const { return n_ * replicas_; }
  std::uint32_t replicas() const { return replicas_; }
  std::uint32_t replica_size() const { return n_; } // film points per replica

  // Makes (x, y) the pixel whose samples film_point gives. (Its first replica's
  // permutations are drawn when one of its samples is first asked for: first_ names no
  // replica, so j = s - first_ >= n.)
  void start_pixel(int x, int y) {
    x_ = double(x);
    y_ = double(y);
    index_ = (std::uint64_t(y) * width_ + std::uint64_t(x)) << kSampleBits;
    sample_key_ = seed_key_ + (index_ + 1) * kWyIncrement;
    first_ = kNoReplica;
  }
  // Every film point of the `pixels` pixels (x, y), (x + 1, y), ...: start_pixel(x + q, y)
  // and film_points(0, spp(), fx + q spp(), fy + q spp()) for each q < pixels, bit for
  // bit (the render loops' whole pixels of a tile row). One call for them all, so that a
  // pixel's set-up is a few additions to keys in registers (the next pixel's keys are
  // 2^24 kWyIncrement on) and, for replicas of up to 16 points, a replica's points are
  // unrolled with its permutation pick (sampler.cpp). Afterwards call start_pixel before
  // film_point or film_points.
  void pixel_row_points(int x, int y, std::uint32_t pixels, double* fx, double* fy) {
    row_(*this, x, y, pixels, fx, fy);
  }
  // Sample s of the pixel: a film point in [x, x + 1) x [y, y + 1). Any s < spp in any
  // order (the same point whatever was asked before).
  glm::dvec2 film_point(std::uint32_t s) {
    const std::uint64_t h = wymix(sample_key_ + std::uint64_t(s) * kWyIncrement);
    if (cells_ == 1) return point(0, 0, h); // one point per replica, no permutation
    std::uint32_t j = s - first_;
    if (j >= n_) [[unlikely]] { // another replica (unsigned: also s < first_)
      start_replica(s);
      j = s - first_;
    }
    if (n_ <= kListed) return point(listed_[list_at_ + j], j, h);
    std::uint32_t c = 0, r = j; // j's column and row: j / m by a multiplication (div_)
    if (m_ > 1) {
      r = std::uint32_t((static_cast<unsigned __int128>(div_) * j) >> 64);
      c = j - r * m_;
    }
    return point(x_cells_[c] + y_cells_[r], j, h);
  }
  // Samples s, ..., s + count - 1 of the pixel, film_point(s + i) into fx[i] and fy[i]
  // (bit for bit): the render loops' batches. Two points at a time (SSE2: both x in one
  // register, converted by the 2^52 trick, sampler.cpp), a replica or a grid row a loop.
  void film_points(std::uint32_t s, std::uint32_t count, double* fx, double* fy) {
    // (Pairs from kPairsFrom points on, but not for replicas of 2 or 3 points: their set-up
    // per replica would cost more.)
    if (n_ > kListed || (count >= kPairsFrom && (cells_ == 1 || n_ >= 4)))
      return film_point_pairs(s, count, fx, fy);
    // A few points (a pixel of low spp): inline, one at a time, the pair loops' set-up
    // would cost more. The members the loop reads as locals: the stores through fx and fy
    // could otherwise alias them.
    const double x0 = x_, y0 = y_, x_scale = x_scale_, y_scale = y_scale_;
    std::uint64_t key = sample_key_ + std::uint64_t(s) * kWyIncrement;
    if (cells_ == 1) { // one point per replica, no permutation
      for (std::uint32_t i = 0; i < count; ++i, key += kWyIncrement)
        put(0, 0, wymix(key), x0, y0, x_scale, y_scale, fx[i], fy[i]);
      return;
    }
    std::uint32_t j = s - first_;
    if (j >= n_) [[unlikely]] {
      start_replica(s);
      j = s - first_;
    }
    // Whole replicas of 2 or 3 points (the usual call at 2, 3, 6, 8 and 12 spp), unrolled.
    if (j == 0 && n_ == 2 && count % 2 == 0) return whole<2>(key, count, x0, y0, x_scale, y_scale, fx, fy);
    if (j == 0 && n_ == 3 && count % 3 == 0) return whole<3>(key, count, x0, y0, x_scale, y_scale, fx, fy);
    for (std::uint32_t i = 0; i < count; ++i, ++j, key += kWyIncrement) {
      if (j == n_) { // the next replica
        first_ += n_;
        pick(replica_ + 1);
        j = 0;
      }
      put(listed_[list_at_ + j], std::uint64_t(j) << kJitterBits, wymix(key), x0, y0, x_scale, y_scale, fx[i],
          fy[i]);
    }
  }
  // Whether sample s is the last of its replica (where the film closes a replica mean).
  bool replica_end(std::uint32_t s) const { return (s + 1) % n_ == 0; }

private:
  static constexpr unsigned kSampleBits = 24, kJitterBits = 27;
  // first_ before a pixel's first replica is drawn: s - kNoReplica >= 2^31 > n for s < 2^24.
  static constexpr std::uint32_t kNoReplica = std::uint32_t(1) << 31;
  // pixel_row_points' loops (sampler.cpp): replicas of N listed points, one-point replicas,
  // and any other pixel (start_pixel and film_points each).
  using RowFunction = void (*)(PixelSampler&, int, int, std::uint32_t, double*, double*);
  template <std::uint32_t N>
  static void row_listed(PixelSampler& ps, int x, int y, std::uint32_t pixels, double* fx, double* fy);
  static void row_one_point(PixelSampler& ps, int x, int y, std::uint32_t pixels, double* fx, double* fy);
  static void row_four_columns(PixelSampler& ps, int x, int y, std::uint32_t pixels, double* fx, double* fy);
  static void row_laid_out(PixelSampler& ps, int x, int y, std::uint32_t pixels, double* fx, double* fy);
  static void row_any(PixelSampler& ps, int x, int y, std::uint32_t pixels, double* fx, double* fy);
  static RowFunction row_function(std::uint32_t n, std::uint32_t columns, std::uint64_t cells);
  static constexpr std::uint64_t kJitterMask = (std::uint64_t(1) << kJitterBits) - 1;
  static constexpr std::uint64_t kStratum = std::uint64_t(1) << kJitterBits; // one y stratum, fixed point
  // The point of x cell bits `cell` ((X[c] k + Y[r]) 2^27) and y stratum j with jitter hash
  // h. The jitters are h's top and bottom 27 bits below the stratum's index as a
  // fixed-point number: i 2^27 + jitter < N 2^27 <= 2^52 (N = m k <= 2^25 strata in x, n in
  // y), exact in a double, and times fl(2^-27 / N) at most (1 - 2^-52) (1 + 2^-53) <
  // 1 - 2^-53, so below 1 after rounding. (Signed conversions: one instruction each.)
  glm::dvec2 point(std::uint64_t cell, std::uint32_t j, std::uint64_t h) const {
    const std::uint64_t fx = cell | (h >> (64 - kJitterBits));
    const std::uint64_t fy = (std::uint64_t(j) << kJitterBits) | (h & kJitterMask);
    return {x_ + double(std::int64_t(fx)) * x_scale_, y_ + double(std::int64_t(fy)) * y_scale_};
  }
  // point() for the pixel's numbers in locals, into x and y.
  static void put(std::uint64_t cell, std::uint64_t y_fixed, std::uint64_t h, double x0, double y0,
                  double x_scale, double y_scale, double& x, double& y) {
    const std::uint64_t ix = cell | (h >> (64 - kJitterBits));
    const std::uint64_t iy = y_fixed | (h & kJitterMask);
    x = x0 + double(std::int64_t(ix)) * x_scale;
    y = y0 + double(std::int64_t(iy)) * y_scale;
  }
  // film_points for count / N whole replicas of N points from the current one on.
  template <std::uint32_t N>
  void whole(std::uint64_t key, std::uint32_t count, double x0, double y0, double x_scale, double y_scale,
             double* fx, double* fy) {
    for (std::uint32_t i = 0;;) {
      const std::uint32_t* const cells = listed_.data() + list_at_;
      for (std::uint32_t t = 0; t < N; ++t, key += kWyIncrement)
        put(cells[t], std::uint64_t(t) << kJitterBits, wymix(key), x0, y0, x_scale, y_scale, fx[i + t],
            fy[i + t]);
      if ((i += N) == count) return;
      first_ += N;
      pick(replica_ + 1);
    }
  }
  // film_points two points at a time (sampler.cpp), from kPairsFrom points on.
  void film_point_pairs(std::uint32_t s, std::uint32_t count, double* fx, double* fy);
  static constexpr std::uint32_t kPairsFrom = 8;
  // Makes s's replica the current one: its first sample and its permutations.
  void start_replica(std::uint32_t s);
  // film_points' loops: `count` points of one replica (or of a grid row) whose x cells
  // `cells` gives, from y stratum y_fixed / 2^27 on; and points of one-point replicas.
  struct Pair; // the pixel's numbers, also two at a time (sampler.cpp)
  template <class Cells>
  void run(const Pair& p, std::uint64_t& key, std::uint64_t y_fixed, std::uint32_t count, const Cells& cells,
           double* fx, double* fy) const;
  void run_one_point(const Pair& p, std::uint64_t key, std::uint32_t count, double* fx, double* fy) const;
  template <class View, class Next>
  void replicas_from(const Pair& p, std::uint64_t key, std::uint32_t j, std::uint32_t count, double* fx,
                     double* fy, View cells, Next next);
  // For n <= kListed: replica `replica`'s permutation pair, one of all m! k! by 32 bits of
  // its hash (multiply-shift: bias below m! k! / 2^32).
  void pick(std::uint32_t replica) {
    replica_ = replica;
    const std::uint64_t bits = wymix(table_key_ + (index_ + replica + 1) * kWyIncrement);
    list_at_ = std::uint32_t(((bits >> 32) * pairs_) >> 32) * n_;
  }
  // Draws replica `replica`'s permutations: into x_cells_ and y_cells_, or for small
  // replicas (n <= kListed) as list_at_, the x cells X[j % m] k + Y[j / m] of one
  // permutation pair, chosen among all m! k! of them (listed_).
  void shuffle(std::uint32_t replica);
  // Up to 16 points: m <= 4, k <= 5, at most 720 pairs (n = 13 to 15: 3! 5!), 43 KB.
  static constexpr std::uint32_t kListed = 16;
  // Above that, up to 4096 points: the current replica's cells in sample order (32 KB).
  static constexpr std::uint32_t kRowMajor = 4096;

  std::uint64_t seed_key_, table_key_, width_;
  std::uint32_t replicas_, n_, m_, k_; // replicas, points per replica, columns, rows
  std::uint64_t cells_;                // m k
  std::uint64_t div_;                  // floor(2^64 / m) + 1: j / m = (div_ j) >> 64 (Lemire 2019)
  double x_scale_, y_scale_;           // 2^-27 / (m k), 2^-27 / n
  std::vector<std::uint64_t> x_cells_,
      y_cells_; // X[c] k 2^27, Y[r] 2^27 of the current replica (at least 5, and one spare)
  std::vector<std::uint64_t> replica_cells_; // for n <= kRowMajor: X[c] k 2^27 + Y[r] 2^27 + 2^52's bits
  // For n <= kListed: every permutation pair's x cells (X[j % m] k + Y[j / m]) 2^27, n a
  // pair (below 2^32: at most 19 2^27).
  std::vector<std::uint32_t> listed_;
  std::uint64_t pairs_ = 0;   // m! k!
  std::uint32_t list_at_ = 0; // the current pair's first cell in listed_
  double x_ = 0, y_ = 0;
  std::uint64_t index_ = 0;      // the pixel's index times 2^24
  std::uint64_t sample_key_ = 0; // seed_key_ + (index_ + 1) kWyIncrement
  std::uint32_t first_ = 0;      // the first sample of the replica the permutations belong to
  std::uint32_t replica_ = 0;    // first_ / n
  RowFunction row_;              // pixel_row_points' loop for this n
};

} // namespace relray::render
