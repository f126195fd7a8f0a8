// Outputs that survive other tools (docs/outputs.md, "EXR conventions"), checked with
// third-party readers only: oiiotool, OpenImageIO's Python binding (Debian's
// python3-openimageio, run with /usr/bin/python3) and the OpenEXR library. Ids are FLOAT
// channels of exact integers; Z is +inf where nothing is hit; a pinhole at rest carries
// worldToCamera and worldToNDC, checked against the camera of docs/camera.md computed
// here; an equirect carries envmap = latlong with the pixel-centre offset documented
// against OpenEXR's LatLongMap; the colour-space tag agrees with chromaticities; the
// compression options.
#include "e2e_util.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfChromaticitiesAttribute.h>
#include <OpenEXR/ImfEnvmap.h>
#include <OpenEXR/ImfEnvmapAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfMatrixAttribute.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <gtest/gtest.h>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

namespace relray::e2e {
namespace {

// A pinhole at rest looking slightly down past a small sphere; the sky fills the top rows.
const std::string kScene = R"({ "format": "relray-scene/1",
  "camera": { "position": [0.3, 1.2, -4], "forward": [0.1, -0.1, 1], "up": [0, 1, 0], "fov_deg": 60,
              "resolution": [64, 48], "velocity": { "beta": 0 } },
  "lights": [ { "type": "directional", "direction_to_light": [0.2, 1, -0.3],
                "spectrum": { "planck": { "temperature_K": 5000 } }, "illuminance_lux": 1000 } ],
  "materials": { "a": { "type": "lambert", "reflectance": 0.5 }, "b": { "type": "lambert", "reflectance": 0.8 } },
  "objects": [ { "type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "a" },
               { "type": "sphere", "center": [0.8, 1.0, 3], "radius": 0.3, "material": "b" } ],
  "render": { "spp": 1, "spectral": { "samples": 8 } },
  "output": { "exr": "out.exr", "aovs": ["depth", "normal", "object_id", "material_id"] } })";

// One FLOAT channel as the OpenEXR library reads it.
std::vector<float> imf_channel(const std::filesystem::path& p, const std::string& name,
                               Imf::PixelType* type) {
  Imf::InputFile in(p.c_str());
  const Imath::Box2i dw = in.header().dataWindow();
  const int w = dw.max.x + 1, h = dw.max.y + 1;
  const Imf::Channel* c = in.header().channels().findChannel(name);
  if (!c) throw std::runtime_error("no channel " + name);
  *type = c->type;
  std::vector<float> v(size_t(w) * size_t(h));
  Imf::FrameBuffer fb;
  fb.insert(name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(v.data()), sizeof(float),
                             sizeof(float) * size_t(w)));
  in.setFrameBuffer(fb);
  in.readPixels(0, h - 1);
  return v;
}

std::filesystem::path render(const std::string& name, const std::string& args = "",
                             const std::string& scene = kScene) {
  const auto dir = test_dir(name);
  const RunResult r =
      run_relray("render " + write_text(dir / "s.json", scene).string() + " --reproducible " + args);
  if (r.exit_code != 0) throw std::runtime_error(r.output);
  return dir / "out.exr";
}

// The number after `label` in oiiotool's --printstats output ("Stats Min: 0.000000 ...").
double stat(const std::string& out, const std::string& label) {
  const size_t at = out.find(label);
  if (at == std::string::npos) throw std::runtime_error("no " + label + " in " + out);
  return std::stod(out.substr(at + label.size()));
}

