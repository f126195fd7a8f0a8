#include "relray/render/sampler.h"

#include "relray/scene/limits.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace relray::render {

namespace {
constexpr std::uint64_t kTwo52 = 0x4330000000000000ull; // the bits of 2^52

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
inline void permutation(std::uint64_t* t, std::uint32_t l, std::uint64_t scale, std::uint64_t bits) {
  if (l <= 5) {
    // All five entries, unrolled (t has room for 5; those from l on are 0, unused).
    const std::uint32_t q = kSmall.perms[l][draw(std::uint32_t(bits), kFactorial[l])];
    t[0] = (q & 7) * scale;
    t[1] = ((q >> 3) & 7) * scale;
    t[2] = ((q >> 6) & 7) * scale;
    t[3] = ((q >> 9) & 7) * scale;
    t[4] = ((q >> 12) & 7) * scale;
    return;
  }
#if defined(__SSE2__)
  // (Two entries at a time: t has room for l + 1.)
  const __m128i step = _mm_set1_epi64x(std::int64_t(2 * scale));
  __m128i v = _mm_set_epi64x(std::int64_t(scale), 0);
  for (std::uint32_t i = 0; i < l; i += 2, v = _mm_add_epi64(v, step))
    _mm_storeu_si128(reinterpret_cast<__m128i*>(t + i), v);
#else
  for (std::uint32_t i = 0; i < l; ++i)
    t[i] = i * scale;
#endif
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
      y_scale_(std::ldexp(1.0 / double(std::max(n_, 1u)), -int(kJitterBits))),
      x_cells_(std::max(m_, 5u) + 1, 0), y_cells_(std::max(k_, 5u) + 1, 0),
      replica_cells_(n_ > kListed && n_ <= kRowMajor ? std::size_t(m_) * k_ : 0),
      row_(row_function(n_, m_, cells_)) {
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
        listed_[at] = (x * k_ + y) << kJitterBits;
      }
}

void PixelSampler::start_replica(std::uint32_t s) {
  const std::uint32_t replica = s < n_ ? 0 : s / n_; // (a pixel's first: no division)
  first_ = replica * n_;
  if (cells_ > 1) shuffle(replica);
}

#if defined(__SSE2__)
namespace {
// shuffle's layout for m = M columns: `rows` whole rows of M cells X[c] k 2^27 + Y[r] 2^27
// with 2^52's exponent bits (to has room: rows <= k).
template <std::uint32_t M>
inline void lay_out_rows(std::uint64_t* to, const std::uint64_t* x, const std::uint64_t* y,
                         std::uint32_t rows) {
  __m128i xp[M / 2];
  for (std::uint32_t c = 0; c < M / 2; ++c)
    xp[c] = _mm_loadu_si128(reinterpret_cast<const __m128i*>(x + 2 * c));
  const std::uint64_t x_last = x[M - 1];
  for (std::uint32_t r = 0; r < rows; ++r, to += M) {
    const std::uint64_t yr = y[r] | kTwo52;
    const __m128i y2 = _mm_set1_epi64x(std::int64_t(yr));
    for (std::uint32_t c = 0; c < M / 2; ++c)
      _mm_storeu_si128(reinterpret_cast<__m128i*>(to + 2 * c), _mm_add_epi64(xp[c], y2));
    if constexpr (M % 2 == 1) to[M - 1] = x_last + yr;
  }
}
} // namespace
#endif

void PixelSampler::shuffle(std::uint32_t replica) {
  if (n_ <= kListed) return pick(replica);
  replica_ = replica;
  const std::uint64_t bits = wymix(table_key_ + (index_ + replica + 1) * kWyIncrement);
  // x from `bits`, y from a second output: the LCG streams of two seeds one LCG step apart
  // would be one stream.
  permutation(x_cells_.data(), m_, std::uint64_t(k_) << kJitterBits, bits);
  permutation(y_cells_.data(), k_, kStratum, wymix(bits));
  if (n_ > kRowMajor) return;
  // The replica's cells in sample order, with 2^52's exponent bits (film_points' pairs).
  // (Locals: the stores could alias the members. Two at a time by hand: GCC's vectorised
  // loop costs twice as much on rows of 4.)
  std::uint64_t* to = replica_cells_.data();
  const std::uint64_t* const x = x_cells_.data();
  const std::uint64_t* y = y_cells_.data();
  const std::uint32_t m = m_, full_rows = n_ / m, last = n_ - full_rows * m, rows = full_rows + (last != 0);
#if defined(__SSE2__)
  switch (m) { // (n = 17 to 80: whole rows, x's pairs in registers; the last row's extra cells unused)
  case 4:
    return lay_out_rows<4>(to, x, y, rows);
  case 5:
    return lay_out_rows<5>(to, x, y, rows);
  case 6:
    return lay_out_rows<6>(to, x, y, rows);
  case 7:
    return lay_out_rows<7>(to, x, y, rows);
  case 8:
    return lay_out_rows<8>(to, x, y, rows);
  default:
    break;
  }
#endif
  for (std::uint32_t r = 0; r < rows; ++r, ++y, to += m) {
    const std::uint32_t row = r < full_rows ? m : last;
    const std::uint64_t yr = *y | kTwo52;
    std::uint32_t c = 0;
#if defined(__SSE2__)
    const __m128i y2 = _mm_set1_epi64x(std::int64_t(yr));
    for (; c + 2 <= row; c += 2)
      _mm_storeu_si128(reinterpret_cast<__m128i*>(to + c),
                       _mm_add_epi64(_mm_loadu_si128(reinterpret_cast<const __m128i*>(x + c)), y2));
#endif
    for (; c < row; ++c)
      to[c] = x[c] + yr;
  }
}

// The pixel's numbers for film_points' loops (plain doubles: as one object in memory
// they would be stored for every call).
struct PixelSampler::Pair {
  double x, y, xs, ys;
};

#if defined(__SSE2__)
namespace {
// Two film points at a time: both x (and both y) in one register. A fixed-point value v <
// 2^52 with 2^52's exponent bits is the double 2^52 + v exactly, so subtracting 2^52 gives
// double(v) exactly (what a conversion gives), and the multiply and add round as the
// scalar ones do: the same bits as PixelSampler::point.
inline void put_two(__m128i ix, __m128i iy, __m128d x0, __m128d y0, __m128d xs, __m128d ys, double* fx,
                    double* fy) {
  const __m128d two52 = _mm_castsi128_pd(_mm_set1_epi64x(std::int64_t(kTwo52)));
  _mm_storeu_pd(fx, _mm_add_pd(x0, _mm_mul_pd(_mm_sub_pd(_mm_castsi128_pd(ix), two52), xs)));
  _mm_storeu_pd(fy, _mm_add_pd(y0, _mm_mul_pd(_mm_sub_pd(_mm_castsi128_pd(iy), two52), ys)));
}
} // namespace
#endif

// `count` points of one replica from y stratum y_fixed / 2^27 on, the i-th in x cell bits
// cells(i) ((X[c] k + Y[r]) 2^27; `Cells` also gives two at once with 2^52's exponent bits,
// pair(i)): two a step, an odd last one by put().
template <class Cells>
inline void PixelSampler::run(const Pair& p, std::uint64_t& key, std::uint64_t y_fixed, std::uint32_t count,
                              const Cells& cells, double* fx, double* fy) const {
  std::uint32_t i = 0;
#if defined(__SSE2__)
  const __m128d x0 = _mm_set1_pd(p.x), y0 = _mm_set1_pd(p.y), xs = _mm_set1_pd(p.xs), ys = _mm_set1_pd(p.ys);
  const __m128i mask = _mm_set1_epi64x(std::int64_t(kJitterMask)),
                two_strata = _mm_set1_epi64x(std::int64_t(2 * kStratum));
  __m128i y_pair =
      _mm_set_epi64x(std::int64_t((y_fixed + kStratum) | kTwo52), std::int64_t(y_fixed | kTwo52));
#pragma GCC unroll 2
  for (; i + 2 <= count; i += 2) {
    const std::uint64_t h0 = wymix(key), h1 = wymix(key + kWyIncrement);
    key += 2 * kWyIncrement;
    const __m128i h = _mm_set_epi64x(std::int64_t(h1), std::int64_t(h0));
    const __m128i ix = _mm_or_si128(cells.pair(i), _mm_srli_epi64(h, 64 - kJitterBits));
    const __m128i iy = _mm_or_si128(_mm_and_si128(h, mask), y_pair);
    y_pair = _mm_add_epi64(y_pair, two_strata);
    put_two(ix, iy, x0, y0, xs, ys, fx + i, fy + i);
  }
  y_fixed += std::uint64_t(i) << kJitterBits;
#endif
  for (; i < count; ++i, key += kWyIncrement, y_fixed += kStratum) {
    const std::uint64_t h = wymix(key);
    const std::uint64_t ix = cells(i) | (h >> (64 - kJitterBits)), iy = y_fixed | (h & kJitterMask);
    fx[i] = p.x + double(std::int64_t(ix)) * p.xs;
    fy[i] = p.y + double(std::int64_t(iy)) * p.ys;
  }
}

namespace {
struct ListedCells { // a replica's cells from its listed permutation pair (32 bits each)
  const std::uint32_t* at;
  std::uint64_t operator()(std::uint32_t i) const { return at[i]; }
#if defined(__SSE2__)
  __m128i pair(std::uint32_t i) const { // two 32-bit cells, 2^52's exponent in their high halves
    return _mm_unpacklo_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(at + i)),
                              _mm_set1_epi32(std::int32_t(kTwo52 >> 32)));
  }
#endif
};
struct ReplicaCells { // a replica's cells in sample order, with 2^52's exponent bits
  const std::uint64_t* at;
  std::uint64_t operator()(std::uint32_t i) const { return at[i] ^ kTwo52; }
#if defined(__SSE2__)
  __m128i pair(std::uint32_t i) const { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(at + i)); }
