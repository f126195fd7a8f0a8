// The Duck and the Box as real encoders wrote them (scenes/assets/*/variants: Draco by
// draco_transcoder, quantised and meshopt-compressed by gltfpack, EXT and KHR) against the plain files:
// the same triangles, and every vertex's world position, normal and (texture-transformed)
// UV within the encoder's quantisation step of the plain file's, vertices matched by
// nearest neighbour (the encoders reorder them).
#include "scene_test_util.h"

#include <algorithm>
#include <array>
#include <limits>

namespace relray::scene::test {
namespace {

const std::filesystem::path kAssets = std::filesystem::path(RELRAY_SOURCE_DIR) / "scenes" / "assets";

Scene load_gltf_scene(const std::filesystem::path& file) {
  Json s = minimal_scene();
  s["objects"] = Json::array({{{"type", "gltf"}, {"file", file.string()}}});
  return load_scene_string(s.dump(), "gltf_test.json", "/");
}

// One placed vertex: world position, world normal (unit, or 0), UV after the base colour
// texture's KHR_texture_transform.
struct Vertex {
  glm::dvec3 p, n;
  glm::dvec2 uv;
};

struct Placed {
  std::vector<Vertex> vertices;
  std::vector<std::array<std::size_t, 3>> triangles; // into vertices
};

Placed placed(const Scene& sc) {
  Placed out;
  for (const ObjectDesc& o : sc.objects)
    for (const InstanceDesc& in : o.instances) {
      const glm::dmat3 nm = glm::transpose(glm::inverse(glm::dmat3(in.transform)));
      for (const MeshPrimitive& p : sc.meshes[std::size_t(in.mesh)]->primitives) {
        const std::size_t base = out.vertices.size();
        const TextureRef* tex = p.material >= 0 ? &sc.materials[std::size_t(p.material)].texture : nullptr;
        for (std::size_t v = 0; v < p.vertex_count(); ++v) {
          Vertex x;
          x.p = glm::dvec3(in.transform *
                           glm::dvec4(p.positions[3 * v], p.positions[3 * v + 1], p.positions[3 * v + 2], 1));
          if (!p.normals.empty()) {
            const glm::dvec3 n =
                nm * glm::dvec3(p.normals[3 * v], p.normals[3 * v + 1], p.normals[3 * v + 2]);
            x.n = glm::length(n) > 0 ? glm::normalize(n) : n;
          }
          if (!p.uv0.empty()) {
            x.uv = {p.uv0[2 * v], p.uv0[2 * v + 1]};
            if (tex && tex->transformed)
              x.uv = {tex->m[0] * x.uv.x + tex->m[2] * x.uv.y + tex->m[4],
                      tex->m[1] * x.uv.x + tex->m[3] * x.uv.y + tex->m[5]};
          }
          out.vertices.push_back(x);
        }
        for (std::size_t t = 0; t + 2 < p.indices.size(); t += 3)
          out.triangles.push_back({base + p.indices[t], base + p.indices[t + 1], base + p.indices[t + 2]});
      }
    }
  return out;
}

struct Errors {
  double position = 0, normal = 0, uv = 0;
  std::size_t unmatched_triangles = 0;
};

// Each variant vertex matched to the plain vertex nearest in (position, normal, UV), the
// position weighted by 1 / `extent` so that all three are of order one; the largest
// errors of the matches, and the variant triangles whose matched corners are no triangle
// of the plain file.
Errors compare(const Placed& plain, const Placed& variant, double extent) {
  Errors e;
  std::vector<std::size_t> match(variant.vertices.size());
  for (std::size_t i = 0; i < variant.vertices.size(); ++i) {
    const Vertex& v = variant.vertices[i];
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < plain.vertices.size(); ++j) {
      const Vertex& w = plain.vertices[j];
      const glm::dvec3 dp = (v.p - w.p) / extent, dn = v.n - w.n;
      const glm::dvec2 du = v.uv - w.uv;
      const double d = glm::dot(dp, dp) * 1e4 + glm::dot(dn, dn) + glm::dot(du, du) * 1e2;
      if (d < best) {
        best = d;
        match[i] = j;
      }
    }
    const Vertex& w = plain.vertices[match[i]];
    e.position = std::max(e.position, glm::length(v.p - w.p));
    e.normal = std::max(e.normal, glm::length(v.n - w.n));
    e.uv = std::max(e.uv, glm::length(v.uv - w.uv));
  }
  std::vector<std::array<std::size_t, 3>> sorted;
  for (auto t : plain.triangles) {
    std::sort(t.begin(), t.end());
    sorted.push_back(t);
  }
  std::sort(sorted.begin(), sorted.end());
  for (const auto& t : variant.triangles) {
    std::array<std::size_t, 3> m = {match[t[0]], match[t[1]], match[t[2]]};
    std::sort(m.begin(), m.end());
    if (!std::binary_search(sorted.begin(), sorted.end(), m)) ++e.unmatched_triangles;
  }
  return e;
}

double extent_of(const Placed& p) {
  glm::dvec3 lo(INFINITY), hi(-INFINITY);
  for (const Vertex& v : p.vertices) {
    lo = glm::min(lo, v.p);
    hi = glm::max(hi, v.p);
  }
  return std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
}

struct Variant {
  const char* file;
  int position_bits, uv_bits; // the encoder's quantisation (0: float, unquantised)
  double normal_tolerance;    // |n - n_plain|, from the encoder's 8-bit normals
};

void check_variants(const std::filesystem::path& plain_file, const std::vector<Variant>& variants,
                    std::size_t triangles) {
  const Placed plain = placed(load_gltf_scene(plain_file));
  ASSERT_EQ(plain.triangles.size(), triangles);
  const double extent = extent_of(plain);
  for (const Variant& v : variants) {
    SCOPED_TRACE(v.file);
    const Scene sc = load_gltf_scene(plain_file.parent_path() / "variants" / v.file);
    const Placed got = placed(sc);
    EXPECT_EQ(got.triangles.size(), triangles);
    const Errors e = compare(plain, got, extent);
    // A b-bit grid over the largest extent has steps of extent / (2^b - 1); rounding to it
    // moves a point by at most half a step on each axis.
    const double pos_step = extent / double((1 << v.position_bits) - 1);
    EXPECT_LE(e.position, 0.5 * std::sqrt(3.0) * pos_step * 1.01) << "step " << pos_step;
    EXPECT_LE(e.normal, v.normal_tolerance);
    if (v.uv_bits > 0) {
      // The Duck's UVs span less than [0, 1] on each axis.
      const double uv_step = 1.0 / double((1 << v.uv_bits) - 1);
      EXPECT_LE(e.uv, 0.5 * std::sqrt(2.0) * uv_step * 1.01) << "step " << uv_step;
    }
    EXPECT_EQ(e.unmatched_triangles, 0u);
    std::printf("[ measured ] %s: max position error %.3g (%.3g steps of %.3g), normal %.3g, uv %.3g\n",
                v.file, e.position, e.position / pos_step, pos_step, e.normal, e.uv);
  }
}

TEST(GltfCompression, DuckVariantsHaveTheDucksTrianglesAndVerticesWithinTheQuantisationStep) {
  // draco_transcoder's defaults: 11-bit positions, 10-bit UVs, 8-bit normals; gltfpack's:
  // 14-bit positions, 12-bit UVs, 8-bit normals (BYTE normalised, octahedral under -c).
  check_variants(kAssets / "Duck" / "Duck.gltf",
                 {{"Duck_draco.glb", 11, 10, 0.02},
                  {"Duck_quantized.glb", 14, 12, 0.02},
                  {"Duck_quantized_vpn.glb", 14, 12, 0.02},
                  {"Duck_meshopt.glb", 14, 12, 0.02},
                  {"Duck_meshopt_cc.gltf", 14, 12, 0.02},
                  {"Duck_meshopt_khr.glb", 14, 12, 0.02},
                  {"Duck_meshopt_khr_float.glb", 14, 12, 0.02}},
                 4212);
}

TEST(GltfCompression, BoxVariantsHaveTheBoxsTrianglesAndVerticesWithinTheQuantisationStep) {
  check_variants(
      kAssets / "Box" / "Box.gltf",
      {{"Box_draco.glb", 11, 0, 0.02}, {"Box_quantized.glb", 14, 0, 0.02}, {"Box_meshopt.glb", 14, 0, 0.02}},
      12);
}

} // namespace
} // namespace relray::scene::test
