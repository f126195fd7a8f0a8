// The tile loop's per-frame state and its three loops (render_frame.cpp runs them on TBB):
// a tile in sample batches (primary and shadow rays in Embree packets), a tile at one
// sample per pixel, and one pixel one ray at a time (a spectral image). Internal to
// render_frame.cpp; in a header of its own so that the loop reads apart from the frame's
// set-up, and header-inline because it is the hot loop.
#pragma once

#include "relray/render/integrator.h"
#include "relray/render/ray_query.h"
#include "relray/render/render_frame.h"
#include "relray/render/sampler.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace relray::render {

inline const CentreSample kNoCentre{}; // what a film without centre-ray AOVs commits

// How far a tile got: its first `full_pixels` pixels (row-major) have all their samples,
// the next one `partial_samples` (when stopped during it), the rest none.
struct TileReach {
  std::uint32_t full_pixels = 0;
  std::uint32_t partial_samples = 0;
};

// The per-frame constants of the loop: what the plan decided, read once.
struct FrameContext {
  const PreparedScene& scene;
  const camera::Observer& observer;
  const camera::Projection& projection;
  Film& film;
  Integrator integrator;
  bool aberrate;               // inverse-aberrate primary rays
  bool doppler_factor;         // D per sample (Doppler or searchlight on, observer moving)
  const FrameControl* control; // nullptr: the frame cannot be stopped

  // FrameControl::stop, read between sample batches (so that a render stops within one
  // batch of 128 samples at any spp, not after a whole tile).
  bool stopped() const { return control && control->stop.load(std::memory_order_relaxed); }

  // Commits pixels [from, npix) of the tile (row-major from x0, y0) empty: 0, alpha 0, ids 0.
  void commit_empty(int x0, int y0, int x1, std::uint32_t from, std::uint32_t npix) const {
    const int tw = x1 - x0;
    for (std::uint32_t i = from; i < npix; ++i)
      film.commit(x0 + int(i % std::uint32_t(tw)), y0 + int(i / std::uint32_t(tw)), PixelEstimate{},
                  CentreSample{});
  }

  // World direction and D of an S' direction, as the plan says.
  relativity::AberratedDirection to_world(const glm::dvec3& d_obs, FrameCounters& c) const {
    if (aberrate) {
      ++c.aberrations;
      return observer.aberration().to_world(d_obs);
    }
    // Aberration off or observer at rest: the world ray is the observer ray; D is still
    // that of the observer direction (docs/physics.md section 3).
    if (!doppler_factor) return {d_obs, 1.0};
    ++c.dopplers;
    return {d_obs, observer.aberration().doppler_from_observer(d_obs)};
  }

  // The same for a batch (Aberration's batch form: the same numbers as to_world).
  void to_world(std::span<const glm::dvec3> d_obs, std::span<glm::dvec3> dir, std::span<double> D,
                FrameCounters& c) const {
    const size_t n = d_obs.size();
    if (aberrate) {
      c.aberrations += n;
      observer.aberration().to_world(d_obs, dir, D);
      return;
    }
    for (size_t i = 0; i < n; ++i) {
      const relativity::AberratedDirection w = to_world(d_obs[i], c);
      dir[i] = w.direction;
      D[i] = w.doppler;
    }
  }

  geometry::Ray world_ray(const glm::dvec3& d) const {
    return {observer.position(), d, 0.0, std::numeric_limits<double>::infinity()};
  }

  // Counts what Film::add_sample did with a sample.
  static void tally(SampleFate fate, FrameCounters& c) {
    if (fate == SampleFate::Clamped) ++c.clamped;   // overflowed double: at the float maximum, reported
    if (fate == SampleFate::Dropped) ++c.nonfinite; // NaN: left out of the mean, reported
  }