#endif
};
struct RowCells { // a grid row's cells: X[c] k 2^27 + Y[r] 2^27
  const std::uint64_t* x;
  std::uint64_t y;
  std::uint64_t operator()(std::uint32_t i) const { return x[i] + y; }
#if defined(__SSE2__)
  __m128i pair(std::uint32_t i) const {
    return _mm_add_epi64(_mm_loadu_si128(reinterpret_cast<const __m128i*>(x + i)),
                         _mm_set1_epi64x(std::int64_t(y | kTwo52)));
  }
#endif
};
} // namespace

// film_point_pairs for replicas whose cells are a view (cells(i): the current replica's
// from its sample i on): this replica's samples j, ..., j + take - 1, then whole replicas
// (from y stratum 0, a constant), each drawn by next().
template <class View, class Next>
inline void PixelSampler::replicas_from(const Pair& p, std::uint64_t key, std::uint32_t j,
                                        std::uint32_t count, double* fx, double* fy, View cells, Next next) {
  std::uint32_t take = std::min(count, n_ - j);
  run(p, key, std::uint64_t(j) << kJitterBits, take, cells(j), fx, fy);
  while ((count -= take) != 0) {
    fx += take;
    fy += take;
    first_ += n_;
    next();
    take = std::min(count, n_);
    run(p, key, 0, take, cells(0), fx, fy);
  }
}

