#include "convert.h"

#include "relray/scene/choices.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cstring>
#include <glm/vec3.hpp>

namespace relray::python {

namespace py = pybind11;

namespace {

py::tuple vec3(const glm::dvec3& v) { return py::make_tuple(v.x, v.y, v.z); }

const char* object_type(scene::ObjectDesc::Type t) {
  switch (t) {
  case scene::ObjectDesc::Type::Sphere:
    return "sphere";
  case scene::ObjectDesc::Type::Plane:
    return "plane";
  case scene::ObjectDesc::Type::Box:
    return "box";
  case scene::ObjectDesc::Type::Mesh:
    return "mesh";
  case scene::ObjectDesc::Type::Gltf:
    return "gltf";
  }
  return "?";
}

py::list aov_names(const std::vector<scene::Aov>& aovs) {
  py::list out;
  for (scene::Aov a : aovs)
    out.append(scene::to_string(a));
  return out;
}

} // namespace

py::object channel_array(const render::Channel& c, int width, int height) {
  py::array_t<float> a({py::ssize_t(height), py::ssize_t(width)});
  std::memcpy(a.mutable_data(), c.data.data(), c.data.size() * sizeof(float));
  return a;
}

py::object rgb_array(const render::Image& image) {
  const render::Channel *r = image.find("R"), *g = image.find("G"), *b = image.find("B");
  if (!r || !g || !b) return py::none();
  py::array_t<float> a({py::ssize_t(image.height), py::ssize_t(image.width), py::ssize_t(3)});
  float* out = a.mutable_data();
  const std::size_t n = std::size_t(image.width) * std::size_t(image.height);
  for (std::size_t i = 0; i < n; ++i) {
    out[3 * i] = r->data[i];
    out[3 * i + 1] = g->data[i];
    out[3 * i + 2] = b->data[i];
  }
  return a;
}

py::dict attributes_dict(const render::Image& image) {
  py::dict d;
  for (const render::Attribute& a : image.attributes) {
    const py::str key(a.name);
    switch (a.type) {
    case render::Attribute::Type::String:
      // Bytes that are not UTF-8 (a scene's own names may hold any) stay readable.
      d[key] = py::reinterpret_steal<py::object>(
          PyUnicode_DecodeUTF8(a.s.data(), py::ssize_t(a.s.size()), "surrogateescape"));
      break;
    case render::Attribute::Type::Int:
      d[key] = a.i;
      break;
    case render::Attribute::Type::Double:
      d[key] = a.d;
      break;
    case render::Attribute::Type::Float:
      d[key] = double(float(a.d)); // the float32 the EXR holds
      break;
    case render::Attribute::Type::FloatVector:
      d[key] = py::cast(a.v);
      break;
    case render::Attribute::Type::V3d:
      d[key] = py::make_tuple(a.dv[0], a.dv[1], a.dv[2]);
      break;
    case render::Attribute::Type::M44d: {
      py::list rows;
      for (int i = 0; i < 4; ++i)
        rows.append(py::make_tuple(a.dv[4 * i], a.dv[4 * i + 1], a.dv[4 * i + 2], a.dv[4 * i + 3]));
      d[key] = rows;
      break;
    }
    }
  }
  return d;
}

py::dict stats_dict(const render::RenderStats& s) {
  py::dict d;
  d["seconds"] = s.seconds;
  d["threads"] = s.threads;
  d["primary_rays"] = s.primary_rays;
  d["shadow_rays"] = s.shadow_rays;
  d["aov_rays"] = s.aov_rays;
  d["pixels_rendered"] = s.pixels_rendered;
  d["pixels_total"] = s.pixels_total;
  d["nonfinite_samples"] = s.nonfinite_samples;
  d["clamped_samples"] = s.clamped_samples;
  d["clamped_values"] = s.clamped_values;
  // None where the CLI prints "noise n/a" (fewer than 2 spp, or a black image).
  d["relative_noise"] = s.relative_noise >= 0.0 ? py::object(py::float_(s.relative_noise)) : py::none();
  return d;
}

py::dict info_dict(const scene::Scene& sc, const render::RenderPlan& plan, const std::string& text) {
  py::dict scene;
  scene["file"] = sc.file.string();
  scene["sha256"] = sc.file_sha256;
  scene["length_m"] = sc.length_m;
  scene["overrides"] = py::cast(sc.overrides);

  const scene::CameraDesc& c = sc.camera;
  py::dict velocity;
  velocity["beta"] = c.velocity.beta();
  velocity["gamma"] = c.velocity.gamma();
  velocity["rapidity"] = c.velocity.rapidity();
  velocity["one_minus_beta"] = c.velocity.one_minus_beta();
  velocity["direction"] = vec3(c.velocity.direction());
  py::dict camera;
  camera["model"] = c.model;
  camera["resolution"] = py::make_tuple(c.width, c.height);
  camera["fov_deg"] = c.fov_deg;
  camera["fov_axis"] = std::string(1, c.fov_axis);
  camera["time"] = c.time;
  camera["position"] = vec3(c.position);
  camera["forward"] = vec3(c.forward);
  camera["up"] = vec3(c.up);
  camera["velocity"] = velocity;

  py::list lights;
  for (const scene::LightDesc& l : sc.lights) {
    py::dict d;
    d["name"] = l.name;
    d["direction_to_light"] = vec3(l.direction_to_light);
    d["spectrum"] = l.spectrum.describe();
    d["illuminance_lux"] = l.illuminance_lux;
    lights.append(d);
  }
  py::list materials;
  for (const scene::MaterialDesc& m : sc.materials) {
    py::dict d;
    d["name"] = m.name;
    d["type"] = m.type == scene::MaterialDesc::Type::Emitter ? "emitter" : "lambert";
    d["spectrum"] = m.spectrum.describe();
    d["scale"] = m.scale;
    d["textured"] = m.per_hit_colour();
    materials.append(d);
  }
  py::list objects;
  for (const scene::ObjectDesc& o : sc.objects) {
    py::dict d;
    d["name"] = o.name;
    d["type"] = object_type(o.type);
    d["material"] =
        o.material >= 0 ? py::object(py::str(sc.materials[std::size_t(o.material)].name)) : py::none();
    objects.append(d);
  }
  py::dict render;
  render["spp"] = sc.render.spp;
  render["seed"] = sc.render.seed;
  render["replicas"] = sc.render.replicas;
  render["effects"] = sc.render.effects.to_string();
  render["spectral_method"] = scene::to_string(sc.render.spectral.method);
  render["spectral_samples"] = sc.render.spectral.samples;
  render["observer"] = scene::to_string(sc.render.observer);
  py::dict output;
  output["exr"] = sc.output.exr.string();
  output["aovs"] = aov_names(sc.output.aovs);
  output["compression"] = scene::to_string(sc.output.compression);
  output["colorspace"] = scene::to_string(sc.output.colorspace);
  output["spectral_exr"] = sc.output.spectral_exr.empty()
                               ? py::object(py::none())
                               : py::object(py::str(sc.output.spectral_exr.string()));

  py::list terms;
  for (const render::SpectralTermPlan& t : plan.spectral_terms) {
    py::dict d;
    d["what"] = t.what;
    d["nodes"] = t.nodes;
    d["error"] = t.error;
    d["at_doppler"] = t.at_doppler;
    d["within_tolerance"] = t.within_tolerance;
    d["method"] = t.method;
    terms.append(d);
  }
  py::dict p;
  p["at_rest"] = plan.at_rest;
  p["aberrate"] = plan.aberrate;
  p["doppler_factor"] = plan.doppler_factor;
  p["shadow_rays"] = plan.shadow_rays;
  p["background"] = plan.background;
  p["lambert_light_pairs"] = plan.lambert_light_pairs;
  p["spectral_method"] = scene::to_string(plan.spectral_method);
  p["spectral_samples"] = plan.spectral_samples;
  p["spectral_spacing_nm"] = plan.spectral_spacing_nm;
  p["spectral_tolerance"] = plan.spectral_tolerance;
  p["doppler_range"] = py::make_tuple(plan.doppler_min, plan.doppler_max);
  p["doppler_range_source"] = plan.doppler_range_source;
  p["spectral_error_max"] = plan.spectral_error_max();
  p["spectral_terms"] = terms;
  p["aovs"] = aov_names(plan.aovs);

  py::dict d;
  d["scene"] = scene;
  d["camera"] = camera;
  d["lights"] = lights;
  d["materials"] = materials;
  d["objects"] = objects;
  d["background"] = sc.background.spectrum ? py::object(py::str(sc.background.spectrum->describe()))
                                           : py::object(py::none());
  d["render"] = render;
  d["output"] = output;
  d["plan"] = p;
  d["text"] = text;
  return d;
}

} // namespace relray::python
