// Cryptomatte AOVs (docs/outputs.md, "Cryptomatte"): the layers of Psyop's Cryptomatte
// specification (J. Friedman, A. C. Jones, "Fully automatic ID mattes with support for
// motion blur and transparency", SIGGRAPH 2015 poster, and the specification document of
// github.com/Psyop/Cryptomatte), which Nuke, Blender, Fusion and other compositors read to
// select mattes by name.
//
// - A name's id is MurmurHash3_x86_32 of its UTF-8 bytes with seed 0 (Debian's
//   libmurmurhash), turned into a float32 with the same bits ("uint32_to_float32"), except
//   that a hash whose exponent bits are 0 or 255 (a denormal, infinity or NaN) has exponent
//   bit 0 (bit 23) flipped, so every id is a normal float.
// - Layer `<name>NN` (CryptoObject00, CryptoObject01, ...) holds two ranks in R, G, B, A:
//   (id, coverage) of rank 2 NN and of rank 2 NN + 1. Per pixel the ids of its samples are
//   ranked by coverage (the fraction of the pixel's samples whose primary ray hits that
//   name), descending, ties by the id's bits ascending; ranks past the pixel's ids are 0.
//   Samples that hit nothing (or have no ray) add no id: the coverages sum to the pixel's
//   hit fraction.
// - Metadata per AOV, under `cryptomatte/<key>/` with key the first 7 hex digits of the id
//   of the layer name: `name`, `hash` (MurmurHash3_32), `conversion` (uint32_to_float32) and
//   `manifest`, JSON mapping every name to its id's bits as 8 hex digits.
#pragma once

#include "relray/render/image.h"
#include "relray/scene/choices.h"

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace relray::render {

// MurmurHash3_x86_32 of the bytes (libmurmurhash's lmmh_x86_32).
std::uint32_t murmur3_32(std::string_view bytes, std::uint32_t seed = 0);
// The specification's uint32_to_float32: the float with the hash's bits, bit 23 flipped
// where the exponent would be 0 or 255.
float cryptomatte_float(std::uint32_t hash);
std::uint32_t float_bits(float f);
// The id of a name: cryptomatte_float(murmur3_32(name)).
inline float cryptomatte_id(std::string_view name) { return cryptomatte_float(murmur3_32(name)); }
// 8 lower-case hex digits.
std::string hex8(std::uint32_t v);

// "CryptoObject" or "CryptoMaterial".
const char* cryptomatte_layer(scene::Aov aov);
// The metadata key of a layer: the first 7 hex digits of its name's id.
std::string cryptomatte_key(std::string_view layer);
// RGBA layers for `depth` ranks (two per layer).
inline int cryptomatte_layers(int depth) { return (depth + 1) / 2; }
// The EXR channels of `depth` ranks: CryptoObject00.R, .G, .B, .A, CryptoObject01.R, ...
std::vector<std::string> cryptomatte_channels(std::string_view layer, int depth);
// {"name": "<8 hex digits>", ...} over `names` (sorted by name; equal names once).
std::string cryptomatte_manifest(const std::vector<std::string>& names);
// The four cryptomatte/<key>/ attributes of a layer.
std::vector<Attribute> cryptomatte_metadata(std::string_view layer, const std::vector<std::string>& names);

// One pixel's samples for the Cryptomatte AOVs: per layer (0 objects, 1 materials), how
// many of them hit each index. Reused from pixel to pixel (commit clears it).
class CryptoPixel {
public:
  // One film point sampled; `object`, `material`: its primary ray's first hit (-1 = none).
  void add(int object, int material) {
    ++samples_;
    count(0, object);
    count(1, material);
  }
  std::uint32_t samples() const { return samples_; }
  const std::vector<std::pair<int, std::uint32_t>>& counts(int layer) const { return counts_[layer]; }
  void clear() {
    samples_ = 0;
    counts_[0].clear();
    counts_[1].clear();
  }

private:
  friend class CryptomatteFilm;
  void count(int layer, int index) {
    if (index < 0) return;
    for (std::pair<int, std::uint32_t>& c : counts_[layer])
      if (c.first == index) {
        ++c.second;
        return;
      }
    counts_[layer].emplace_back(index, 1u);
  }
  std::uint32_t samples_ = 0;
  std::vector<std::pair<int, std::uint32_t>> counts_[2];
  std::vector<std::pair<std::uint32_t, std::uint32_t>> ranked_; // commit's (id bits, count)
};

// The film's Cryptomatte channels: one entry per requested AOV, writing its ranks into
// the image's channels (Film::add_cryptomatte appends them).
class CryptomatteFilm {
public:
  // `ids`: the id of every index (object or material); `channels`: its 4 x layers pixel
  // buffers, in cryptomatte_channels order.
  void add(scene::Aov aov, std::vector<float> ids, int depth, std::vector<float*> channels);
  bool objects() const { return active_[0]; }
  bool materials() const { return active_[1]; }
  // Writes pixel p's ranks from `px` and clears it. Only p is written (threads commit
  // their own pixels).
  void commit(std::size_t p, CryptoPixel& px) const;

private:
  struct Layer {
    int which = 0; // 0 objects, 1 materials
    std::vector<float> ids;
    int depth = 0;
    std::vector<float*> channels;
  };
  std::vector<Layer> layers_;
  bool active_[2] = {false, false};
};

} // namespace relray::render