  // Per-thread buffers of the tile loop.
  struct Batch {
    struct Entry {
      std::uint32_t x, y; // the pixel
      bool last;          // the pixel's last sample
      bool replica_end;   // the last sample of one of its replicas
    };
    std::vector<Entry> entries;
    std::vector<double> fx, fy;    // film points
    std::vector<std::int32_t> ray; // per film point: index into world, or -1
    // Directions: in camera axes; those with a ray (still in camera axes, turned into S'
    // in place by to_frame only when aberration is off); in S (unit).
    std::vector<glm::dvec3> camera, observed, world;
    std::vector<char> has_ray;
    std::vector<double> doppler;
    std::vector<glm::dvec3> xyz;
    BatchScratch scratch;
    // The centre rays of the pixels that end in the batch (centres()): film points, camera
    // directions and whether there is a ray, the S' (or camera) directions of those with
    // one and their index among the pixels, world directions, D, first hits; the samples.
    std::vector<double> cfx, cfy;
    std::vector<glm::dvec3> ccamera, cobserved, cworld;
    std::vector<char> chas_ray;
    std::vector<std::uint32_t> cpixel;
    std::vector<double> cdoppler;
    std::vector<geometry::Hit> chits;
    std::vector<CentreSample> centres;
  };
  // Samples per batch: enough rays for Embree's packets and the shadow-ray batch, few
  // enough to stay in cache. A pixel with more samples than this spans batches.
  static constexpr std::size_t kBatch = 128;

  // The XYZ of the batch's film points b.fx, b.fy: their directions (one call for the
  // batch), those with a ray in S' (b.ray: its index, or -1 where no ray passes through
  // the film point), then in S with their Doppler factors, then Li over the rays.
  void shade_points(FrameCounters& c, Batch& b) const {
    const size_t ns = b.fx.size();
    b.camera.resize(ns);
    b.has_ray.resize(ns);
    projection.directions(b.fx, b.fy, b.camera, b.has_ray);
    b.ray.resize(ns);
    size_t nr = 0;
    for (size_t i = 0; i < ns; ++i) {
      b.ray[i] = b.has_ray[i] ? std::int32_t(nr) : -1;
      nr += b.has_ray[i] ? 1 : 0;
    }
    if (nr == ns) { // every film point has a ray (pinhole, equirect): no compaction to copy
      std::swap(b.camera, b.observed);
    } else {
      b.observed.resize(nr);
      for (size_t i = 0; i < ns; ++i)
        if (b.ray[i] >= 0) b.observed[size_t(b.ray[i])] = b.camera[i];
    }
    b.world.resize(nr);
    b.doppler.resize(nr);
    if (aberrate) { // camera axes to S' to S in one pass (the same numbers as the two steps)
      c.aberrations += nr;
      observer.to_world(b.observed, b.world, b.doppler);
    } else {
      observer.to_frame(b.observed);
      to_world(b.observed, b.world, b.doppler, c);
    }
    b.xyz.resize(nr);
    integrator.Li(observer.position(), b.world, b.doppler, b.xyz, c.in, b.scratch);
  }

  // Sample i of the batch for the Cryptomatte AOVs: its primary ray's first hit, which the
  // batch's Li left in b.scratch.hits (its object, and its material where asked).
  void crypto_sample(const CryptomatteFilm& cf, const Batch& b, size_t i, CryptoPixel& px,
                     FrameCounters& c) const {
    ++c.cryptomatte;
    if (b.ray[i] < 0) return px.add(-1, -1);
    const geometry::Hit& h = b.scratch.hits[size_t(b.ray[i])];
    px.add(h.hit ? h.object : -1, h.hit && cf.materials() ? scene.material_at(h) : -1);
  }