void PixelSampler::film_point_pairs(std::uint32_t s, std::uint32_t count, double* fx, double* fy) {
  std::uint64_t key = sample_key_ + std::uint64_t(s) * kWyIncrement;
  const Pair p{x_, y_, x_scale_, y_scale_};
  if (cells_ == 1) return run_one_point(p, key, count, fx, fy); // one point per replica
  std::uint32_t j = s - first_;
  if (j >= n_) {
    start_replica(s);
    j = s - first_;
  }
  // Listed pairs' cells or the replica's laid out in sample order; the next replica's
  // permutations picked from the list or drawn.
  if (n_ <= kListed)
    return replicas_from(
        p, key, j, count, fx, fy,
        [this](std::uint32_t i) { return ListedCells{listed_.data() + list_at_ + i}; },
        [this] { pick(replica_ + 1); });
  if (n_ <= kRowMajor)
    return replicas_from(
        p, key, j, count, fx, fy, [this](std::uint32_t i) { return ReplicaCells{replica_cells_.data() + i}; },
        [this] { shuffle(replica_ + 1); });
  for (;;) {
    // This replica's samples j, ..., j + take - 1, a grid row at a time: column c of row r,
    // the row's Y[r] added to each X[c] k.
    const std::uint32_t take = std::min(count, n_ - j);
    std::uint32_t r = j / m_, c = j - r * m_, done = 0;
    while (done < take) {
      const std::uint32_t row = std::min(take - done, m_ - c);
      run(p, key, std::uint64_t(j + done) << kJitterBits, row, RowCells{x_cells_.data() + c, y_cells_[r]},
          fx + done, fy + done);
      done += row;
      c = 0;
      ++r;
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

void PixelSampler::run_one_point(const Pair& p, std::uint64_t key, std::uint32_t count, double* fx,
                                 double* fy) const {
  std::uint32_t i = 0;
#if defined(__SSE2__)
  const __m128d x0 = _mm_set1_pd(p.x), y0 = _mm_set1_pd(p.y), xs = _mm_set1_pd(p.xs), ys = _mm_set1_pd(p.ys);
  const __m128i mask = _mm_set1_epi64x(std::int64_t(kJitterMask));
  const __m128i two52 = _mm_set1_epi64x(std::int64_t(kTwo52));
  for (; i + 2 <= count; i += 2) {
    const std::uint64_t h0 = wymix(key), h1 = wymix(key + kWyIncrement);
    key += 2 * kWyIncrement;
    const __m128i h = _mm_set_epi64x(std::int64_t(h1), std::int64_t(h0));
    const __m128i ix = _mm_or_si128(two52, _mm_srli_epi64(h, 64 - kJitterBits));
    const __m128i iy = _mm_or_si128(_mm_and_si128(h, mask), two52);
    put_two(ix, iy, x0, y0, xs, ys, fx + i, fy + i);
  }
#endif
  for (; i < count; ++i, key += kWyIncrement) {
    const std::uint64_t h = wymix(key);
    fx[i] = p.x + double(std::int64_t(h >> (64 - kJitterBits))) * p.xs;
    fy[i] = p.y + double(std::int64_t(h & kJitterMask)) * p.ys;
  }
}

// pixel_row_points. Pixel p's keys: sample_key_ = K + (p 2^24 + 1) kWyIncrement and its
// replica r's permutation key K' + (p 2^24 + r + 1) kWyIncrement (pick, shuffle), so the
// next pixel's are kPixelStep on (mod 2^64), and its x, double(x) + 1 (exact).
namespace {
constexpr std::uint64_t kPixelStep = kWyIncrement << 24; // (PixelSampler::kSampleBits)
} // namespace

#if defined(__SSE2__)
// Replicas of N <= kListed points: each replica its pick (one hash, as pick()) and its N
// points unrolled, two at a time as run() takes them (the same bits as point()).
template <std::uint32_t N>
void PixelSampler::row_listed(PixelSampler& ps, int x, int y, std::uint32_t pixels, double* fx, double* fy) {
  const std::uint64_t first = ((std::uint64_t(y) * ps.width_ + std::uint64_t(x)) << kSampleBits) + 1;
  std::uint64_t key = ps.seed_key_ + first * kWyIncrement, table = ps.table_key_ + first * kWyIncrement;
  const std::uint32_t replicas = ps.replicas_;
  const std::uint32_t* const listed = ps.listed_.data();
  const std::uint64_t pairs = ps.pairs_;
  const double xs1 = ps.x_scale_, ys1 = ps.y_scale_;
  const __m128d xs = _mm_set1_pd(xs1), ys = _mm_set1_pd(ys1), y0 = _mm_set1_pd(double(y)),
                one = _mm_set1_pd(1.0);
  const __m128i mask = _mm_set1_epi64x(std::int64_t(kJitterMask)),
                high = _mm_set1_epi32(std::int32_t(kTwo52 >> 32));
  __m128d x0 = _mm_set1_pd(double(x));
  for (std::uint32_t q = 0; q < pixels;
       ++q, key += kPixelStep, table += kPixelStep, x0 = _mm_add_pd(x0, one)) {
    std::uint64_t k = key, t = table;
    for (std::uint32_t r = 0; r < replicas; ++r, t += kWyIncrement, fx += N, fy += N, k += N * kWyIncrement) {
      const std::uint64_t bits = wymix(t);
      const std::uint32_t* const cells = listed + std::uint32_t(((bits >> 32) * pairs) >> 32) * N;
#pragma GCC unroll 16
      for (std::uint32_t i = 0; i + 2 <= N; i += 2) {
        const std::uint64_t h0 = wymix(k + i * kWyIncrement), h1 = wymix(k + (i + 1) * kWyIncrement);
        const __m128i h = _mm_set_epi64x(std::int64_t(h1), std::int64_t(h0));
        const __m128i c =
            _mm_unpacklo_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(cells + i)), high);
        const __m128i ix = _mm_or_si128(c, _mm_srli_epi64(h, 64 - kJitterBits));
        const __m128i iy =
            _mm_or_si128(_mm_and_si128(h, mask),
                         _mm_set_epi64x(std::int64_t((std::uint64_t(i + 1) << kJitterBits) | kTwo52),
                                        std::int64_t((std::uint64_t(i) << kJitterBits) | kTwo52)));
        put_two(ix, iy, x0, y0, xs, ys, fx + i, fy + i);
      }
      if constexpr (N % 2 == 1) {
        const std::uint64_t h = wymix(k + (N - 1) * kWyIncrement);
        const std::uint64_t ix = cells[N - 1] | (h >> (64 - kJitterBits));
        const std::uint64_t iy = (std::uint64_t(N - 1) << kJitterBits) | (h & kJitterMask);
        fx[N - 1] = _mm_cvtsd_f64(x0) + double(std::int64_t(ix)) * xs1;
        fy[N - 1] = double(y) + double(std::int64_t(iy)) * ys1;
      }
    }
  }
}

// One-point replicas (no permutation): each pixel's points as run_one_point takes them.
void PixelSampler::row_one_point(PixelSampler& ps, int x, int y, std::uint32_t pixels, double* fx,
                                 double* fy) {
  const std::uint64_t first = ((std::uint64_t(y) * ps.width_ + std::uint64_t(x)) << kSampleBits) + 1;
  std::uint64_t key = ps.seed_key_ + first * kWyIncrement;
  const std::uint32_t spp = ps.spp();
  const double xs1 = ps.x_scale_, ys1 = ps.y_scale_, y1 = double(y);
  const __m128d xs = _mm_set1_pd(xs1), ys = _mm_set1_pd(ys1), y0 = _mm_set1_pd(y1), one = _mm_set1_pd(1.0);
  const __m128i mask = _mm_set1_epi64x(std::int64_t(kJitterMask)),
                two52 = _mm_set1_epi64x(std::int64_t(kTwo52));
  __m128d x0 = _mm_set1_pd(double(x));
  for (std::uint32_t q = 0; q < pixels;
       ++q, key += kPixelStep, x0 = _mm_add_pd(x0, one), fx += spp, fy += spp) {
    std::uint64_t k = key;
    std::uint32_t i = 0;
    for (; i + 2 <= spp; i += 2, k += 2 * kWyIncrement) {
      const std::uint64_t h0 = wymix(k), h1 = wymix(k + kWyIncrement);
      const __m128i h = _mm_set_epi64x(std::int64_t(h1), std::int64_t(h0));
      const __m128i ix = _mm_or_si128(two52, _mm_srli_epi64(h, 64 - kJitterBits));
      const __m128i iy = _mm_or_si128(_mm_and_si128(h, mask), two52);
      put_two(ix, iy, x0, y0, xs, ys, fx + i, fy + i);
    }
    if (i < spp) {
      const std::uint64_t h = wymix(k);
      fx[i] = _mm_cvtsd_f64(x0) + double(std::int64_t(h >> (64 - kJitterBits))) * xs1;
      fy[i] = y1 + double(std::int64_t(h & kJitterMask)) * ys1;
    }
  }
}
#endif

// Replicas of kListed < n <= kRowMajor points: each replica drawn (shuffle, which lays its
// cells out in sample order) and its points taken by run(), as film_point_pairs takes them,
// the pixel's numbers in registers. (shuffle reads index_: the pixel's, as start_pixel's.)
void PixelSampler::row_laid_out(PixelSampler& ps, int x, int y, std::uint32_t pixels, double* fx,
                                double* fy) {
  const std::uint32_t n = ps.n_, replicas = ps.replicas_;
  std::uint64_t index = (std::uint64_t(y) * ps.width_ + std::uint64_t(x)) << kSampleBits;
  std::uint64_t key = ps.seed_key_ + (index + 1) * kWyIncrement;
  Pair p{double(x), double(y), ps.x_scale_, ps.y_scale_};
  for (std::uint32_t q = 0; q < pixels;
       ++q, index += std::uint64_t(1) << kSampleBits, key += kPixelStep, p.x += 1.0) {
    ps.index_ = index;
    std::uint64_t k = key;
    for (std::uint32_t r = 0; r < replicas; ++r, fx += n, fy += n) {
      ps.shuffle(r);
      ps.run(p, k, 0, n, ReplicaCells{ps.replica_cells_.data()}, fx, fy);
    }
  }
  ps.first_ = kNoReplica; // (no pixel's replica: start_pixel comes next)
}

#if defined(__SSE2__)
// Replicas of m = 4 columns (n = 17 to 24 points): shuffle's two permutations, the same
// draws (permutation()), into locals, and each grid row's four points as two pairs with
// the row's cells X[c] k 2^27 + Y[r] 2^27 in registers: the points run() gives from
// shuffle's laid-out cells, without laying them out.
void PixelSampler::row_four_columns(PixelSampler& ps, int x, int y, std::uint32_t pixels, double* fx,
                                    double* fy) {
  const std::uint32_t n = ps.n_, k = ps.k_, replicas = ps.replicas_, full_rows = n / 4, rest = n % 4;
  const std::uint64_t column_scale = std::uint64_t(k) << kJitterBits;
  const std::uint64_t first = ((std::uint64_t(y) * ps.width_ + std::uint64_t(x)) << kSampleBits) + 1;
  std::uint64_t key = ps.seed_key_ + first * kWyIncrement, table = ps.table_key_ + first * kWyIncrement;
  const double xs1 = ps.x_scale_, ys1 = ps.y_scale_, y1 = double(y);
  const __m128d xs = _mm_set1_pd(xs1), ys = _mm_set1_pd(ys1), y0 = _mm_set1_pd(y1), one = _mm_set1_pd(1.0);
  const __m128i mask = _mm_set1_epi64x(std::int64_t(kJitterMask)),
                two52 = _mm_set1_epi64x(std::int64_t(kTwo52)),
                two_strata = _mm_set1_epi64x(std::int64_t(2 * kStratum));
  __m128d x0 = _mm_set1_pd(double(x));
  // Two points j and j + 1 in cells `cells` (with 2^52's bits), y strata y_pair.
  const auto two = [&](std::uint64_t k0, __m128i cells, __m128i y_pair, double* to_x, double* to_y) {
    const std::uint64_t h0 = wymix(k0), h1 = wymix(k0 + kWyIncrement);
    const __m128i h = _mm_set_epi64x(std::int64_t(h1), std::int64_t(h0));
    put_two(_mm_or_si128(cells, _mm_srli_epi64(h, 64 - kJitterBits)),
            _mm_or_si128(_mm_and_si128(h, mask), y_pair), x0, y0, xs, ys, to_x, to_y);
  };
  for (std::uint32_t q = 0; q < pixels;
       ++q, key += kPixelStep, table += kPixelStep, x0 = _mm_add_pd(x0, one)) {
    std::uint64_t k0 = key, t = table;
    for (std::uint32_t r = 0; r < replicas; ++r, t += kWyIncrement) {
      std::uint64_t xc[6], yc[8]; // (permutation writes max(l, 5) + 1 entries at most)
      const std::uint64_t bits = wymix(t);
      permutation(xc, 4, column_scale, bits);
      permutation(yc, k, kStratum, wymix(bits));
      const __m128i x01 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(xc)),
                    x23 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(xc + 2));
      __m128i y_pair = _mm_set_epi64x(std::int64_t(kStratum | kTwo52), std::int64_t(kTwo52));
      for (std::uint32_t row = 0; row < full_rows; ++row, k0 += 4 * kWyIncrement, fx += 4, fy += 4) {
        const __m128i y2 = _mm_or_si128(_mm_set1_epi64x(std::int64_t(yc[row])), two52);
        two(k0, _mm_add_epi64(x01, y2), y_pair, fx, fy);
        y_pair = _mm_add_epi64(y_pair, two_strata);
        two(k0 + 2 * kWyIncrement, _mm_add_epi64(x23, y2), y_pair, fx + 2, fy + 2);
        y_pair = _mm_add_epi64(y_pair, two_strata);
      }
      if (rest == 0) continue;
      // The last row's 1 to 3 points: a pair, then one point as run() takes an odd last.
      const std::uint64_t yr = yc[full_rows];
      std::uint32_t c = 0;
      if (rest >= 2) {
        two(k0, _mm_add_epi64(x01, _mm_or_si128(_mm_set1_epi64x(std::int64_t(yr)), two52)), y_pair, fx, fy);
        c = 2;
      }
      if (c < rest) {
        const std::uint64_t h = wymix(k0 + c * kWyIncrement);
        const std::uint64_t ix = (xc[c] + yr) | (h >> (64 - kJitterBits));
        const std::uint64_t iy = ((std::uint64_t(4 * full_rows + c)) << kJitterBits) | (h & kJitterMask);
        fx[c] = _mm_cvtsd_f64(x0) + double(std::int64_t(ix)) * xs1;
        fy[c] = y1 + double(std::int64_t(iy)) * ys1;
      }
      k0 += rest * kWyIncrement;
      fx += rest;
      fy += rest;
    }
  }
}
#endif

