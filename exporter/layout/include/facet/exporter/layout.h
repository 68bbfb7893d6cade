// facet/exporter/layout.h — step 5: the per-view shape-normalized texture layout (DESIGN.md,
// "Shape-normalized prototypes") and the piecewise-affine warp that fills it.
//
// The mean shape projected into a view gives that view's 2-D mesh (paper section 2: the 2-D
// elements S^1, S^2 "obtained by projecting the 3-D model to each view after the obstruction
// estimate based on the vertices depth variations"). The layout is a fixed-size crop around it;
// every prototype of the view is warped from its own 2-D mesh onto the layout mesh, so the runtime
// blends all prototypes in one layout (equivalent to eq. 15 up to resampling, since piecewise
// affine warps compose).
//
//   std::vector<std::array<uint32_t, 3>> vis = visible_triangles(cam, mean_vertices, mesh.triangles);
//   LayoutGeometry lay = make_layout(projected_mean_px, vis, {256, 192});
//   cv::Mat proto = warp_to_layout(lay, frame_bgr, frame_mesh_px);   // layout-sized BGR
//
// Coordinates: capture pixels in the asset convention; layout pixel (u, v) corresponds to capture
// pixel origin + scale * (u, v) (asset.h ViewLayout). Thread safety: make_layout is pure; a
// LayoutGeometry is immutable after construction and warp_to_layout may run on it concurrently.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "facet/exporter/camera_model.h"

namespace facet::exporter {

// Triangles of `triangles` (vertex indices, CCW on screen in the frontal view) that camera `cam`
// sees: not back-facing (CCW on its screen too), not degenerate (area > 0.25 px^2) and not hidden
// behind a nearer triangle at their centroid (depth test, paper section 2 "obstruction estimate").
// `vertices` in model space.
std::vector<std::array<uint32_t, 3>> visible_triangles(
    const ModelCamera& cam, const std::vector<cv::Vec3d>& vertices,
    const std::vector<std::array<uint32_t, 3>>& triangles);

struct LayoutGeometry {
  cv::Size size;                                // layout image size
  cv::Point2d origin_px;                        // capture pixel of layout (0, 0)
  double scale = 1.0;                           // capture pixels per layout pixel
  std::vector<cv::Point2d> vertices_px;         // layout pixels, one per mesh vertex
  std::vector<std::array<uint32_t, 3>> triangles;
  cv::Mat triangle_id;                          // CV_32S, per layout pixel: triangle or -1
  cv::Mat barycentric;                          // CV_64FC3, per layout pixel (may extrapolate)
  cv::Mat coverage;                             // CV_8U, 255 inside a triangle, 0 outside
  cv::Mat mask;                                 // CV_8U, feathered coverage (asset mask)
};

// Builds the layout around `mesh_px` (capture pixels): the bounding box of the vertices padded by
// `padding` of its size, scaled uniformly to fit `size`. Pixels within `extrapolate_px` layout
// pixels outside the mesh take the nearest triangle's affine map (so the feathered edge samples
// real texture). The mask ramps from 0 at the mesh boundary to 255 at `feather_px` inside.
LayoutGeometry make_layout(const std::vector<cv::Point2d>& mesh_px,
                           const std::vector<std::array<uint32_t, 3>>& triangles, cv::Size size,
                           double padding = 0.08, int extrapolate_px = 6, double feather_px = 5.0);

// Piecewise-affine warp of `image` (8-bit, any channel count) from the mesh `source_px` (capture
// pixels of that image, same vertex order as the layout) onto the layout. Pixels without a
// triangle are 0. Contract: source_px.size() == layout.vertices_px.size().
cv::Mat warp_to_layout(const LayoutGeometry& layout, const cv::Mat& image,
                       const std::vector<cv::Point2d>& source_px);

// Same, into a layout reduced by an integer `step` (every step-th pixel, for fast texture fits).
cv::Mat warp_to_layout_subsampled(const LayoutGeometry& layout, const cv::Mat& image,
                                  const std::vector<cv::Point2d>& source_px, int step);

// How alike two images look through one triangle seen in both: every pixel of `image_a` whose
// centre lies in triangle (a[0], a[1], a[2]) (capture pixels) against `image_b` sampled
// bilinearly at the same barycentric point of (b[0], b[1], b[2]); adds the squared differences of
// all channels to *squared_error and their number to *samples (points that fall outside
// `image_b` are left out). 8-bit, 3 channels.
void add_two_view_triangle_error(const cv::Mat& image_a, const std::array<cv::Point2d, 3>& a, const cv::Mat& image_b,
                                 const std::array<cv::Point2d, 3>& b, double* squared_error, double* samples);

}  // namespace facet::exporter