  // One tile: every pixel's box-filtered mean of spp samples, its standard error and its
  // pixel-centre AOVs. The samples go to the integrator in batches (primary and shadow
  // rays in Embree packets) and are added to each pixel in sample order, as one ray at a
  // time would add them. Writes only the tile's pixels, so tiles can run in any order.
  TileReach tile(int x0, int y0, int x1, int y1, PixelSampler& sampler, FrameCounters& c, Batch& b) const {
    const bool centre_ray = film.needs_centre_ray();
    const std::uint32_t spp = sampler.spp();
    const CryptomatteFilm* crypto = film.cryptomatte();
    b.scratch.keep_hits = crypto != nullptr; // (crypto_sample reads them)
    if (spp == 1 && !centre_ray && !crypto) return tile_one_sample(x0, y0, x1, y1, sampler, c, b);
    CryptoPixel ids; // with Cryptomatte: the pixel's sample ids
    const int tw = x1 - x0;
    const std::uint32_t npix = std::uint32_t(tw * (y1 - y0));
    std::uint32_t next_pixel = 0, next_sample = 0; // where the next batch starts
    int px = x0, py = y0;                          // next_pixel's coordinates
    PixelEstimate e;                               // of the pixel being added to
    while (next_pixel < npix) {
      if (stopped()) {
        // The pixel under way keeps the samples it has (its mean is theirs; render_frame
        // states its count), the rest of the tile is empty.
        TileReach reach{next_pixel, next_sample};
        if (next_sample > 0) {
          if (crypto) crypto->commit(size_t(py) * size_t(film.width()) + size_t(px), ids);
          CentreSample cs;
          if (centre_ray) centre(px, py, cs, c);
          film.commit(px, py, e, cs);
          ++next_pixel;
        }
        commit_empty(x0, y0, x1, next_pixel, npix);
        return reach;
      }
      b.entries.clear();
      b.fx.clear();
      b.fy.clear();
      while (next_pixel < npix && b.entries.size() < kBatch) {
        const std::uint32_t room = std::uint32_t(kBatch - b.entries.size());
        if (next_sample == 0 && room >= spp) {
          // The whole pixels of this tile row that the batch takes, in one call.
          const std::uint32_t pixels = std::min(room / spp, std::uint32_t(x1 - px));
          const size_t at = b.fx.size();
          b.fx.resize(at + size_t(pixels) * spp);
          b.fy.resize(at + size_t(pixels) * spp);
          sampler.pixel_row_points(px, py, pixels, b.fx.data() + at, b.fy.data() + at);
          const std::uint32_t n = sampler.replica_size();
          // (Written through a pointer into room made at once: push_back's growth checks
          // and the vector's end reloaded per sample cost more than the entries themselves.)
          const size_t e0 = b.entries.size();
          b.entries.resize(e0 + size_t(pixels) * spp);
          Batch::Entry* out = b.entries.data() + e0;
          for (std::uint32_t q = 0; q < pixels; ++q)
            for (std::uint32_t i = 0, in_replica = 0; i < spp; ++i) {
              if (++in_replica == n) in_replica = 0;
              *out++ = {std::uint32_t(px) + q, std::uint32_t(py), i + 1 == spp, in_replica == 0};
            }
          next_pixel += pixels;
          px += int(pixels);
          if (px == x1) {
            px = x0;
            ++py;
          }
          continue;
        }
        if (next_sample == 0) sampler.start_pixel(px, py); // (a pixel that the batch splits)
        // The pixel's next samples, as many as the batch takes, in one call.
        const std::uint32_t count = std::min(spp - next_sample, room);
        const size_t at = b.fx.size();
        b.fx.resize(at + count);
        b.fy.resize(at + count);
        sampler.film_points(next_sample, count, b.fx.data() + at, b.fy.data() + at);
        // Where replicas end (PixelSampler::replica_end), by a counter.
        const std::uint32_t n = sampler.replica_size();
        std::uint32_t in_replica = next_sample % n;
        for (std::uint32_t i = 0; i < count; ++i) {
          if (++in_replica == n) in_replica = 0;
          b.entries.push_back(
              {std::uint32_t(px), std::uint32_t(py), next_sample + i + 1 == spp, in_replica == 0});
        }
        next_sample += count;
        if (next_sample == spp) {
          next_sample = 0;
          ++next_pixel;
          if (++px == x1) {
            px = x0;
            ++py;
          }
        }
      }
      shade_points(c, b);
      if (centre_ray) centres(c, b);
      size_t ended = 0; // pixels of the batch committed so far: index into b.centres
      const size_t ns = b.entries.size();
      for (size_t i = 0; i < ns; ++i) {
        if (b.ray[i] < 0) {
          film.add_no_ray(e);
        } else if (crypto) {
          tally(film.add_sample(e, b.xyz[size_t(b.ray[i])]), c);
        } else {
          // The samples up to the replica's or the pixel's end, or to a film point without
          // a ray, in one call (their rays' indices are consecutive).
          const size_t from = i;
          while (!b.entries[i].replica_end && !b.entries[i].last && i + 1 < ns && b.ray[i + 1] >= 0)
            ++i;
          film.add_samples(e, &b.xyz[size_t(b.ray[from])], std::uint32_t(i - from + 1), c.clamped,
                           c.nonfinite);
        }
        const Batch::Entry& en = b.entries[i];
        if (en.replica_end) film.end_replica(e);
        if (crypto) crypto_sample(*crypto, b, i, ids, c);
        if (!en.last) continue;
        const int x = int(en.x), y = int(en.y);
        if (crypto) crypto->commit(size_t(y) * size_t(film.width()) + size_t(x), ids);
        if (centre_ray) {
          film.commit(x, y, e, b.centres[ended++]);
        } else {
          film.commit(x, y, e, kNoCentre);
        }
        e = PixelEstimate{};
      }
    }
    return {npix, 0};
  }

