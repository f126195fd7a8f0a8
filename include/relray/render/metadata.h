// The metadata every output carries (docs/outputs.md): enough to reproduce the image
// and to compare it with another renderer pixel for pixel.
#pragma once

#include "relray/camera/camera.h"
#include "relray/render/image.h"
#include "relray/render/render_plan.h"
#include "relray/render/renderer.h"
#include "relray/scene/scene.h"

#include <vector>

namespace relray::render {

std::vector<Attribute> make_metadata(const scene::Scene& scene, const RenderPlan& plan,
                                     const RenderStats& stats, const RenderSettings& settings,
                                     const camera::Camera& camera);

} // namespace relray::render