// Any other pixel: start_pixel and film_points each.
void PixelSampler::row_any(PixelSampler& ps, int x, int y, std::uint32_t pixels, double* fx, double* fy) {
  const std::uint32_t spp = ps.spp();
  for (std::uint32_t q = 0; q < pixels; ++q, fx += spp, fy += spp) {
    ps.start_pixel(x + int(q), y);
    ps.film_points(0, spp, fx, fy);
  }
}

PixelSampler::RowFunction PixelSampler::row_function(std::uint32_t n, std::uint32_t columns,
                                                     std::uint64_t cells) {
#if defined(__SSE2__)
  if (cells == 1) return row_one_point;
  // (n = 2 to kListed = 16.)
  constexpr RowFunction listed[] = {
      nullptr,        nullptr,        row_listed<2>,  row_listed<3>,  row_listed<4>,  row_listed<5>,
      row_listed<6>,  row_listed<7>,  row_listed<8>,  row_listed<9>,  row_listed<10>, row_listed<11>,
      row_listed<12>, row_listed<13>, row_listed<14>, row_listed<15>, row_listed<16>};
  static_assert(std::size(listed) == kListed + 1);
  if (n <= kListed) return listed[n];
  if (columns == 4) return row_four_columns; // (n = 17 to 24)
  if (n <= kRowMajor) return row_laid_out;
#else
  (void)n;
  (void)columns;
  (void)cells;
#endif
  return row_any;
}

std::uint32_t replica_count(std::uint32_t spp, std::uint32_t requested) {
  if (spp <= 1 || requested <= 1) return 1;
  for (std::uint32_t k = std::min(spp, requested); k >= 2; --k)
    if (spp % k == 0) return k;
  return spp;
}

} // namespace relray::render