  // tile() at one sample per pixel without centre-ray AOVs: the same pixels, with the
  // batch's pixels implicit (whole tile rows, kBatch / tile width at a time) and each pixel's
  // sample added and committed at once.
  TileReach tile_one_sample(int x0, int y0, int x1, int y1, PixelSampler& sampler, FrameCounters& c,
                            Batch& b) const {
    const int tw = x1 - x0;
    const int rows = std::max(1, int(kBatch) / tw);
    for (int yb = y0; yb < y1; yb += rows) {
      if (stopped()) {
        const std::uint32_t done = std::uint32_t(yb - y0) * std::uint32_t(tw);
        commit_empty(x0, y0, x1, done, std::uint32_t(tw) * std::uint32_t(y1 - y0));
        return {done, 0};
      }
      const int ye = std::min(y1, yb + rows);
      const size_t ns = size_t(tw) * size_t(ye - yb);
      b.fx.resize(ns);
      b.fy.resize(ns);
      // Each tile row's film points in one call (pixel_row_points: start_pixel and
      // film_point(0) per pixel, bit for bit).
      for (int y = yb; y < ye; ++y) {
        const size_t row = size_t(y - yb) * size_t(tw);
        sampler.pixel_row_points(x0, y, std::uint32_t(tw), b.fx.data() + row, b.fy.data() + row);
      }
      shade_points(c, b);
      size_t i = 0;
      for (int y = yb; y < ye; ++y)
        for (int x = x0; x < x1; ++x, ++i) {
          if (b.ray[i] >= 0) {
            tally(film.commit_only_sample(x, y, b.xyz[size_t(b.ray[i])]), c);
          } else {
            PixelEstimate e;
            film.add_no_ray(e);
            film.commit(x, y, e, kNoCentre);
          }
        }
    }
    return {std::uint32_t(tw) * std::uint32_t(y1 - y0), 0};
  }

  // One pixel, one ray at a time, with a spectral image only (it needs each sample's terms,
  // not only their XYZ). The box-filtered mean of spp samples, its standard error, and the
  // pixel-centre AOVs. Writes only this pixel, so tiles can run in any order.
  std::uint32_t pixel(int x, int y, PixelSampler& sampler, FrameCounters& c) const {
    const std::uint32_t spp = sampler.spp();
    sampler.start_pixel(x, y);
    PixelEstimate e;
    // The samples' spectral radiance, summed over the same samples.
    const SpectralFilm* sf = film.spectral();
    std::vector<double> spectrum_sum(sf->size(), 0.0), sample;
    const CryptomatteFilm* crypto = film.cryptomatte();
    CryptoPixel px;
    std::uint32_t s = 0;
    for (; s < spp; ++s) {
      if (s % kBatch == 0 && stopped()) break; // as often as the batched loop looks
      const glm::dvec2 f = sampler.film_point(s);
      const bool replica_end = sampler.replica_end(s);
      const std::optional<glm::dvec3> d = projection.direction(f.x, f.y);
      if (!d) { // no ray through this film point: black, and counted out of the coverage
        film.add_no_ray(e);
        if (replica_end) film.end_replica(e);
        if (crypto) px.add(-1, -1);
        continue;
      }
      const relativity::AberratedDirection w = to_world(observer.to_frame(*d), c);
      // The same terms Li observes, kept so that their spectra are evaluated too
      // (render::query_ray's code): the XYZ is Li's.
      const ShadedRay shaded = integrator.shade(world_ray(w.direction), c.in);
      c.in.spectral += shaded.terms.size();
      if (crypto) {
        ++c.cryptomatte;
        px.add(shaded.hit.hit ? shaded.hit.object : -1, shaded.material);
      }
      const SampleFate fate = film.add_sample(e, observe_terms(scene, shaded, w.doppler));
      if (fate != SampleFate::Dropped) {
        sample.assign(sf->size(), 0.0);
        add_observed_spectral_radiance(scene, shaded, w.doppler, sf->wavelengths_nm(), sample);
        sf->add_sample(spectrum_sum, sample);
      }
      tally(fate, c);
      if (replica_end) film.end_replica(e);
    }
    CentreSample cs;
    if (film.needs_centre_ray()) centre(x, y, cs, c);
    film.commit(x, y, e, cs, &spectrum_sum);
    if (crypto) crypto->commit(size_t(y) * size_t(film.width()) + size_t(x), px);
    return s;
  }

