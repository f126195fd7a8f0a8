// The human-readable scene summary printed by `relray info`.
#include "relray/scene/scene_loader.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace relray::scene {

namespace {

std::string vec(const glm::dvec3& v) {
  std::ostringstream s;
  s.precision(6);
  s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return s.str();
}

std::string spectrum(const SpectrumDesc& sp) { return sp.describe(); }

const char* object_type(ObjectDesc::Type t) {
  switch (t) {
  case ObjectDesc::Type::Sphere:
    return "sphere";
  case ObjectDesc::Type::Plane:
    return "plane";
  case ObjectDesc::Type::Box:
    return "box";
  case ObjectDesc::Type::Mesh:
    return "mesh";
  case ObjectDesc::Type::Gltf:
    return "gltf";
  }
  return "?";
}

std::string material_name(const Scene& scene, int index) {
  if (index < 0 || std::size_t(index) >= scene.materials.size()) return "(none)";
  return scene.materials[std::size_t(index)].name;
}

} // namespace

namespace {
// "texture [2] name (UV 1, transformed)".
std::string texture_ref(const Scene& scene, const TextureRef& t) {
  std::string s =
      "texture [" + std::to_string(t.texture) + "] " + scene.textures[std::size_t(t.texture)]->name;
  if (t.texcoord != 0 || t.transformed)
    s += std::string(" (UV ") + std::to_string(t.texcoord) +
         (t.transformed ? ", KHR_texture_transform)" : ")");
  return s;
}
} // namespace

