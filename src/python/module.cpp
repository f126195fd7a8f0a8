// The `relray` Python module (docs/python.md): load a scene, render it, trace rays and
// generate worldlines from Python, with numpy arrays in and out. A thin front end beside
// the CLI (src/cli/main.cpp): it calls the same engine functions in the same order, so an
// image equals the CLI's EXR of the same scene and settings bit for bit, and errors carry
// the CLI's one-line messages.
#include "convert.h"
#include "released.h"

#include "relray/camera/observer.h"
#include "relray/camera/projection.h"
#include "relray/io/exr.h"
#include "relray/relativity/acceleration_profile.h"
#include "relray/render/prepared_scene.h"
#include "relray/render/ray_batch.h"
#include "relray/render/ray_query.h"
#include "relray/render/render_plan.h"
#include "relray/render/renderer.h"
#include "relray/scene/formats/ray_list_file.h"
#include "relray/scene/formats/worldline_profile.h"
#include "relray/scene/limits.h"
#include "relray/scene/scene_loader.h"
#include "relray/util/decimal.h"
#include "relray/util/message_text.h"
#include "work_bounds.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace py = pybind11;
using namespace relray;

namespace {

using util::g17;

// A loaded scene and what it was loaded from: render() and trace() load it again with
// their own overrides added, as the CLI's --spp, --seed and `relray trace` do.
struct PyScene {
  std::string path;
  std::vector<std::string> sets; // "path=JSON", the CLI's --set arguments
  std::shared_ptr<const scene::Scene> scene;
};

struct PyImage {
  int width = 0, height = 0;
  py::object rgb, channels, metadata, stats, spectral;
  bool partial = false;
};

// A value error of the caller's arguments, in the CLI's words.
[[noreturn]] void fail(const std::string& what) { throw std::runtime_error(what); }

// relray.RelrayWarning (a UserWarning): what the CLI prints as "relray: warning: ...".
// A plain pointer, kept for the process's life: a static py::object would be released
// after the interpreter is gone.
PyObject*& warning_class() {
  static PyObject* cls = nullptr;
  return cls;
}

void warn(const std::string& text) {
  py::module_::import("warnings")
      .attr("warn")(util::message_line(text), py::reinterpret_borrow<py::object>(warning_class()), 2);
}

std::shared_ptr<const scene::Scene> load(const std::string& path, const std::vector<std::string>& sets) {
  std::shared_ptr<const scene::Scene> out;
  std::atomic<bool> unused{false};
  python::run_released(
      [&] { out = std::make_shared<const scene::Scene>(scene::load_scene_file(path, sets)); }, unused);
  return out;
}

PyScene load_scene(const py::object& path, const py::object& set) {
  PyScene s;
  s.path = py::str(py::module_::import("os").attr("fspath")(path));
  if (!set.is_none()) {
    const py::object dumps = py::module_::import("json").attr("dumps");
    for (const auto& [k, v] : py::cast<py::dict>(set)) {
      if (!py::isinstance<py::str>(k))
        throw py::type_error("set: keys are scene paths as str, such as 'render.spp'");
      const std::string key = py::cast<std::string>(k);
      // A str is the CLI's text after --set path= (parsed as JSON, else taken as a string);
      // anything else is written as compact JSON, as one types it: {"camera.resolution":
      // [32, 18]} is `--set camera.resolution=[32,18]`.
      if (py::isinstance<py::str>(v)) {
        s.sets.push_back(key + "=" + py::cast<std::string>(v));
        continue;
      }
      try {
        s.sets.push_back(key + "=" +
                         py::cast<std::string>(dumps(v, py::arg("separators") = py::make_tuple(",", ":"),
                                                     py::arg("allow_nan") = false)));
      } catch (const py::error_already_set&) {
        fail("set['" + key + "']: expected a JSON value (number, str, bool, list or dict), got " +
             py::cast<std::string>(py::repr(v)));
      }
    }
  }
  s.scene = load(s.path, s.sets);
  for (const std::string& w : s.scene->warnings)
    warn(w);
  return s;
}

std::optional<long long> whole(const py::object& v, const char* name, long long lo, long long hi) {
  if (v.is_none()) return std::nullopt;
  if (py::isinstance<py::bool_>(v) || !py::isinstance<py::int_>(v))
    fail(std::string(name) + ": expected a whole number from " + std::to_string(lo) + " to " +
         std::to_string(hi) + ", got " + py::cast<std::string>(py::repr(v)));
  const py::int_ i = py::reinterpret_borrow<py::int_>(v);
  if (!(i >= py::int_(lo) && i <= py::int_(hi)))
    fail(std::string(name) + ": expected a whole number from " + std::to_string(lo) + " to " +
         std::to_string(hi) + ", got " + py::cast<std::string>(py::repr(v)));
  return py::cast<long long>(i);
}

std::optional<std::string> seed_text(const py::object& v) {
  if (v.is_none()) return std::nullopt;
  const char* expected = "seed: expected a whole number from 0 to 2^64-1, got ";
  if (py::isinstance<py::bool_>(v) || !py::isinstance<py::int_>(v))
    fail(expected + py::cast<std::string>(py::repr(v)));
  const py::int_ i = py::reinterpret_borrow<py::int_>(v);
  if (i < py::int_(0) || i > py::int_(0xFFFFFFFFFFFFFFFFull))
    fail(expected + py::cast<std::string>(py::repr(v)));
  return py::cast<std::string>(py::str(py::handle(i))); // through the loader, as the CLI's --seed
}

PyImage to_python(render::Image&& img, const render::RenderStats& stats, const scene::OutputDesc& out) {
  // The values as the EXR stores them (HALF AOVs rounded when output.half_aovs asks).
  io::round_as_stored(img, io::write_options(out, stats.threads));
  PyImage p;
  p.width = img.width;
  p.height = img.height;
  p.rgb = python::rgb_array(img);
  py::dict channels;
  for (const render::Channel& c : img.channels)
    channels[py::str(c.name)] = python::channel_array(c, img.width, img.height);
  p.channels = channels;
  p.metadata = python::attributes_dict(img);
  p.stats = python::stats_dict(stats);
  p.spectral = py::none();
  p.partial = stats.partial();
  return p;
}

PyImage render_scene(const PyScene& s, const py::object& spp, const py::object& seed,
                     const py::object& threads, bool reproducible) {
  std::vector<std::string> sets = s.sets;
  const std::optional<long long> n = whole(spp, "spp", 1, 1 << 24);
  const std::optional<std::string> sd = seed_text(seed);
  const int nthreads = int(whole(threads, "threads", 1, 4096).value_or(0));
  if (n) sets.push_back("render.spp=" + std::to_string(*n));
  if (sd) sets.push_back("render.seed=" + *sd);
  const std::shared_ptr<const scene::Scene> scp = (n || sd) ? load(s.path, sets) : s.scene;
  const scene::Scene& sc = *scp;
  render::RenderResult r;
  render::FrameControl control;
  python::run_released(
      [&] {
        cli::check_memory(sc, false); // before anything large is allocated
        const render::PreparedScene prepared(sc);
        const camera::Observer observer = camera::Observer::from_camera(sc.camera);
        const std::unique_ptr<const camera::Projection> projection = camera::make_projection(sc.camera);
        render::FrameOptions options{std::uint32_t(sc.render.spp), sc.render.seed, nthreads, &control};
        options.replicas = std::uint32_t(sc.render.replicas);
        if (!sc.output.spectral_exr.empty()) options.spectral_nm = sc.output.spectral_wavelengths_nm;
        r = render::render_observer(prepared, observer, *projection, sc.output.aovs, options, reproducible);
      },
      control.stop);
  const render::RenderStats& st = r.stats;
  if (st.nonfinite_samples > 0)
    warn(std::to_string(st.nonfinite_samples) +
         " samples were NaN and were left out of their pixels; see relray:nonfinite_samples in the metadata");
  if (st.clamped_samples > 0)
    warn(std::to_string(st.clamped_samples) +
         " samples overflowed double and were clamped to the float maximum 3.4e38 keeping their colour; see "
         "relray:clamped_samples in the metadata");
  if (st.clamped_values > 0)
    warn(std::to_string(st.clamped_values) +
         " pixel values exceeded the float32 range and were scaled or clamped to +-3.4e38; see "
         "relray:clamped_values in the metadata");
  PyImage img = to_python(std::move(r.image), st, sc.output);
  if (r.spectral) {
    PyImage spectral = to_python(std::move(*r.spectral), st, sc.output);
    img.spectral = py::cast(std::move(spectral));
  }
  return img;
}

py::dict scene_info(const PyScene& s) {
  std::string text;
  std::optional<render::RenderPlan> plan;
  std::atomic<bool> unused{false};
  python::run_released(
      [&] {
        // As `relray info`: prepared first, so that a scene the render refuses is an error here.
        const render::PreparedScene prepared(*s.scene);
        const camera::Observer observer = camera::Observer::from_camera(s.scene->camera);
        plan = render::make_plan(prepared, observer, s.scene->output.aovs);
        text =
            scene::describe_scene(*s.scene) + "\nrender plan (what will be computed):\n" + plan->describe();
      },
      unused);
  return python::info_dict(*s.scene, *plan, text);
}

py::dict trace(const PyScene& s, const py::object& rays_in, const py::object& wavelengths_in,
               const py::object& threads) {
  const int nthreads = int(whole(threads, "threads", 1, 4096).value_or(0));
  const py::array_t<double, py::array::c_style | py::array::forcecast> rays =
      py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(rays_in);
  if (!rays || rays.ndim() != 2 || rays.shape(1) != 7)
    fail("rays: expected an N x 7 array of numbers (t, x, y, z, dx, dy, dz per row, docs/trace.md), got " +
         (rays
              ? "shape " + py::cast<std::string>(py::str(py::module_::import("numpy").attr("shape")(rays_in)))
              : py::cast<std::string>(py::repr(py::type::of(rays_in)))));
  const py::ssize_t n = rays.shape(0);
  std::vector<scene::ObserverRay> list(static_cast<std::size_t>(n));
  const double* v = rays.data();
  for (py::ssize_t i = 0; i < n; ++i) {
    const double row[7] = {v[7 * i],     v[7 * i + 1], v[7 * i + 2], v[7 * i + 3],
                           v[7 * i + 4], v[7 * i + 5], v[7 * i + 6]};
    if (const std::string why = scene::observer_ray_from_values(row, list[std::size_t(i)]); !why.empty())
      fail("rays[" + std::to_string(i) + "]: " + why);
  }
  std::vector<double> wavelengths;
  if (!wavelengths_in.is_none())
    for (const py::handle w : wavelengths_in) {
      const double x = py::cast<double>(w);
      if (!(x > 0.0) || !std::isfinite(x) || x > 1e9)
        fail("wavelengths: expected observer wavelengths in nm, > 0, got " +
             py::cast<std::string>(py::repr(w)));
      wavelengths.push_back(x);
    }
  // As `relray trace`: the same preparation and the same answers (render/ray_batch.h).
  std::vector<std::string> sets = s.sets;
  for (const std::string& o : render::RayTracer::scene_overrides())
    sets.push_back(o);
  const std::shared_ptr<const scene::Scene> scp = load(s.path, sets);
  const scene::Scene& sc = *scp;
  std::vector<render::RayAnswer> answers(list.size());
  std::atomic<bool> stop{false};
  python::run_released(
      [&] {
        const render::PreparedScene prepared(sc, sc.camera.velocity.rapidity());
        const render::RayTracer tracer(prepared, sc.camera.velocity, wavelengths);
        tbb::task_arena arena(nthreads > 0 ? nthreads : tbb::task_arena::automatic);
        arena.execute([&] {
          // Each answer depends only on its ray, so the numbers are the same on any thread count.
          tbb::parallel_for(tbb::blocked_range<std::size_t>(0, list.size(), 256),
                            [&](const tbb::blocked_range<std::size_t>& r) {
                              if (stop.load(std::memory_order_relaxed)) return;
                              for (std::size_t i = r.begin(); i != r.end(); ++i)
                                answers[i] = tracer.answer(list[i]);
                            });
        });
      },
      stop);
  const std::size_t N = list.size();
  auto column = [&](auto get) {
    py::array_t<double> a(static_cast<py::ssize_t>(N));
    double* p = a.mutable_data();
    for (std::size_t i = 0; i < N; ++i)
      p[i] = get(i);
    return a;
  };
  py::dict d;
  d["t"] = column([&](std::size_t i) { return list[i].t; });
  d["x"] = column([&](std::size_t i) { return list[i].position.x; });
  d["y"] = column([&](std::size_t i) { return list[i].position.y; });
  d["z"] = column([&](std::size_t i) { return list[i].position.z; });
  d["dx"] = column([&](std::size_t i) { return list[i].direction.x; });
  d["dy"] = column([&](std::size_t i) { return list[i].direction.y; });
  d["dz"] = column([&](std::size_t i) { return list[i].direction.z; });
  d["world_dx"] = column([&](std::size_t i) { return answers[i].world.direction.x; });
  d["world_dy"] = column([&](std::size_t i) { return answers[i].world.direction.y; });
  d["world_dz"] = column([&](std::size_t i) { return answers[i].world.direction.z; });
  d["D"] = column([&](std::size_t i) { return answers[i].world.doppler; });
  py::array_t<bool> hit(static_cast<py::ssize_t>(N));
  py::array_t<std::int32_t> object(static_cast<py::ssize_t>(N)), material(static_cast<py::ssize_t>(N));
  py::list object_name, material_name;
  for (std::size_t i = 0; i < N; ++i) {
    const render::RayAnswer& a = answers[i];
    hit.mutable_data()[i] = a.hit;
    object.mutable_data()[i] = a.object;
    material.mutable_data()[i] = a.material;
    object_name.append(a.object >= 0 ? sc.objects[std::size_t(a.object)].name : "");
    material_name.append(a.material >= 0 ? sc.materials[std::size_t(a.material)].name : "");
  }
  const py::object array = py::module_::import("numpy").attr("array");
  d["hit"] = hit;
  d["distance"] = column([&](std::size_t i) { return answers[i].distance; });
  d["object"] = object;
  d["object_name"] = array(object_name, py::arg("dtype") = "str");
  d["material"] = material;
  d["material_name"] = array(material_name, py::arg("dtype") = "str");
  d["X"] = column([&](std::size_t i) { return answers[i].xyz.x; });
  d["Y"] = column([&](std::size_t i) { return answers[i].xyz.y; });
  d["Z"] = column([&](std::size_t i) { return answers[i].xyz.z; });
  for (std::size_t k = 0; k < wavelengths.size(); ++k)
    d[py::str("L_" + g17(wavelengths[k]) + "nm")] =
        column([&](std::size_t i) { return answers[i].spectral_radiance[k]; });
  return d;
}

py::array_t<double> worldline(const py::object& profile, const py::object& tolerance) {
  std::string name;
  scene::WorldlineProfile wp;
  if (py::isinstance<py::dict>(profile)) {
    name = "<profile>";
    const std::string text = py::cast<std::string>(py::module_::import("json").attr("dumps")(profile));
    wp = scene::load_worldline_profile_string(text, name);
  } else {
    name = py::cast<std::string>(py::str(py::module_::import("os").attr("fspath")(profile)));
    wp = scene::load_worldline_profile_file(name);
  }
  if (!tolerance.is_none()) {
    const double t = py::cast<double>(tolerance);
    if (!(t >= 1e-13 && t <= 1e-3)) fail("tolerance: expected a number from 1e-13 to 0.001, got " + g17(t));
    wp.profile.tolerance = t;
  }
  relativity::GeneratedWorldline g;
  std::atomic<bool> unused{false};
  python::run_released(
      [&] {
        try {
          g = relativity::generate_worldline(wp.profile);
        } catch (const relativity::AccelerationProfileError& e) {
          const std::string where = e.segment >= 0 ? "segments[" + std::to_string(e.segment) + "]: " : "";
          throw std::runtime_error(name + ": " + where + e.what());
        }
      },
      unused);
  bool with_q = !g.rows.empty();
  for (const auto& r : g.rows)
    with_q = with_q && r.orientation.has_value();
  const py::ssize_t cols = with_q ? 12 : 8;
  py::array_t<double> a({py::ssize_t(g.rows.size()), cols});
  double* p = a.mutable_data();
  for (const relativity::WorldlineRow& r : g.rows) {
    const double v[8] = {r.tau, r.event.t, r.event.x.x, r.event.x.y, r.event.x.z, r.u.x, r.u.y, r.u.z};
    p = std::copy(v, v + 8, p);
    if (with_q) {
      const double q[4] = {r.orientation->w, r.orientation->x, r.orientation->y, r.orientation->z};
      p = std::copy(q, q + 4, p);
    }
  }
  return a;
}

} // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "relray's engine: load, render, trace and generate worldlines (docs/python.md)";
  m.attr("__version__") = RELRAY_VERSION;
  static py::exception<std::runtime_error> scene_error(m, "SceneError", PyExc_ValueError);
  scene_error.attr("__doc__") =
      "An error in a scene, its overrides or an argument, with the CLI's one-line message.";
  warning_class() = PyErr_NewExceptionWithDoc(
      "relray.RelrayWarning", "What the CLI prints as 'relray: warning: ...'", PyExc_UserWarning, nullptr);
  m.attr("RelrayWarning") = py::reinterpret_borrow<py::object>(warning_class());
  // Every error the CLI prints as "relray: error: ..." (scene, worldline, ray and I/O
  // errors, the memory bound) is a SceneError with that text; pybind11's own exceptions
  // (TypeError for a wrong argument type) and MemoryError keep theirs.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const py::builtin_exception&) {
      throw;
    } catch (const py::error_already_set&) {
      throw;
    } catch (const std::runtime_error& e) {
      PyErr_SetString(scene_error.ptr(), util::message_line(e.what()).c_str());
    }
  });

  py::class_<PyScene>(m, "Scene", "A loaded scene (relray.load_scene)")
      .def_readonly("path", &PyScene::path, "The scene file as given")
      .def_property_readonly(
          "sets", [](const PyScene& s) { return s.sets; },
          "The overrides applied, as the CLI's --set arguments (path=JSON)")
      .def_property_readonly(
          "warnings", [](const PyScene& s) { return s.scene->warnings; },
          "What the loader ignored (glTF features relray does not render), one line each")
      .def_property_readonly(
          "resolution",
          [](const PyScene& s) { return py::make_tuple(s.scene->camera.width, s.scene->camera.height); },
          "(width, height) in pixels")
      .def("info", &scene_info,
           "What `relray info` prints, as a dict of sections; the printed text is under 'text'")
      .def("__repr__", [](const PyScene& s) {
        return "<relray.Scene " + s.path + ", " + std::to_string(s.scene->camera.width) + "x" +
               std::to_string(s.scene->camera.height) + ">";
      });

  py::class_<PyImage>(m, "Image", "A rendered image (relray.render)")
      .def_readonly("width", &PyImage::width)
      .def_readonly("height", &PyImage::height)
      .def_readonly("rgb", &PyImage::rgb, "H x W x 3 float32, scene-linear, the EXR's R, G, B")
      .def_readonly("channels", &PyImage::channels, "Every channel of the EXR by name, H x W float32 each")
      .def_readonly("metadata", &PyImage::metadata, "The EXR's relray attributes by name")
      .def_readonly("stats", &PyImage::stats, "Timing, ray counts and the noise estimate of the render")
      .def_readonly("spectral", &PyImage::spectral,
                    "The spectral image when the scene asks for one (output.spectral_exr), else None")
      .def_readonly("partial", &PyImage::partial, "Whether the render stopped before every sample")
      .def("__repr__", [](const PyImage& i) {
        return "<relray.Image " + std::to_string(i.width) + "x" + std::to_string(i.height) + ">";
      });

  m.def("load_scene", &load_scene, py::arg("path"), py::arg("set") = py::none(),
        "Load a relray-scene/1 file; `set` maps the CLI's --set paths to values");
  m.def("render", &render_scene, py::arg("scene"), py::arg("spp") = py::none(), py::arg("seed") = py::none(),
        py::arg("threads") = py::none(), py::arg("reproducible") = false,
        "Render the scene's camera view; equal bit for bit to `relray render` with the same settings");
  m.def("trace", &trace, py::arg("scene"), py::arg("rays"), py::arg("wavelengths") = py::none(),
        py::arg("threads") = py::none(), "Answer observer-frame rays exactly, as `relray trace`");
  m.def("worldline", &worldline, py::arg("profile"), py::arg("tolerance") = py::none(),
        "Generate a camera worldline from a relray-worldline-profile/1 file or dict, as `relray worldline`");
}
