#include "relray/render/cryptomatte.h"

#include <murmurhash.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace relray::render {

std::uint32_t murmur3_32(std::string_view bytes, std::uint32_t seed) {
  if (bytes.size() > std::numeric_limits<unsigned int>::max())
    throw std::invalid_argument("cryptomatte: a name of more than 4 GiB");
  std::uint32_t out[1] = {0};
  lmmh_x86_32(bytes.data(), static_cast<unsigned int>(bytes.size()), seed, out);
  return out[0];
}

float cryptomatte_float(std::uint32_t hash) {
  const std::uint32_t exponent = (hash >> 23) & 0xffu;
  if (exponent == 0 || exponent == 0xffu) hash ^= 1u << 23; // to 1 or 254: a normal float
  float f;
  std::memcpy(&f, &hash, sizeof f);
  return f;
}

std::uint32_t float_bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

std::string hex8(std::uint32_t v) {
  char s[9];
  std::snprintf(s, sizeof s, "%08x", v);
  return s;
}

const char* cryptomatte_layer(scene::Aov aov) {
  if (aov == scene::Aov::CryptoObject) return "CryptoObject";
  if (aov == scene::Aov::CryptoMaterial) return "CryptoMaterial";
  throw std::logic_error("cryptomatte_layer: not a Cryptomatte AOV");
}

std::string cryptomatte_key(std::string_view layer) {
  // As the specification's reference code keys it: the hex of the layer name's float id.
  return hex8(float_bits(cryptomatte_id(layer))).substr(0, 7);
}

std::vector<std::string> cryptomatte_channels(std::string_view layer, int depth) {
  std::vector<std::string> out;
  for (int l = 0; l < cryptomatte_layers(depth); ++l) {
    const std::string n = (l < 10 ? "0" : "") + std::to_string(l); // two digits (depth <= 32)
    for (const char* c : {".R", ".G", ".B", ".A"})
      out.push_back(std::string(layer) + n + c);
  }
  return out;
}

std::string cryptomatte_manifest(const std::vector<std::string>& names) {
  // std::map: sorted by name, so the header does not depend on the scene's order.
  std::map<std::string, std::string> m;
  for (const std::string& n : names)
    m[n] = hex8(float_bits(cryptomatte_id(n)));
  return nlohmann::json(m).dump();
}

std::vector<Attribute> cryptomatte_metadata(std::string_view layer, const std::vector<std::string>& names) {
  const std::string prefix = "cryptomatte/" + cryptomatte_key(layer) + "/";
  return {Attribute::str(prefix + "name", std::string(layer)),
          Attribute::str(prefix + "hash", "MurmurHash3_32"),
          Attribute::str(prefix + "conversion", "uint32_to_float32"),
          Attribute::str(prefix + "manifest", cryptomatte_manifest(names))};
}

void CryptomatteFilm::add(scene::Aov aov, std::vector<float> ids, int depth, std::vector<float*> channels) {
  if (depth < 1 || channels.size() != 4 * size_t(cryptomatte_layers(depth)))
    throw std::invalid_argument("CryptomatteFilm: channels do not match the depth");
  const int which = aov == scene::Aov::CryptoObject ? 0 : 1;
  active_[which] = true;
  layers_.push_back({which, std::move(ids), depth, std::move(channels)});
}

void CryptomatteFilm::commit(std::size_t p, CryptoPixel& px) const {
  for (const Layer& l : layers_) {
    // The pixel's (id, count) pairs, equal ids (equal names) merged, ranked by count
    // descending and then by the id's bits: the same order on any thread count.
    std::vector<std::pair<std::uint32_t, std::uint32_t>>& r = px.ranked_;
    r.clear();
    for (const std::pair<int, std::uint32_t>& c : px.counts_[l.which])
      r.emplace_back(float_bits(l.ids[size_t(c.first)]), c.second);
    std::sort(r.begin(), r.end());
    size_t n = 0;
    for (size_t i = 0; i < r.size(); ++i) {
      if (n > 0 && r[n - 1].first == r[i].first)
        r[n - 1].second += r[i].second;
      else
        r[n++] = r[i];
    }
    r.resize(n);
    std::stable_sort(r.begin(), r.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
    for (int k = 0; k < l.depth; ++k) {
      float id = 0.0f, coverage = 0.0f;
      if (size_t(k) < r.size()) {
        std::memcpy(&id, &r[size_t(k)].first, sizeof id);
        coverage = float(double(r[size_t(k)].second) / double(px.samples_)); // samples_ > 0 here
      }
      l.channels[size_t(2 * k)][p] = id;
      l.channels[size_t(2 * k + 1)][p] = coverage;
    }
  }
  px.clear();
}

} // namespace relray::render