TEST(ExrInterop, IdsAndDepthReadTheSameInEveryReader) {
  const auto exr = render("interop_ids");
  Imf::PixelType t;
  const std::vector<float> ids = imf_channel(exr, "object_id", &t);
  EXPECT_EQ(t, Imf::FLOAT);
  const std::vector<float> z = imf_channel(exr, "Z", &t);
  EXPECT_EQ(t, Imf::FLOAT);
  std::set<float> seen(ids.begin(), ids.end());
  EXPECT_EQ(seen, (std::set<float>{0.0f, 1.0f, 2.0f}));
  // Z: +inf exactly where nothing is hit (the sky), finite and positive elsewhere.
  for (size_t p = 0; p < ids.size(); ++p) {
    if (ids[p] == 0.0f)
      EXPECT_EQ(z[p], std::numeric_limits<float>::infinity()) << p;
    else
      EXPECT_TRUE(std::isfinite(z[p]) && z[p] > 0.0f) << p;
  }
  EXPECT_EQ(ids[5], 0.0f); // top row: sky

  // oiiotool: the statistics are the integers.
  const RunResult st = run_command("oiiotool " + exr.string() + " --ch object_id --printstats");
  ASSERT_EQ(st.exit_code, 0) << st.output;
  EXPECT_EQ(stat(st.output, "Stats Min:"), 0.0) << st.output;
  EXPECT_EQ(stat(st.output, "Stats Max:"), 2.0) << st.output;
  const RunResult mst = run_command("oiiotool " + exr.string() + " --ch material_id --printstats");
  EXPECT_EQ(stat(mst.output, "Stats Max:"), 2.0) << mst.output;

  // OIIO's Python binding, read_image("float"): the same integers.
  const RunResult py =
      run_command("/usr/bin/python3 -c \"import OpenImageIO as o, sys; i = o.ImageInput.open(sys.argv[1]); "
                  "s = i.spec(); a = i.read_image('float'); k = list(s.channelnames).index('object_id'); "
                  "print(sorted(set(a[:, :, k].flatten().tolist())))\" " +
                  exr.string());
  ASSERT_EQ(py.exit_code, 0) << py.output;
  EXPECT_EQ(py.output, "[0.0, 1.0, 2.0]\n");

  // A round trip through oiiotool keeps ids and depth bit for bit.
  const auto rt = exr.parent_path() / "rt.exr";
  const RunResult cp = run_command("oiiotool " + exr.string() + " -o " + rt.string());
  ASSERT_EQ(cp.exit_code, 0) << cp.output;
  EXPECT_EQ(imf_channel(rt, "object_id", &t), ids);
  EXPECT_EQ(t, Imf::FLOAT);
  EXPECT_EQ(imf_channel(rt, "Z", &t), z);
}

TEST(ExrInterop, PinholeMatricesProjectWorldPointsOntoTheirPixels) {
  const auto exr = render("interop_matrices");
  Imf::InputFile in(exr.c_str());
  ASSERT_TRUE(Imf::hasWorldToCamera(in.header()));
  ASSERT_TRUE(Imf::hasWorldToNDC(in.header()));
  EXPECT_FALSE(Imf::hasEnvmap(in.header()));
  const Imath::M44f w2c = Imf::worldToCamera(in.header()), w2n = Imf::worldToNDC(in.header());

  // The camera of docs/camera.md, here: right = forward x up, fov across the width.
  const PinholeConvention cam({0.1, -0.1, 1}, {0, 1, 0}, 60.0, 64, 48);
  const double pos[3] = {0.3, 1.2, -4}, c[3] = {0.8, 1.0, 3};
  double v[3], xc = 0, yc = 0, zc = 0;
  for (int k = 0; k < 3; ++k) {
    v[k] = c[k] - pos[k];
    xc += v[k] * cam.r[size_t(k)];
    yc += v[k] * cam.u[size_t(k)];
    zc += v[k] * cam.f[size_t(k)];
  }
  const double px = (xc / zc / cam.tx + 1.0) * 0.5 * 64, py = (1.0 - yc / zc / cam.ty) * 0.5 * 48;

  Imath::V3f pc, pn;
  w2c.multVecMatrix(Imath::V3f(float(c[0]), float(c[1]), float(c[2])), pc);
  w2n.multVecMatrix(Imath::V3f(float(c[0]), float(c[1]), float(c[2])), pn);
  EXPECT_NEAR(pc.x, xc, 1e-5);
  EXPECT_NEAR(pc.y, yc, 1e-5);
  EXPECT_NEAR(pc.z, zc, 1e-5); // in front: positive z (OpenEXR's left-handed camera space)
  EXPECT_NEAR(pn.x * 64, px, 1e-3);
  EXPECT_NEAR(pn.y * 48, py, 1e-3);

  // The pixel the point falls in sees the sphere (object 2) at its distance minus the radius.
  const Exr e = read_exr(exr);
  const int i = int(px), j = int(py);
  ASSERT_TRUE(i > 2 && i < 61 && j > 2 && j < 45) << px << " " << py;
  EXPECT_EQ(e.at("object_id", i, j), 2.0f);
  EXPECT_NEAR(e.at("Z", i, j), std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) - 0.3, 0.03);

  // A moving camera's aberrated image has no such matrix; without aberration it has.
  const auto moving =
      render("interop_moving", "--set camera.velocity.beta=0.5 --set camera.velocity.direction=[0,0,1]");
  EXPECT_FALSE(Imf::hasWorldToNDC(Imf::InputFile(moving.c_str()).header()));
  const auto classical =
      render("interop_classical", "--set camera.velocity.beta=0.5 --set camera.velocity.direction=[0,0,1] "
                                  "--set render.effects.aberration=false");
  EXPECT_TRUE(Imf::hasWorldToNDC(Imf::InputFile(classical.c_str()).header()));
}

