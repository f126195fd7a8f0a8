#include "relray/render/metadata.h"

#include "relray/render/cryptomatte.h"

#include "relray/relativity/lorentz.h"
#include "relray/render/sampler.h"
#include "relray/spectral/colour.h"
#include "relray/util/compressed_text.h"
#include "relray/util/decimal.h"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <glm/geometric.hpp>
#include <sstream>
#include <variant>

namespace relray::render {

namespace {

using util::g17;
Attribute v3d(std::string name, const glm::dvec3& v) {
  return Attribute::v3d(std::move(name), v.x, v.y, v.z);
}

// The Lorentz boost from S to S' (docs/physics.md section 1) as a 4x4 matrix acting on
// column four-vectors (ct, x, y, z): column j is the boost of the j-th basis vector. A pure
// boost is symmetric, so Imath's row-vector convention reads the same matrix.
std::vector<double> boost_matrix(const relativity::Velocity& v) {
  std::vector<double> m(16);
  for (int j = 0; j < 4; ++j) {
    relativity::FourVector e;
    (j == 0 ? e.t : e.x[j - 1]) = 1.0;
    const relativity::FourVector b = relativity::boost_to_observer(v, e);
    m[size_t(j)] = b.t;
    for (int i = 1; i < 4; ++i)
      m[size_t(4 * i + j)] = b.x[i - 1];
  }
  return m;
}

// Camera axes to S' axes in Imath's convention (row vectors, as OpenEXR's worldToCamera):
// rows are the camera's right, up and forward in S', so d_S' = d_camera * M.
std::vector<double> camera_to_frame(const camera::Observer& o) {
  const glm::dvec3 r = o.right(), u = o.up(), f = o.forward();
  return {r.x, r.y, r.z, 0.0, u.x, u.y, u.z, 0.0, f.x, f.y, f.z, 0.0, 0.0, 0.0, 0.0, 1.0};
}

// OpenEXR's worldToCamera and worldToNDC (ImfStandardAttributes.h) of a pinhole, in
// Imath's row-vector convention (p' = p * M, as Imath's multVecMatrix, which divides by
// w). Camera space as OpenEXR defines it: left-handed, +x right, +y up, +z the viewing
// direction, origin at the camera; relray's camera axes (right = forward x up, up,
// forward; docs/conventions.md) are exactly that. NDC: (0, 0) the top-left and (1, 1) the
// bottom-right corner of the display window, x right, y down; z is discarded (relray
// writes 1 / camera z there). tx, ty: tan of the half fields of view.
void add_camera_matrices(std::vector<Attribute>& a, const camera::Observer& o, double tx, double ty) {
  const glm::dvec3 r = o.right(), u = o.up(), f = o.forward(), c = o.position();
  double w2c[4][4] = {{r.x, u.x, f.x, 0.0},
                      {r.y, u.y, f.y, 0.0},
                      {r.z, u.z, f.z, 0.0},
                      {-glm::dot(c, r), -glm::dot(c, u), -glm::dot(c, f), 1.0}};
  // Camera -> homogeneous NDC: x' = x / (2 tx) + z / 2, y' = -y / (2 ty) + z / 2, z' = 1,
  // w' = z, so x' / w' = (x / (z tx) + 1) / 2 (docs/conventions.md's sx, from -1 to 1
  // across the width) and y' / w' = (1 - y / (z ty)) / 2.
  const double proj[4][4] = {
      {0.5 / tx, 0.0, 0.0, 0.0}, {0.0, -0.5 / ty, 0.0, 0.0}, {0.5, 0.5, 0.0, 1.0}, {0.0, 0.0, 1.0, 0.0}};
  std::vector<double> cam(16), ndc(16, 0.0);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      cam[size_t(4 * i + j)] = w2c[i][j];
      for (int k = 0; k < 4; ++k)
        ndc[size_t(4 * i + j)] += w2c[i][k] * proj[k][j];
    }
  a.push_back(Attribute::m44d("worldToCamera", std::move(cam)));
  a.push_back(Attribute::m44d("worldToNDC", std::move(ndc)));
}

// OpenEXR's capDate ("YYYY:MM:DD HH:MM:SS", local time) and utcOffset (seconds, UTC =
// local time + utcOffset) of now; fixed at the Unix epoch in UTC for --reproducible files.
void add_capture_date(std::vector<Attribute>& a, bool reproducible) {
  std::tm local{};
  const std::time_t now = reproducible ? std::time_t(0) : std::time(nullptr);
  if (reproducible)
    gmtime_r(&now, &local);
  else
    localtime_r(&now, &local);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y:%m:%d %H:%M:%S", &local);
  a.push_back(Attribute::str("capDate", buf));
  a.push_back(Attribute::float32("utcOffset", reproducible ? 0.0f : float(-local.tm_gmtoff)));
}
} // namespace

