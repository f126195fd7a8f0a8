#include "relray/render/sampler.h"

#include "relray/scene/limits.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace relray::render {

namespace {
// t[i] = P(i) * scale, i < l, for a random permutation P of [0, l) drawn from `bits`: l <= 3
// in closed form (the small replicas shuffle every few samples), above that a
// Fisher-Yates shuffle from a 64-bit LCG (Knuth's MMIX constants) seeded by `bits`. Each
// draw in [0, i] is a multiply-shift of 32 random bits (bias below (i + 1) / 2^32).
[[gnu::always_inline]] inline void permutation(std::uint32_t* t, std::uint32_t l, std::uint32_t scale,
                                               std::uint64_t bits) {
  switch (l) {
  case 1:
    t[0] = 0;
    return;
  case 2: {
    const std::uint32_t b = std::uint32_t(bits >> 63);
    t[0] = b * scale;
    t[1] = (1 - b) * scale;
    return;
  }
  case 3: {
    // The 6 permutations of {0, 1, 2}, two bits an entry.
    static constexpr std::uint8_t kPerms[6] = {0b100100, 0b011000, 0b100001, 0b001001, 0b010010, 0b000110};
    const std::uint32_t q = kPerms[((bits >> 32) * 6) >> 32];
    t[0] = (q & 3) * scale;
    t[1] = ((q >> 2) & 3) * scale;
    t[2] = (q >> 4) * scale;
    return;
  }
  default:
    break;
  }
  for (std::uint32_t i = 0; i < l; ++i)
    t[i] = i * scale;
  for (std::uint32_t i = l - 1; i > 0; --i) {
    bits = bits * 6364136223846793005ull + 1442695040888963407ull;
    const std::uint32_t j = std::uint32_t(((bits >> 32) * std::uint64_t(i + 1)) >> 32);
    std::swap(t[i], t[j]);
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
}

void PixelSampler::start_replica(std::uint32_t s) {
  first_ = s - s % n_;
  if (cells_ > 1) shuffle(s / n_);
}

void PixelSampler::shuffle(std::uint32_t replica) {
  replica_ = replica;
  const std::uint64_t bits = wymix(table_key_ + (index_ + replica + 1) * kWyIncrement);
  const std::uint32_t m = m_, k = k_, n = n_;
  // y from the low half's draw (k <= 3) or a second output: the LCG streams of two seeds
  // one LCG step apart would be one stream.
  const std::uint64_t y_bits = k <= 3 ? bits << 32 : wymix(bits);
  if (n <= kListed) { // m <= 4, k <= 5: into locals, then each point's cell
    std::uint32_t x[4], y[5];
    permutation(x, m, k, bits);
    permutation(y, k, 1, y_bits);
    for (std::uint32_t j = 0, r = 0; j < n; ++r)
      for (std::uint32_t c = 0; c < m && j < n; ++c, ++j)
        cell_list_[j] = x[c] + y[r];
    return;
  }
  permutation(x_cells_.data(), m, k, bits);
  permutation(y_cells_.data(), k, 1, y_bits);
}

void PixelSampler::film_points(std::uint32_t s, std::uint32_t count, double* fx, double* fy) {
  // The members the loops read, as locals: the stores through fx and fy could otherwise
  // alias them (reloaded per sample).
  const double x0 = x_, y0 = y_, x_scale = x_scale_, y_scale = y_scale_;
  std::uint64_t key = sample_key_ + std::uint64_t(s) * kWyIncrement;
  // point() with the key stepped and the outputs stored.
  const auto emit = [&](std::uint64_t cell, std::uint64_t y_fixed) {
    const std::uint64_t h = wymix(key);
    key += kWyIncrement;
    const std::uint64_t ix = (cell << kJitterBits) | (h >> (64 - kJitterBits));
    const std::uint64_t iy = y_fixed | (h & kJitterMask);
    *fx++ = x0 + double(std::int64_t(ix)) * x_scale;
    *fy++ = y0 + double(std::int64_t(iy)) * y_scale;
  };
  if (cells_ == 1) { // one point per replica, no permutation
    for (std::uint32_t i = 0; i < count; ++i)
      emit(0, 0);
    return;
  }
  std::uint32_t j = s - first_;
  if (j >= n_) {
    start_replica(s);
    j = s - first_;
  }
  for (;;) {
    // This replica's samples j, ..., j + take - 1.
    const std::uint32_t take = std::min(count, n_ - j);
    std::uint64_t y_fixed = std::uint64_t(j) << kJitterBits;
    if (n_ <= kListed) {
      for (std::uint32_t i = j; i < j + take; ++i, y_fixed += std::uint64_t(1) << kJitterBits)
        emit(cell_list_[i], y_fixed);
    } else {
      // A row of the grid at a time: column c of row r.
      const std::uint32_t* const x_cells = x_cells_.data();
      std::uint32_t r = j / m_, c = j - r * m_, left = take;
      while (left > 0) {
        const std::uint32_t row = std::min(left, m_ - c);
        const std::uint64_t y_cell = y_cells_[r];
        for (const std::uint32_t *x = x_cells + c, *end = x + row; x != end;
             ++x, y_fixed += std::uint64_t(1) << kJitterBits)
          emit(*x + y_cell, y_fixed);
        left -= row;
        c = 0;
        ++r;
      }
    }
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