  // centre() for every pixel whose last sample is in the batch (in entry order, into
  // b.centres), with the batch forms of the projection, the aberration and Embree's
  // packets: the same numbers as centre() one pixel at a time (as shade_points' are Li's).
  void centres(FrameCounters& c, Batch& b) const {
    b.cfx.clear();
    b.cfy.clear();
    for (const Batch::Entry& en : b.entries)
      if (en.last) {
        b.cfx.push_back(double(en.x) + 0.5);
        b.cfy.push_back(double(en.y) + 0.5);
      }
    const size_t n = b.cfx.size();
    b.centres.assign(n, CentreSample{});
    if (n == 0) return;
    b.ccamera.resize(n);
    b.chas_ray.resize(n);
    projection.directions(b.cfx, b.cfy, b.ccamera, b.chas_ray);
    b.cobserved.clear();
    b.cpixel.clear();
    for (size_t i = 0; i < n; ++i)
      if (b.chas_ray[i]) {
        b.cobserved.push_back(b.ccamera[i]);
        b.cpixel.push_back(std::uint32_t(i));
      }
    const size_t nr = b.cobserved.size();
    b.cworld.resize(nr);
    b.cdoppler.resize(nr);
    if (!doppler_factor) { // D from the S' direction itself, as centre() (rare: one at a time)
      for (size_t k = 0; k < nr; ++k) {
        const glm::dvec3 dc = observer.to_frame(b.cobserved[k]);
        b.cworld[k] = to_world(dc, c).direction;
        ++c.dopplers;
        b.cdoppler[k] = observer.aberration().doppler_from_observer(dc);
      }
    } else if (aberrate) {
      c.aberrations += nr;
      observer.to_world(b.cobserved, b.cworld, b.cdoppler);
    } else {
      observer.to_frame(b.cobserved);
      to_world(b.cobserved, b.cworld, b.cdoppler, c);
    }
    for (size_t k = 0; k < nr; ++k) {
      CentreSample& cs = b.centres[b.cpixel[k]];
      cs.has_ray = true;
      cs.doppler = b.cdoppler[k];
      cs.world_direction = b.cworld[k];
    }
    if (!film.needs_centre_trace() || nr == 0) return;
    b.chits.resize(nr);
    integrator.first_hits(observer.position(), b.cworld, b.chits, c.in);
    for (size_t k = 0; k < nr; ++k) {
      const geometry::Hit& h = b.chits[k];
      CentreSample& cs = b.centres[b.cpixel[k]];
      cs.hit = h.hit;
      cs.depth = h.t;
      cs.normal = h.normal;
      cs.object = h.object;
      if (h.hit) cs.material = scene.material_at(h);
    }
  }

  void centre(int x, int y, CentreSample& cs, FrameCounters& c) const {
    const std::optional<glm::dvec3> d = projection.direction(x + 0.5, y + 0.5);
    if (!d) return;
    cs.has_ray = true;
    const glm::dvec3 dc = observer.to_frame(*d);
    relativity::AberratedDirection wc = to_world(dc, c);
    // The D AOV is the physical Doppler factor even where the effect switches leave it unused.
    if (!doppler_factor) {
      ++c.dopplers;
      wc.doppler = observer.aberration().doppler_from_observer(dc);
    }
    cs.doppler = wc.doppler;
    cs.world_direction = wc.direction;
    if (!film.needs_centre_trace()) return;
    const geometry::Hit h = integrator.first_hit(world_ray(wc.direction), c.in);
    cs.hit = h.hit;
    cs.depth = h.t;
    cs.normal = h.normal;
    cs.object = h.object;
    if (h.hit) cs.material = scene.material_at(h);
  }
};

} // namespace relray::render
