// EvaluateJob: frame geometry plus per-triangle visibility (paper eq. 12-13: back-facing and
// depth-occluded triangles are removed from the 2-D mesh).
#include "facet/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "avatar_data.h"
#include "frame_geometry.h"

namespace facet {
namespace {

Status check_output(Span<float> s, size_t n, const char* msg, const char** error) {
  if (!s.empty() && (s.size != n || !s.data)) {
    *error = msg;
    return Status::kBufferSize;
  }
  return Status::kOk;
}

// Occlusion by depth: a front-facing triangle is hidden when its screen centroid lies inside a
// nearer front-facing triangle (depth interpolated as 1/z, which is affine in screen space).
// The centroids are binned into a uniform screen grid (counting sort, in the workspace), so each
// occluder is tested only against the centroids in the grid cells its bounding box overlaps:
// O(M) for a mesh, instead of all M^2 pairs. The predicate per pair is the same as the pairwise
// test, so the result does not depend on the grid.
void occlusion_test(const Avatar::Data& d, const FrameGeometry& g, Span<std::byte> ws, const WorkspaceLayout& wl,
                    uint8_t* visible) {
  const uint32_t M = d.triangle_count;
  float* cen = carve<float>(ws, wl.occlusion_centroids);   // 3 per triangle: x, y, 1/z
  uint32_t* cell_of = carve<uint32_t>(ws, wl.occlusion_cell_of);
  uint32_t* start = carve<uint32_t>(ws, wl.occlusion_cell_start);
  uint32_t* sorted = carve<uint32_t>(ws, wl.occlusion_sorted);
  float* inv_z = carve<float>(ws, wl.occlusion_inv_z);   // per vertex: 1/z, affine in screen space
  for (uint32_t i = 0; i < d.vertex_count; ++i) inv_z[i] = 1.0f / g.camera[3 * i + 2];
  float xmin = 1e30f, xmax = -1e30f, ymin = 1e30f, ymax = -1e30f;
  uint32_t front_count = 0;
  for (uint32_t t = 0; t < M; ++t) {
    visible[t] = g.front[t];
    if (!g.front[t]) continue;
    const uint32_t* tri = d.triangles + 3 * t;
    const float px = (g.screen[2 * tri[0]] + g.screen[2 * tri[1]] + g.screen[2 * tri[2]]) * (1.0f / 3.0f);
    const float py = (g.screen[2 * tri[0] + 1] + g.screen[2 * tri[1] + 1] + g.screen[2 * tri[2] + 1]) * (1.0f / 3.0f);
    // The screen centroid has barycentric (1/3, 1/3, 1/3) in t, so 1/z there is their mean.
    cen[3 * t] = px;
    cen[3 * t + 1] = py;
    cen[3 * t + 2] = (inv_z[tri[0]] + inv_z[tri[1]] + inv_z[tri[2]]) * (1.0f / 3.0f);
    xmin = std::min(xmin, px), xmax = std::max(xmax, px);
    ymin = std::min(ymin, py), ymax = std::max(ymax, py);
    ++front_count;
  }
  if (front_count < 2) return;
  // About two centroids per cell, at most kOcclusionGridSide^2 cells.
  const uint32_t side = std::clamp<uint32_t>(static_cast<uint32_t>(std::sqrt(front_count * 0.5f)), 1, kOcclusionGridSide);
  const float sx = static_cast<float>(side) / std::max(xmax - xmin, 1e-6f);
  const float sy = static_cast<float>(side) / std::max(ymax - ymin, 1e-6f);
  auto cell_x = [&](float x) {
    return static_cast<uint32_t>(std::clamp((x - xmin) * sx, 0.0f, static_cast<float>(side - 1)));
  };
  auto cell_y = [&](float y) {
    return static_cast<uint32_t>(std::clamp((y - ymin) * sy, 0.0f, static_cast<float>(side - 1)));
  };
  const uint32_t cells = side * side;
  std::fill(start, start + cells + 1, 0u);
  for (uint32_t t = 0; t < M; ++t) {
    if (!g.front[t]) continue;
    cell_of[t] = cell_y(cen[3 * t + 1]) * side + cell_x(cen[3 * t]);
    ++start[cell_of[t] + 1];
  }
  for (uint32_t c = 0; c < cells; ++c) start[c + 1] += start[c];
  // start[c] serves as the fill cursor of cell c, then is shifted back to the cell's beginning.
  for (uint32_t t = 0; t < M; ++t)
    if (g.front[t]) sorted[start[cell_of[t]]++] = t;
  for (uint32_t c = cells; c > 0; --c) start[c] = start[c - 1];
  start[0] = 0;

  for (uint32_t u = 0; u < M; ++u) {
    if (!g.front[u]) continue;
    const uint32_t* o = d.triangles + 3 * u;
    const float ax = g.screen[2 * o[0]], ay = g.screen[2 * o[0] + 1];
    const float bx = g.screen[2 * o[1]], by = g.screen[2 * o[1] + 1];
    const float cx = g.screen[2 * o[2]], cy = g.screen[2 * o[2] + 1];
    const float bx0 = std::min({ax, bx, cx}), bx1 = std::max({ax, bx, cx});
    const float by0 = std::min({ay, by, cy}), by1 = std::max({ay, by, cy});
    if (bx1 < xmin || bx0 > xmax || by1 < ymin || by0 > ymax) continue;
    const float area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
    if (std::fabs(area) < 1e-12f) continue;
    const float inv_area = 1.0f / area;
    const float iza = inv_z[o[0]], izb = inv_z[o[1]], izc = inv_z[o[2]];
    const uint32_t gx0 = cell_x(bx0), gx1 = cell_x(bx1), gy0 = cell_y(by0), gy1 = cell_y(by1);
    for (uint32_t gy = gy0; gy <= gy1; ++gy) {
      for (uint32_t k = start[gy * side + gx0]; k < start[gy * side + gx1 + 1]; ++k) {
        const uint32_t t = sorted[k];
        if (t == u || !visible[t]) continue;
        const float px = cen[3 * t], py = cen[3 * t + 1];
        if (px < bx0 || px > bx1 || py < by0 || py > by1) continue;
        const float w0 = ((bx - px) * (cy - py) - (by - py) * (cx - px)) * inv_area;
        const float w1 = ((cx - px) * (ay - py) - (cy - py) * (ax - px)) * inv_area;
        const float w2 = 1.0f - w0 - w1;
        constexpr float kEps = 1e-4f;
        if (w0 < kEps || w1 < kEps || w2 < kEps) continue;
        const float wu = w0 * iza + w1 * izb + w2 * izc;
        if (wu > cen[3 * t + 2] * (1.0f + 1e-5f)) visible[t] = 0;  // larger 1/z = nearer
      }
    }
  }
}

}  // namespace

Status EvaluateJob::Validate() {
  Status s = validate_frame_inputs(avatar, shape, texture, pose, camera, workspace, &error);
  if (s != Status::kOk) return s;
  const Avatar::Data& d = *avatar->data();
  const size_t L = d.vertex_count;
  if ((s = check_output(model_vertices, 3 * L, "model_vertices: size != 3 * vertex_count()", &error)) != Status::kOk) return s;
  if ((s = check_output(camera_vertices, 3 * L, "camera_vertices: size != 3 * vertex_count()", &error)) != Status::kOk) return s;
  if ((s = check_output(screen_vertices, 2 * L, "screen_vertices: size != 2 * vertex_count()", &error)) != Status::kOk) return s;
  if ((s = check_output(morph_weights, d.mode_count, "morph_weights: size != shape_mode_count()", &error)) != Status::kOk) return s;
  if ((s = check_output(texture_weights, d.prototype_count, "texture_weights: size != prototype_count()", &error)) != Status::kOk) return s;
  if ((s = check_output(rigid_screen_vertices, 2 * size_t{d.rigid_vertex_count},
                        "rigid_screen_vertices: size != 2 * rigid_vertex_count()", &error)) != Status::kOk)
    return s;
  if (!triangle_visible.empty() && (triangle_visible.size != d.triangle_count || !triangle_visible.data)) {
    error = "triangle_visible: size != triangle_count()";
    return Status::kBufferSize;
  }
  return Status::kOk;
}

Status EvaluateJob::Run() {
  const Status s = Validate();
  if (s != Status::kOk) return s;
  const Avatar::Data& d = *avatar->data();
  const FrameGeometry g = compute_frame_geometry(d, shape.data, texture.data, pose, camera, workspace,
                                                 !rigid_screen_vertices.empty());
  const size_t L = d.vertex_count;
  if (!model_vertices.empty()) std::memcpy(model_vertices.data, g.model, 3 * L * sizeof(float));
  if (!camera_vertices.empty()) std::memcpy(camera_vertices.data, g.camera, 3 * L * sizeof(float));
  if (!screen_vertices.empty()) std::memcpy(screen_vertices.data, g.screen, 2 * L * sizeof(float));
  // The glTF morph targets are the modes scaled by sqrt(eigenvalue): weight k = s_k.
  if (!morph_weights.empty()) std::memcpy(morph_weights.data, shape.data, d.mode_count * sizeof(float));
  if (!texture_weights.empty()) std::memcpy(texture_weights.data, g.texture_weights, d.prototype_count * sizeof(float));
  if (!rigid_screen_vertices.empty())
    std::memcpy(rigid_screen_vertices.data, g.rigid_screen, 2 * size_t{d.rigid_vertex_count} * sizeof(float));
  if (!triangle_visible.empty()) occlusion_test(d, g, workspace, workspace_layout(d), triangle_visible.data);
  if (view_blend) *view_blend = g.blend;
  error = "";
  return Status::kOk;
}

}  // namespace facet
