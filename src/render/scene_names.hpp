#pragma once
// The ray caster speaks the scene's vocabulary (src/scene: configuration, camera, transfer function, brick
// grid), which lives below render so that plan can use it without a device. These declarations let the
// render module name those types unqualified.
#include "scene/bricks.hpp"
#include "scene/camera.hpp"
#include "scene/config.hpp"
#include "scene/downsample.hpp"
#include "scene/transfer_function.hpp"

namespace volperf::render {

using scene::BrickGrid;
using scene::build_brick_grid;
using scene::brick_visibility;
using scene::Camera;
using scene::kernel_table_size;
using scene::make_camera;
using scene::Mode;
using scene::Ray;
using scene::RenderConfig;
using scene::Sampling;
using scene::validate;
using scene::Vec3;
using scene::visibility_key;

}  // namespace volperf::render