std::vector<Attribute> make_metadata(const PreparedScene& scene, const camera::Observer& observer,
                                     const camera::Projection& projection, const RenderPlan& plan,
                                     const RenderStats& st, const FrameOptions& options, bool reproducible) {
  std::vector<Attribute> a;
  const SceneInfo& sc = scene.info();
  const std::string version = RELRAY_VERSION;
  a.push_back(Attribute::str("Software", "relray " + version));
  a.push_back(Attribute::str("relray:version", version));
  a.push_back(Attribute::str("relray:scene_file", sc.file.string()));
  a.push_back(Attribute::str("relray:scene_sha256", sc.file_sha256));
  // The compact scene (meshes summarised, scene::Scene::source_json); above 64 KiB, e.g.
  // thousands of objects, zlib-compressed as base64 in relray:scene_json_z.
  if (sc.source_json.size() <= kMaxHeaderSceneJson) {
    a.push_back(Attribute::str("relray:scene_json", sc.source_json));
  } else {
    a.push_back(Attribute::str("relray:scene_json",
                               "compressed: " + std::to_string(sc.source_json.size()) +
                                   " bytes of JSON in relray:scene_json_z (zlib, base64; docs/outputs.md)"));
    a.push_back(Attribute::str("relray:scene_json_z", util::deflate_base64(sc.source_json)));
  }
  std::string ov;
  for (const std::string& o : sc.overrides)
    ov += (ov.empty() ? "" : "\n") + o;
  a.push_back(Attribute::str("relray:overrides", ov));

  a.push_back(Attribute::str("relray:camera", projection.describe()));
  a.push_back(Attribute::str("relray:camera_model", projection.model()));
  for (const camera::ProjectionParameter& p : projection.parameters()) {
    if (const double* d = std::get_if<double>(&p.value))
      a.push_back(Attribute::real("relray:" + p.name, *d));
    else
      a.push_back(Attribute::str("relray:" + p.name, std::get<std::string>(p.value)));
  }
  // The camera event (ct, x) in S.
  a.push_back(Attribute::real("relray:camera_ct", observer.time()));
  a.push_back(v3d("relray:camera_position", observer.position()));
  // The orientation the frame used (unit, up orthogonal to forward, in S'), which for an
  // animation is the observer's of that frame rather than the scene's camera.
  a.push_back(v3d("relray:camera_forward", observer.forward()));
  a.push_back(v3d("relray:camera_up", observer.up()));
  a.push_back(Attribute::m44d("relray:camera_to_frame", camera_to_frame(observer)));
  a.push_back(Attribute::str("relray:pixel_convention", projection.pixel_convention()));
  // The standard camera matrices, for the pinhole when a world point's pixel is a linear
  // projection: without aberration (at rest, or effects.aberration false) the world ray is
  // the camera's own direction. A moving camera's aberrated image has no such matrix.
  if (projection.model() == "pinhole" && !plan.aberrate) {
    const double w = projection.width(), h = projection.height();
    const auto right = projection.direction(w, 0.5 * h), top = projection.direction(0.5 * w, 0.0);
    if (right && top) add_camera_matrices(a, observer, right->x / right->z, top->y / top->z);
  }
  // OpenEXR's envmap attribute: the equirect is a latitude-longitude map (docs/outputs.md
  // states its pixel-centre convention against OpenEXR's LatLongMap).
  if (projection.model() == "equirect") a.push_back(Attribute::integer("envmap", 0));

  const relativity::Velocity& v = observer.velocity();
  a.push_back(v3d("relray:beta", v.beta_vector()));
  a.push_back(Attribute::real("relray:beta_magnitude", v.beta()));
  a.push_back(Attribute::real("relray:gamma", v.gamma()));
  a.push_back(Attribute::real("relray:rapidity", v.rapidity()));
  a.push_back(v3d("relray:velocity_direction", v.direction()));
  a.push_back(Attribute::m44d("relray:boost", boost_matrix(v)));
  a.push_back(Attribute::str("relray:effects", scene.effects().to_string()));

  a.push_back(Attribute::str("relray:spectral_method", scene::to_string(plan.spectral_method)));
  a.push_back(Attribute::integer("relray:spectral_samples", plan.spectral_samples));
  a.push_back(Attribute::str(
      "relray:spectral_error",
      "smooth spectra: piecewise-linear interpolant on observer wavelengths (" +
          std::to_string(plan.spectral_samples) + " at least, raised per term until the bound is within " +
          g17(plan.spectral_tolerance) +
          "); bound per term = max over D of max_c |Q_N - Q_(N+1)/2|_c / max_c Q_N,c, D in [" +
          g17(plan.doppler_min) + ", " + g17(plan.doppler_max) + "]: " + plan.spectral_error_summary() +
          "; line spectra exact"));
  a.push_back(Attribute::real("relray:spectral_error_max", plan.spectral_error_max()));
  a.push_back(Attribute::integer("relray:spp", options.spp));
  // The replicas actually used (replica_count): the degrees of freedom of every stderr
  // is this minus 1 (relray diff reads it).
  a.push_back(Attribute::integer("relray:replicas", int(replica_count(options.spp, options.replicas))));
  a.push_back(Attribute::str("relray:seed", std::to_string(options.seed)));
  a.push_back(Attribute::str("relray:sampler",
                             "correlated multi-jittered (Kensler 2013), counter-based hash; the spp "
                             "samples as relray:replicas independently scrambled patterns"));
  a.push_back(Attribute::str("relray:plan", plan.describe()));
  if (st.partial()) {
    // Written only for a frame stopped early (FrameControl::stop): a reader must not take
    // it for a finished render. The stop comes between batches of samples, so a pixel may
    // hold fewer than spp: the spp channel gives each pixel's count.
    std::uint64_t started = 0, samples = 0;
    for (std::uint32_t n : st.samples_reached) {
      started += n > 0 ? 1 : 0;
      samples += n;
    }
    a.push_back(Attribute::str("relray:partial",
                               "stopped early: " + std::to_string(st.pixels_rendered) + " of " +
                                   std::to_string(st.pixels_total) + " pixels have all " +
                                   std::to_string(options.spp) + " samples, " +
                                   std::to_string(started - std::min(started, st.pixels_rendered)) +
                                   " have fewer (" + std::to_string(samples) +
                                   " samples in all); the channel spp gives each pixel's samples. A pixel's "
                                   "value is the mean of its samples; pixels without samples are 0 (alpha 0, "
                                   "ids 0 = none), and relative_noise counts them"));
  }
  a.push_back(Attribute::real("relray:relative_noise", st.relative_noise));
  a.push_back(Attribute::str(
      "relray:noise_definition",
      "rms over pixels of the standard error of pixel luminance (from each sample's "
      "luminance, so the channels' covariances are in it) / mean pixel luminance; treats the "
      "stratified samples as independent, so it overstates smooth pixels' error (docs/outputs.md); "
      "-1 when there is no estimate (spp < 2, black image)"));
  // Counts as doubles: exact up to 2^53, where EXR's int attributes stop at 2^31.
  a.push_back(Attribute::real("relray:nonfinite_samples", double(st.nonfinite_samples)));
  a.push_back(Attribute::real("relray:clamped_samples", double(st.clamped_samples)));
  a.push_back(Attribute::real("relray:clamped_values", double(st.clamped_values)));
  add_capture_date(a, reproducible);
  if (!reproducible) {
    a.push_back(Attribute::real("relray:render_time_s", st.seconds));
    a.push_back(Attribute::integer("relray:threads", st.threads));
  }

  const bool aces = sc.colorspace == scene::OutputColourSpace::AcesCg;
  const auto& ch = aces ? spectral::kAcesCgChromaticities : spectral::kRec709Chromaticities;
  a.push_back(Attribute::floats("chromaticities", std::vector<float>(ch.begin(), ch.end())));
  // The pixels are absolute: RGB (1, 1, 1) has a luminance of 1 cd/m^2 (OpenEXR's
  // whiteLuminance, the luminance in cd/m^2 of that RGB; the Y row of both XYZ -> RGB
  // matrices sums to 1 at their white).
  a.push_back(Attribute::float32("whiteLuminance", 1.0f));
  // OIIO's colour-space tag, which OIIO readers take over OpenEXR's default "Linear": the
  // names of these spaces in relray's data/config.ocio (and OCIO's ACES configs).
  a.push_back(Attribute::str("oiio:ColorSpace", aces ? "ACEScg" : "lin_rec709"));
  a.push_back(Attribute::str(
      "relray:colorspace",
      aces ? "scene-linear ACEScg: AP1 primaries, ACES white, Bradford-adapted from D65 (ACEScg)"
           : "scene-linear Rec.709 primaries, D65 white (lin_rec709)"));
  const bool ten = sc.observer == scene::ColourObserver::Cie1964_10deg;
  a.push_back(Attribute::str("relray:observer", ten ? "CIE 1964 10-degree" : "CIE 1931 2-degree"));
  a.push_back(Attribute::str(
      "relray:units",
      std::string(ten ? "Y10 = 683 lm/W * integral ybar10(lambda) L(lambda) d lambda (10-degree "
                        "observer, cd/m^2 scale)"
                      : "Y = 683 lm/W * integral ybar(lambda) L(lambda) d lambda in cd/m^2") +
          (aces ? " (RGB = linear ACEScg of that XYZ)" : " (RGB = linear Rec.709 of that XYZ)")));
  std::string aovs =
      "A: coverage, the fraction of the pixel's samples whose film point has a ray (R, G, B are "
      "premultiplied by it)";
  for (const AovSpec& t : aov_table()) {
    // Each key with its channels ("normal (N.X, N.Y, N.Z): ...").
    std::string ch;
    for (const char* c : t.channels)
      ch += (ch.empty() ? "" : ", ") + std::string(c);
    if (scene::is_cryptomatte(t.aov)) ch = std::string(cryptomatte_layer(t.aov)) + "NN.R, G, B, A";
    aovs += std::string("; ") + scene::to_string(t.aov) + " (" + ch + "): " + t.doc;
  }
  a.push_back(Attribute::str("relray:aovs", aovs));
  if (std::find(plan.aovs.begin(), plan.aovs.end(), scene::Aov::MaterialId) != plan.aovs.end()) {
    // What each material_id value names (1 + the index in the scene's materials).
    std::string ids;
    for (size_t m = 0; m < scene.material_names().size(); ++m)
      ids += (ids.empty() ? "" : "; ") + std::to_string(m + 1) + ": " + scene.material_names()[m];
    a.push_back(Attribute::str("relray:material_ids", "0: no hit; " + ids));
  }
  // Cryptomatte: each layer's name, hash, conversion and manifest (render/cryptomatte.h).
  for (scene::Aov k : plan.aovs)
    if (scene::is_cryptomatte(k))
      for (Attribute& m :
           cryptomatte_metadata(cryptomatte_layer(k), k == scene::Aov::CryptoObject ? scene.object_names()
                                                                                    : scene.material_names()))
        a.push_back(std::move(m));
  return a;
}

} // namespace relray::render