std::string describe_scene(const Scene& scene) {
  std::ostringstream s;
  // Enough digits to tell beta = 0.9999999985 from 0.999999999.
  s.precision(12);
  s << "scene: " << (scene.file.empty() ? std::string("(from a string)") : scene.file.string()) << "\n";
  if (!scene.file_sha256.empty()) s << "  sha256: " << scene.file_sha256 << "\n";
  for (const std::string& o : scene.overrides)
    s << "  --set " << o << "\n";
  s << "  units: 1 scene unit = " << scene.length_m << " m\n";

  const CameraDesc& c = scene.camera;
  s << "camera: " << c.model << ", " << c.width << " x " << c.height << " px, ";
  if (c.model == "equirect")
    s << "full sky\n";
  else if (c.model == "fisheye")
    s << "equidistant, fov " << c.fov_deg << " deg across the inscribed circle\n";
  else
    s << "fov " << c.fov_deg << " deg (" << (c.fov_axis == 'y' ? "vertical" : "horizontal") << ")\n";
  s << "  event: ct = " << c.time << ", position " << vec(c.position) << "\n";
  s << "  forward " << vec(c.forward) << ", up " << vec(c.up) << " (in the observer frame)\n";
  if (!scene.camera_source.empty()) s << "  placed by the glTF camera " << scene.camera_source << "\n";
  if (c.velocity.at_rest()) {
    s << "  velocity: at rest\n";
  } else {
    s << "  velocity: beta = " << c.velocity.beta() << ", gamma = " << c.velocity.gamma()
      << ", rapidity = " << c.velocity.rapidity() << ", 1 - beta = " << c.velocity.one_minus_beta()
      << ", direction " << vec(c.velocity.direction()) << "\n";
  }

  s << "lights: " << scene.lights.size() << "\n";
  for (std::size_t i = 0; i < scene.lights.size(); ++i) {
    const LightDesc& l = scene.lights[i];
    s << "  [" << i << "] " << (l.name.empty() ? "" : l.name + ": ") << "directional, to light "
      << vec(l.direction_to_light) << ", " << spectrum(l.spectrum) << ", " << l.illuminance_lux << " lux\n";
  }

  s << "materials: " << scene.materials.size() << "\n";
  for (std::size_t i = 0; i < scene.materials.size(); ++i) {
    const MaterialDesc& m = scene.materials[i];
    if (m.type == MaterialDesc::Type::Lambert)
      s << "  [" << i << "] " << m.name << ": lambert, reflectance " << spectrum(m.spectrum);
    else
      s << "  [" << i << "] " << m.name << ": emitter, " << spectrum(m.spectrum) << " x " << m.scale;
    if (m.per_hit_colour()) {
      s << " x per hit the RGB upsampling of " << vec(m.factor);
      if (m.texture.used()) s << " x " << texture_ref(scene, m.texture);
      if (m.vertex_colours) s << " x COLOR_0";
    }
    if (m.emission) {
      const SurfaceEmission& e = *m.emission;
      s << "; emits ";
      if (e.texture.used())
        s << "per hit the RGB radiance of " << vec(e.factor) << " x " << texture_ref(scene, e.texture)
          << " x " << e.luminance << " cd/m^2";
      else
        s << spectrum(e.spectrum);
    }
    s << "\n";
  }

  s << "objects: " << scene.objects.size() << "\n";
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const ObjectDesc& o = scene.objects[i];
    s << "  [" << i << "] " << o.name << ": " << object_type(o.type);
    if (o.type != ObjectDesc::Type::Gltf) s << ", material " << material_name(scene, o.material);
    switch (o.type) {
    case ObjectDesc::Type::Sphere:
      s << ", center " << vec(o.center) << ", radius " << o.radius;
      break;
    case ObjectDesc::Type::Plane:
      s << ", point " << vec(o.point) << ", normal " << vec(o.normal);
      if (o.checker)
        s << ", checker " << o.checker->size << " with " << material_name(scene, o.checker->material);
      break;
    case ObjectDesc::Type::Box:
      s << ", min " << vec(o.box_min) << ", max " << vec(o.box_max);
      break;
    case ObjectDesc::Type::Mesh:
      s << ", " << o.vertices.size() << " vertices, " << o.triangles.size() << " triangles";
      break;
    case ObjectDesc::Type::Gltf: {
      std::size_t tris = 0;
      for (const InstanceDesc& in : o.instances)
        tris += scene.meshes[std::size_t(in.mesh)]->triangle_count();
      s << ", " << o.gltf_file.string() << ", " << o.instances.size() << " instances, " << tris
        << " triangles placed";
      // The world bounds, and how far from their centre the camera frames them: the
      // bounding sphere (radius r) fills the camera's narrower field of view 2a at
      // distance r / sin(a) (pinhole; for other models the pinhole fov is assumed).
      const glm::dvec3 size = o.bounds_max - o.bounds_min, centre = 0.5 * (o.bounds_min + o.bounds_max);
      const double r = 0.5 * glm::length(size);
      const double aspect = double(c.width) / double(c.height);
      const double half = 0.5 * c.fov_deg * std::numbers::pi / 180.0;
      const double t = std::tan(half);
      const double narrow = c.fov_axis == 'x' ? std::atan(aspect >= 1 ? t / aspect : t)
                                              : std::atan(aspect >= 1 ? t : t * aspect);
      s << "\n      bounds " << vec(o.bounds_min) << " to " << vec(o.bounds_max) << " (size " << vec(size)
        << ", centre " << vec(centre) << "); a camera " << r / std::sin(narrow)
        << " units from the centre frames it at fov " << c.fov_deg << " deg";
      const std::size_t shown = std::min<std::size_t>(o.instances.size(), 32);
      for (std::size_t k = 0; k < shown; ++k) {
        const InstanceDesc& in = o.instances[k];
        s << "\n      instance " << in.node << ": mesh [" << in.mesh << "] "
          << scene.meshes[std::size_t(in.mesh)]->name;
      }
      if (shown < o.instances.size())
        s << "\n      ... and " << o.instances.size() - shown << " more instances";
      break;
    }
    }
    s << "\n";
  }

  if (!scene.meshes.empty()) {
    s << "meshes: " << scene.meshes.size() << "\n";
    for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
      const MeshDesc& m = *scene.meshes[i];
      s << "  [" << i << "] " << m.name << ": " << m.primitives.size() << " primitives, "
        << m.triangle_count() << " triangles";
      for (const MeshPrimitive& p : m.primitives)
        s << "; " << p.vertex_count() << " vertices" << (p.normals.empty() ? " (geometric normals)" : "")
          << (p.uv0.empty() ? "" : " with UV 0") << (p.uv1.empty() ? "" : ", UV 1")
          << (p.colours.empty() ? "" : ", COLOR_0") << ", material " << material_name(scene, p.material);
      s << "\n";
    }
  }
  if (!scene.textures.empty()) {
    s << "textures: " << scene.textures.size() << "\n";
    for (std::size_t i = 0; i < scene.textures.size(); ++i)
      s << "  [" << i << "] " << scene.textures[i]->name << ": " << scene.textures[i]->width << " x "
        << scene.textures[i]->height << " texels, sRGB decoded to linear, bilinear\n";
  }
  if (!scene.warnings.empty()) {
    s << "ignored: " << scene.warnings.size() << "\n";
    for (const std::string& w : scene.warnings)
      s << "  " << w << "\n";
  }

  s << "background: ";
  if (scene.background.spectrum)
    s << spectrum(*scene.background.spectrum) << " x " << scene.background.scale << "\n";
  else
    s << "black\n";

  const RenderOptions& r = scene.render;
  s << "render: " << r.spp << " spp, seed " << r.seed << ", effects " << r.effects.to_string()
    << ", spectral " << to_string(r.spectral.method) << " with " << r.spectral.samples << " samples\n";
  s << "output: " << scene.output.exr.string();
  if (!scene.output.aovs.empty()) {
    s << ", aovs";
    for (Aov a : scene.output.aovs)
      s << " " << to_string(a);
  }
  if (!scene.output.spectral_exr.empty())
    s << ", spectral " << scene.output.spectral_exr.string() << " ("
      << scene.output.spectral_wavelengths_nm.size() << " wavelengths, "
      << scene.output.spectral_wavelengths_nm.front() << " to " << scene.output.spectral_wavelengths_nm.back()
      << " nm)";
  s << "\n";
  return s.str();
}

} // namespace relray::scene