TEST(ExrInterop, EquirectIsALatLongEnvmapHalfAPixelFromOpenExrs) {
  nlohmann::json sc = nlohmann::json::parse(kScene);
  sc["camera"].erase("fov_deg");
  sc["camera"]["model"] = "equirect";
  sc["camera"]["forward"] = {0, 0, 1};
  sc["output"]["aovs"] = nlohmann::json::array({"world_direction"});
  const auto exr = render("interop_envmap", "", sc.dump());
  Imf::InputFile in(exr.c_str());
  ASSERT_TRUE(Imf::hasEnvmap(in.header()));
  EXPECT_EQ(Imf::envmap(in.header()), Imf::ENVMAP_LATLONG);
  EXPECT_FALSE(Imf::hasWorldToNDC(in.header()));
  // relray's pixel centre (i + 0.5, j + 0.5) is OpenEXR's pixel position
  // ((i + 0.5) (W - 1) / W, (j + 0.5) (H - 1) / H), and OpenEXR's direction (x, y, z) is the
  // world's with the camera looking along +z, up +y (docs/outputs.md).
  const Exr e = read_exr(exr);
  const Imath::Box2i dw = in.header().dataWindow();
  for (int j = 0; j < 48; j += 7)
    for (int i = 0; i < 64; i += 5) {
      const Imath::V3f d = Imf::LatLongMap::direction(
          dw, Imath::V2f(float((i + 0.5) * 63.0 / 64.0), float((j + 0.5) * 47.0 / 48.0)));
      EXPECT_NEAR(e.at("world_dir.X", i, j), d.x, 2e-5) << i << "," << j;
      EXPECT_NEAR(e.at("world_dir.Y", i, j), d.y, 2e-5) << i << "," << j;
      EXPECT_NEAR(e.at("world_dir.Z", i, j), d.z, 2e-5) << i << "," << j;
    }
}

TEST(ExrInterop, ColourSpaceTagAgreesWithChromaticities) {
  for (const std::string cs : {"rec709", "acescg"}) {
    const auto exr = render("interop_cs_" + cs, "--set output.colorspace=" + cs);
    const Exr e = read_exr(exr); // OIIO's reader: the tag it reports, not OpenEXR's default "Linear"
    EXPECT_EQ(e.spec.get_string_attribute("oiio:ColorSpace"), cs == "rec709" ? "lin_rec709" : "ACEScg");
    Imf::InputFile in(exr.c_str());
    const Imf::Chromaticities c = Imf::chromaticities(in.header());
    EXPECT_NEAR(c.red.x, cs == "rec709" ? 0.64 : 0.713, 1e-6) << cs;
    EXPECT_NEAR(c.white.x, cs == "rec709" ? 0.3127 : 0.32168, 1e-6) << cs;
    // relray's own display command still recognises the space.
    const RunResult d = run_relray("display " + exr.string() + " " + (exr.parent_path() / "d.png").string());
    EXPECT_EQ(d.exit_code, 0) << d.output;
  }
}

TEST(ExrInterop, CompressionOptions) {
  const auto zip = render("interop_zip");
  const Exr ref = read_exr(zip);
  for (const std::string m : {"none", "rle", "zips", "piz"}) {
    const auto exr = render("interop_" + m, "--compression " + m);
    Imf::InputFile in(exr.c_str());
    EXPECT_EQ(in.header().compression(), m == "none"   ? Imf::NO_COMPRESSION
                                         : m == "rle"  ? Imf::RLE_COMPRESSION
                                         : m == "zips" ? Imf::ZIPS_COMPRESSION
                                                       : Imf::PIZ_COMPRESSION);
    const Exr e = read_exr(exr);
    for (const auto& [name, data] : ref.channels)
      EXPECT_EQ(e.channels.at(name), data) << m << " " << name;
  }
  // Lossy: refused unless asked for, and never with AOVs.
  const auto dir = test_dir("interop_lossy");
  const std::string scene = write_text(dir / "s.json", kScene).string();
  RunResult r = run_relray("render " + scene + " --compression dwaa --set output.aovs=[]");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("dwaa is lossy, for preview files only: set output.lossy: true"), std::string::npos)
      << r.output;
  r = run_relray("render " + scene + " --compression dwaa --set output.lossy=true");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("not with output.aovs"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.exr"));
  r = run_relray("render " + scene + " --compression dwab --set output.lossy=true --set output.aovs=[]");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(Imf::InputFile((dir / "out.exr").c_str()).header().compression(), Imf::DWAB_COMPRESSION);
  // Half AOVs: the unit vectors only.
  const Exr h = read_exr(render("interop_half", "--set output.half_aovs=true"));
  for (int c = 0; c < h.spec.nchannels; ++c) {
    const std::string n = h.spec.channelnames[size_t(c)];
    EXPECT_EQ(h.spec.channelformat(c), n.rfind("N.", 0) == 0 ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT)
        << n;
  }
}

} // namespace
} // namespace relray::e2e
