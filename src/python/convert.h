// Engine values as Python objects for the `relray` module (docs/python.md): images as
// numpy arrays, EXR attributes as a dict, `relray info` as a dict.
#pragma once

#include "relray/render/image.h"
#include "relray/render/render_frame.h"
#include "relray/render/render_plan.h"
#include "relray/scene/scene.h"

#include <pybind11/pybind11.h>

#include <string>

namespace relray::python {

// An H x W float32 array copied from a planar channel (rows from the top, as in the EXR).
pybind11::object channel_array(const render::Channel& c, int width, int height);
// H x W x 3 float32 from the channels named R, G and B; None when there are none.
pybind11::object rgb_array(const render::Image& image);
// Every attribute by name: strings, ints, floats, lists of floats, V3d as a 3-tuple and
// M44d as a 4 x 4 list of rows; the types io/exr.cpp writes them with.
pybind11::dict attributes_dict(const render::Image& image);
pybind11::dict stats_dict(const render::RenderStats& stats);
// What `relray info` prints, in sections, with the printed text under "text".
pybind11::dict info_dict(const scene::Scene& scene, const render::RenderPlan& plan, const std::string& text);

} // namespace relray::python
