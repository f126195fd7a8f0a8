#include "relray/render/sampler.h"

#include "relray/scene/limits.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace relray::render {

namespace {
// Every permutation of [0, l) for l <= 5 (120 of 5), each packed three bits an entry.
struct SmallPermutations {
  std::array<std::uint16_t, 120> perms[6]{};
  constexpr SmallPermutations() {
    for (std::uint32_t l = 1; l <= 5; ++l) {
      std::array<std::uint32_t, 5> p{0, 1, 2, 3, 4};
      std::uint32_t q = 0;
      do {
        std::uint32_t packed = 0;
        for (std::uint32_t i = 0; i < l; ++i)
          packed |= p[i] << (3 * i);
        perms[l][q++] = std::uint16_t(packed);
      } while (std::next_permutation(p.begin(), p.begin() + l));
    }
  }
};
constexpr SmallPermutations kSmall;
constexpr std::uint32_t kFactorial[6] = {1, 1, 2, 6, 24, 120};

// A draw in [0, l) from 32 random bits by multiply-shift (bias below l / 2^32).
inline std::uint32_t draw(std::uint32_t bits, std::uint64_t l) { return std::uint32_t((bits * l) >> 32); }

// t[i] = P(i) * scale, i < l, for a uniformly drawn permutation P of [0, l): for l <= 5 one
// of the listed ones from 32 bits (`bits`' low half), above that a Fisher-Yates shuffle
// from a 64-bit LCG (Knuth's MMIX constants) seeded by `bits`, each step's high half
// drawing the swap partner.
inline void permutation(std::uint32_t* t, std::uint32_t l, std::uint32_t scale, std::uint64_t bits) {
  if (l <= 5) {
    // (q shifted along: a loop the vectoriser leaves alone, at most 5 short steps.)
    std::uint32_t q = kSmall.perms[l][draw(std::uint32_t(bits), kFactorial[l])];
    for (std::uint32_t i = 0; i < l; ++i, q >>= 3)
      t[i] = (q & 7) * scale;
    return;
  }
  for (std::uint32_t i = 0; i < l; ++i)
    t[i] = i * scale;
  for (std::uint32_t i = l - 1; i > 0; --i) {
    bits = bits * 6364136223846793005ull + 1442695040888963407ull;
    std::swap(t[i], t[draw(std::uint32_t(bits >> 32), i + 1)]);
  }
}
} // namespace

PixelSampler::PixelSampler(std::uint32_t spp, std::uint32_t replicas, std::uint64_t seed, int width)
    : seed_key_(mix64(seed)), table_key_(mix64(seed ^ 0x5bd1e9955bd1e995ull)), width_(std::uint64_t(width)),
      replicas_(replica_count(spp, replicas)), n_(spp / std::max(replicas_, 1u)),
      m_(std::max<std::uint32_t>(1, std::uint32_t(std::sqrt(double(n_))))),
      k_(std::uint32_t((std::uint64_t(n_) + m_ - 1) / m_)), cells_(std::uint64_t(m_) * k_),
      div_(m_ > 1 ? ~std::uint64_t(0) / m_ + 1 : 0),
      x_scale_(std::ldexp(1.0 / double(cells_), -int(kJitterBits))),
      y_scale_(std::ldexp(1.0 / double(std::max(n_, 1u)), -int(kJitterBits))), x_cells_(m_, 0),
      y_cells_(k_, 0) {
  if (spp == 0 || spp > std::uint64_t(scene::kMaxSpp))
    throw std::invalid_argument("PixelSampler: spp " + std::to_string(spp) + " is not in [1, 2^24]");
  if (n_ > kListed || cells_ == 1) return;
  // Every pair (X, Y), pair q = qx k! + qy: its n cells X[j % m] k + Y[j / m].
  pairs_ = kFactorial[m_] * kFactorial[k_];
  listed_.resize(std::size_t(pairs_) * n_);
  for (std::uint32_t qx = 0, at = 0; qx < kFactorial[m_]; ++qx)
    for (std::uint32_t qy = 0; qy < kFactorial[k_]; ++qy)
      for (std::uint32_t j = 0; j < n_; ++j, ++at) {
        const std::uint32_t x = (kSmall.perms[m_][qx] >> (3 * (j % m_))) & 7;
        const std::uint32_t y = (kSmall.perms[k_][qy] >> (3 * (j / m_))) & 7;
        listed_[at] = std::uint8_t(x * k_ + y);
      }
}

void PixelSampler::start_replica(std::uint32_t s) {
  first_ = s - s % n_;
  if (cells_ > 1) shuffle(s / n_);
}

void PixelSampler::shuffle(std::uint32_t replica) {
  if (n_ <= kListed) return pick(replica);
  replica_ = replica;
  const std::uint64_t bits = wymix(table_key_ + (index_ + replica + 1) * kWyIncrement);
  // x from `bits`, y from a second output: the LCG streams of two seeds one LCG step apart
  // would be one stream.
  permutation(x_cells_.data(), m_, k_, bits);
  permutation(y_cells_.data(), k_, 1, wymix(bits));
}

void PixelSampler::film_points_grid(std::uint32_t s, std::uint32_t count, double* fx, double* fy) {
  const double x0 = x_, y0 = y_, x_scale = x_scale_, y_scale = y_scale_; // (see film_points)
  std::uint64_t key = sample_key_ + std::uint64_t(s) * kWyIncrement;
  std::uint32_t j = s - first_;
  if (j >= n_) {
    start_replica(s);
    j = s - first_;
  }
  for (;;) {
    // This replica's samples j, ..., j + take - 1: column c of row r, the row's Y[r] read
    // when a row starts.
    const std::uint32_t* const x_cells = x_cells_.data();
    const std::uint32_t* y_cell = y_cells_.data() + j / m_;
    const std::uint32_t m = m_, take = std::min(count, n_ - j);
    std::uint32_t c = j % m;
    std::uint64_t y_fixed = std::uint64_t(j) << kJitterBits;
    for (std::uint32_t i = 0; i < take; ++i, key += kWyIncrement, y_fixed += kStratum) {
      put(std::uint64_t(x_cells[c]) + *y_cell, y_fixed, wymix(key), x0, y0, x_scale, y_scale, fx[i], fy[i]);
      if (++c == m) {
        c = 0;
        ++y_cell;
      }
    }
    fx += take;
    fy += take;
    count -= take;
    if (count == 0) return;
    first_ += n_; // the next replica
    shuffle(replica_ + 1);
    j = 0;
  }
}

std::uint32_t replica_count(std::uint32_t spp, std::uint32_t requested) {
  if (spp <= 1 || requested <= 1) return 1;
  for (std::uint32_t k = std::min(spp, requested); k >= 2; --k)
    if (spp % k == 0) return k;
  return spp;
}

} // namespace relray::render
