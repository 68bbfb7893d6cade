// facet/eval/layout_render.h — an independent reference renderer for facet-eval's stage analysis:
// a layout image (a view's shape-normalized texture) warped piecewise-affinely onto a target 2-D
// mesh and composited over a background with the view's mask as alpha (paper eq. 15 with one
// texture). It is deliberately simple (triangles far to near, bilinear sampling) so that its
// results tell the stages apart: the true frame's own texture through the fitted mesh (the ceiling
// of any texture model with this geometry), the fitted prototype blend through it (the texture
// space), and the SDK's synthesis of the same parameters (its compositing, occlusion, rigid part).
//
//   cv::Mat out = truth.clone();
//   render_layout(layout_rgb, layout_mask, layout_vertices, triangles, screen_px, depth_m, 1.0, &out);
//
// Coordinates follow the asset pixel convention (pixel centres at i + 0.5). Thread safety: pure.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace facet::eval {

// Draws into `canvas` (8-bit RGB): for every triangle (indices into the vertex arrays), far to near
// by mean depth, each pixel whose centre lies inside the target triangle takes
// canvas = (1 - a) canvas + a colour, colour and a = weight * mask / 255 sampled bilinearly at the
// corresponding layout point. `layout_px` and `target_px` hold 2 floats per vertex, `depth` one.
void render_layout(const cv::Mat& layout_rgb, const cv::Mat& layout_mask, const float* layout_px,
                   const std::vector<std::array<uint32_t, 3>>& triangles, const float* target_px,
                   const float* depth, double weight, cv::Mat* canvas, cv::Mat* coverage = nullptr);
// `coverage` (optional, 8-bit, canvas-sized): set to 255 where a triangle was drawn.

// sum_i t_i P_i of 8-bit RGB layout images, as 8-bit RGB (weights used as given).
cv::Mat blend_layouts(const std::vector<cv::Mat>& prototypes, const float* weights);

}  // namespace facet::eval
