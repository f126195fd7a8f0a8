// The fast path for inline mesh arrays (src/scene/inline_mesh_text.h) against nlohmann's
// own parse of the same text: the same doubles bit for bit, the same indices, the same
// digest in the header's compact scene; and every malformed mesh still gets the generic
// path's one-line message naming the file and the JSON path.
#include "../../src/scene/inline_mesh_text.h"
#include "relray/util/sha256.h"
#include "scene_test_util.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>

namespace relray::scene::test {
namespace {

// Whitespace JSON allows between tokens, in varied amounts.
const char* const kSpace[] = {"", " ", "\t", "\n", "\r\n", "  \n\t ", " \r"};

// Spellings of the grid coordinate v (an integer 0..8): as an integer, with a fraction,
// with exponents, with a leading "-0"-free negative zero where v = 0.
std::string spell_grid(int v, std::mt19937& gen) {
  const std::string n = std::to_string(v);
  const std::string forms[] = {n, n + ".0", n + "e0", n + "E+0", n + "0e-1", "0." + n + "e1", n + ".000"};
  if (v == 0) {
    const std::string zero[] = {"0", "-0", "0.0", "-0.0", "0e5", "-0E-3", "0.0e0"};
    return zero[gen() % 7];
  }
  return forms[gen() % 7];
}

// Heights: values that nlohmann and from_chars must round identically, including
// subnormals, 17-digit and over-long decimals, and exponents of both signs (moderate ones:
// a height far beyond the grid's size would make its triangles degenerate).
std::string spell_height(std::mt19937& gen) {
  static const char* const special[] = {"-0",
                                        "-0.0",
                                        "1e-310",
                                        "4.9406564584124654e-324",
                                        "2.2250738585072011e-308",
                                        "0.1000000000000000055511151231257827021181583404541015625",
                                        "0.30000000000000004",
                                        "123456",
                                        "-98765",
                                        "1e3",
                                        "-2.5E+2",
                                        "999.9999999999999",
                                        "7.0e-3",
                                        "1.5E2",
                                        "3",
                                        "-17"};
  const unsigned pick = gen() % 24;
  if (pick < 16) return special[pick];
  std::uniform_real_distribution<double> u(-100.0, 100.0);
  char buf[64];
  const char* fmt[] = {"%.17g", "%.7g", "%.3e", "%.12f", "%.1f", "%.16E", "%.9g", "%g"};
  std::snprintf(buf, sizeof buf, fmt[pick - 16], u(gen) * std::pow(10.0, double(int(gen() % 9) - 4)));
  return buf;
}

std::string index_spelling(int i, std::mt19937& gen) {
  const std::string n = std::to_string(i);
  switch (gen() % 6) {
  case 0:
    return n + ".0";
  case 1:
    return n + "e0";
  case 2:
    return i == 0 ? "-0" : n;
  case 3:
    return i == 0 ? "0E-1" : n + "0E-1";
  default:
    return n;
  }
}

// A mesh object text over a 9 x 9 grid (81 vertices, 128 triangles): x and y are the grid
// coordinates, z a height; all spelt in varied ways, with varied whitespace.
std::string mesh_object_text(std::mt19937& gen) {
  auto ws = [&] { return std::string(kSpace[gen() % 7]); };
  std::string v = "[" + ws();
  for (int j = 0; j < 9; ++j)
    for (int i = 0; i < 9; ++i) {
      v += (j || i ? "," + ws() : "") + "[" + ws() + spell_grid(i, gen) + ws() + "," + ws() +
           spell_grid(j, gen) + ws() + "," + ws() + spell_height(gen) + ws() + "]" + ws();
    }
  v += "]";
  std::string t = "[" + ws();
  bool first = true;
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < 8; ++i) {
      const int a = 9 * j + i, b = a + 1, c = a + 9, d = c + 1;
      for (const auto& tri : {std::array{a, b, d}, std::array{a, d, c}}) {
        t += std::string(first ? "" : ",") + ws() + "[" + ws() + index_spelling(tri[0], gen) + ws() + "," +
             ws() + index_spelling(tri[1], gen) + ws() + "," + ws() + index_spelling(tri[2], gen) + ws() +
             "]";
        first = false;
      }
    }
  t += ws() + "]";
  return "{" + ws() + "\"type\": \"mesh\"," + ws() + "\"material\": \"white\", \"vertices\":" + ws() + v +
         "," + ws() + "\"triangles\"" + ws() + ":" + ws() + t + ws() + "}";
}

// minimal_scene() with the mesh object texts appended to its objects.
std::string scene_with(const std::vector<std::string>& meshes) {
  std::string s = minimal_scene().dump(2);
  const std::string sphere_end = "\"type\": \"sphere\"\n    }";
  const std::size_t at = s.find(sphere_end);
  EXPECT_NE(at, std::string::npos);
  std::string extra;
  for (const std::string& m : meshes)
    extra += ",\n" + m;
  s.insert(at + sphere_end.size(), extra);
  return s;
}

// The triangle nlohmann's document holds: read as the generic path reads an index.
glm::ivec3 triangle_of(const Json& t) {
  glm::ivec3 out;
  for (int k = 0; k < 3; ++k)
    out[k] = t[std::size_t(k)].is_number_float() ? int(t[std::size_t(k)].get<double>())
                                                 : int(t[std::size_t(k)].get<long long>());
  return out;
}

TEST(InlineMeshFastPath, SameNumbersBitForBitAsNlohmann) {
  std::mt19937 gen(2024);
  for (int trial = 0; trial < 20; ++trial) {
    const std::string text = scene_with({mesh_object_text(gen), mesh_object_text(gen)});
    // The fast path takes all four arrays of this text...
    const std::vector<detail::MeshArraySpan> spans = detail::locate_mesh_arrays(text);
    ASSERT_EQ(spans.size(), 4u);
    EXPECT_EQ(detail::read_mesh_arrays(text, spans).arrays.size(), 4u);
    // ...and the loader's scene holds what nlohmann's document holds.
    const Json doc = Json::parse(text);
    const Scene sc = load_scene_string(text, "m.json", temp_dir());
    ASSERT_EQ(sc.objects.size(), 3u);
    const Json compact = Json::parse(sc.source_json);
    for (std::size_t o = 1; o < 3; ++o) {
      const Json& vj = doc["objects"][o]["vertices"];
      const Json& tj = doc["objects"][o]["triangles"];
      const ObjectDesc& obj = sc.objects[o];
      ASSERT_EQ(obj.vertices.size(), vj.size());
      for (std::size_t i = 0; i < vj.size(); ++i)
        for (int k = 0; k < 3; ++k)
          ASSERT_EQ(std::bit_cast<std::uint64_t>(obj.vertices[i][k]),
                    std::bit_cast<std::uint64_t>(vj[i][std::size_t(k)].get<double>()))
              << "trial " << trial << " objects[" << o << "].vertices[" << i << "][" << k
              << "]: " << vj[i][std::size_t(k)].dump();
      ASSERT_EQ(obj.triangles.size(), tj.size());
      for (std::size_t i = 0; i < tj.size(); ++i)
        ASSERT_EQ(obj.triangles[i], triangle_of(tj[i])) << "trial " << trial << " triangle " << i;
      // The header's summaries: nlohmann's compact text of the arrays, hashed here.
      EXPECT_EQ(compact["objects"][o]["vertices"]["sha256"], util::sha256_hex(vj.dump()));
      EXPECT_EQ(compact["objects"][o]["vertices"]["length"], 81);
      EXPECT_EQ(compact["objects"][o]["vertices"]["numbers"], 243);
      EXPECT_EQ(compact["objects"][o]["triangles"]["sha256"], util::sha256_hex(tj.dump()));
      EXPECT_EQ(compact["objects"][o]["triangles"]["length"], 128);
    }
    // The generic path (an override that reaches into the objects turns the fast path
    // off) gives the same header text.
    const Scene generic = load_scene_string(text, "m.json", temp_dir(), {"objects[0].material=white"});
    EXPECT_EQ(generic.source_json, sc.source_json);
  }
}

TEST(InlineMeshFastPath, ShortArraysAndOtherKeysStayInTheDocument) {
  // 21 vertices (63 numbers) are kept in full in the header, so the fast path leaves them;
  // a "vertices" key outside the objects array, or in a nested object, is not a mesh's.
  std::string v = "[";
  for (int i = 0; i < 21; ++i)
    v += (i ? ",[" : "[") + std::to_string(i) + ", " + std::to_string(i % 2) + ", 5]";
  v += "]";
  const std::string text = "{\"format\": \"relray-scene/1\", \"x\": {\"vertices\": " + v +
                           "}, \"objects\": [{\"a\": {\"vertices\": " + v + "}, \"vertices\": " + v + "}]}";
  EXPECT_TRUE(detail::locate_mesh_arrays(text).empty());
}

// The loader's message for a scene text ("" when it loads). With the override, which reaches
// into the objects, the fast path is off: the generic path's message.
std::string message(const std::string& text, const std::vector<std::string>& overrides = {}) {
  return error_of_text(text, overrides);
}

// A valid 128-triangle mesh with one spot replaced: `what` is "v" or "t", `i` the element,
// `k` the component (-1: the whole element), `with` the replacement text.
std::string mesh_with(char what, int i, int k, const std::string& with) {
  std::string v = "[", t = "[";
  for (int j = 0; j < 9; ++j)
    for (int x = 0; x < 9; ++x) {
      const int n = 9 * j + x;
      std::string c[3] = {std::to_string(x), std::to_string(j), "5.25"};
      if (what == 'v' && n == i && k >= 0) c[k] = with;
      const std::string e =
          what == 'v' && n == i && k < 0 ? with : "[" + c[0] + ", " + c[1] + ", " + c[2] + "]";
      v += (n ? ", " : "") + e;
    }
  int n = 0;
  for (int j = 0; j < 8; ++j)
    for (int x = 0; x < 8; ++x) {
      const int a = 9 * j + x, b = a + 1, c = a + 9, d = c + 1;
      for (const auto& tri : {std::array{a, b, d}, std::array{a, d, c}}) {
        std::string s[3] = {std::to_string(tri[0]), std::to_string(tri[1]), std::to_string(tri[2])};
        if (what == 't' && n == i && k >= 0) s[k] = with;
        const std::string e =
            what == 't' && n == i && k < 0 ? with : "[" + s[0] + ", " + s[1] + ", " + s[2] + "]";
        t += (n ? ",\n" : "") + e;
        ++n;
      }
    }
  return scene_with({"{\"type\": \"mesh\", \"material\": \"white\", \"vertices\": " + v + "]," +
                     " \"triangles\": " + t + "]}"});
}

TEST(InlineMeshFastPath, ValidBaseMeshTakesTheFastPath) {
  const std::string text = mesh_with('x', 0, 0, "");
  const auto spans = detail::locate_mesh_arrays(text);
  ASSERT_EQ(spans.size(), 2u);
  EXPECT_EQ(detail::read_mesh_arrays(text, spans).arrays.size(), 2u);
  EXPECT_EQ(message(text), "");
}

struct Malformed {
  char what;
  int i, k;
  const char* with;
  const char* path; // of the message
  const char* hint;
};

TEST(InlineMeshFastPath, MalformedMeshesGetTheGenericMessage) {
  const Malformed cases[] = {
      {'t', 17, -1, "[0, 1]", "objects[1].triangles[17]", "expected a triangle [i, j, k]"},
      {'t', 17, -1, "[0, 1, 2, 3]", "objects[1].triangles[17]", "got an array of 4 elements"},
      {'t', 17, -1, "7", "objects[1].triangles[17]", "expected a triangle [i, j, k]"},
      {'t', 17, 1, "\"a\"", "objects[1].triangles[17][1]", "expected a vertex index (an integer in [0, 80])"},
      {'t', 17, 1, "null", "objects[1].triangles[17][1]", "got null"},
      {'t', 17, 1, "true", "objects[1].triangles[17][1]", "got true"},
      {'t', 17, 1, "81", "objects[1].triangles[17][1]", "expected an integer in [0, 80], got 81"},
      {'t', 17, 1, "1e9", "objects[1].triangles[17][1]", "expected an integer in [0, 80], got 1e+09"},
      {'t', 17, 1, "99999999999", "objects[1].triangles[17][1]", "got 99999999999"},
      {'t', 17, 1, "-1", "objects[1].triangles[17][1]", "got -1"},
      {'t', 17, 1, "1.5", "objects[1].triangles[17][1]", "got 1.5"},
      {'t', 17, 1, "9", "objects[1].triangles[17]", "degenerate triangle [9, 9, 18]"},
      {'v', 40, 2, "1e13", "objects[1].vertices[40][2]", "magnitude <= 1e+12"},
      {'v', 40, 2, "-12345678901234567890", "objects[1].vertices[40][2]", "magnitude <= 1e+12"},
      {'v', 40, 2, "\"5\"", "objects[1].vertices[40][2]", "(write the number without quotes)"},
      {'v', 40, -1, "[1, 2]", "objects[1].vertices[40]", "expected an array of 3 numbers"},
      {'v', 40, -1, "{}", "objects[1].vertices[40]", "expected an array of 3 numbers"},
  };
  for (const Malformed& c : cases) {
    const std::string text = mesh_with(c.what, c.i, c.k, c.with);
    const std::string got = message(text);
    EXPECT_SCENE_ERROR(got, c.path, c.hint);
    EXPECT_EQ(got.find('\n'), std::string::npos) << got;
    // The same words as the generic path's.
    EXPECT_EQ(got, message(text, {"objects[0].material=white"})) << c.with;
  }
}

TEST(InlineMeshFastPath, SyntaxErrorsInsideAnArrayGiveTheirLineAndColumn) {
  // Tokens JSON does not have, numbers beyond double, and a truncated file: the message is
  // the generic parser's, with the line and column in the original text.
  for (const char* bad : {"NaN", "nan", "Infinity", "-inf", "1e400", "0x10", "01", "1.", ".5", "+1", "1e"}) {
    const std::string text = mesh_with('v', 40, 2, bad);
    const std::string got = message(text);
    EXPECT_EQ(got.rfind("test.json: line ", 0), 0u) << bad << ": " << got;
    EXPECT_NE(got.find("JSON syntax error"), std::string::npos) << bad << ": " << got;
    EXPECT_EQ(got, message(text, {"objects[0].material=white"})) << bad;
    // The line is the vertices' line (they are all on one line here).
    const std::size_t line =
        1 +
        std::size_t(std::count(text.begin(), text.begin() + std::ptrdiff_t(text.find("\"vertices\"")), '\n'));
    EXPECT_NE(got.find("line " + std::to_string(line) + ","), std::string::npos) << bad << ": " << got;
  }
  const std::string whole = mesh_with('x', 0, 0, "");
  ASSERT_NE(whole.find("[40, 50, 49]"), std::string::npos);
  const std::string cut = whole.substr(0, whole.find("[40, 50, 49]") + 5);
  const std::string got = message(cut);
  EXPECT_EQ(got.rfind("test.json: line ", 0), 0u) << got;
  EXPECT_NE(got.find("JSON syntax error"), std::string::npos) << got;
  EXPECT_EQ(got.find('\n'), std::string::npos) << got;
}

} // namespace
} // namespace relray::scene::test
