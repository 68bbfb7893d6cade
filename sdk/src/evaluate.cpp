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
void occlusion_test(const Avatar::Data& d, const FrameGeometry& g, uint8_t* visible) {
  const uint32_t M = d.triangle_count;
  for (uint32_t t = 0; t < M; ++t) {
    visible[t] = g.front[t];
    if (!g.front[t]) continue;
    const uint32_t* tri = d.triangles + 3 * t;
    const float px = (g.screen[2 * tri[0]] + g.screen[2 * tri[1]] + g.screen[2 * tri[2]]) * (1.0f / 3.0f);
    const float py = (g.screen[2 * tri[0] + 1] + g.screen[2 * tri[1] + 1] + g.screen[2 * tri[2] + 1]) * (1.0f / 3.0f);
    // 1/z at the centroid of t (perspective-correct).
    float wz = 0;
    {
      // The screen centroid has barycentric (1/3, 1/3, 1/3) in t, so 1/z is their mean.
      wz = (1.0f / g.camera[3 * tri[0] + 2] + 1.0f / g.camera[3 * tri[1] + 2] + 1.0f / g.camera[3 * tri[2] + 2]) *
           (1.0f / 3.0f);
    }
    for (uint32_t u = 0; u < M; ++u) {
      if (u == t || !g.front[u]) continue;
      const uint32_t* o = d.triangles + 3 * u;
      const float ax = g.screen[2 * o[0]], ay = g.screen[2 * o[0] + 1];
      const float bx = g.screen[2 * o[1]], by = g.screen[2 * o[1] + 1];
      const float cx = g.screen[2 * o[2]], cy = g.screen[2 * o[2] + 1];
      if (px < std::min({ax, bx, cx}) || px > std::max({ax, bx, cx}) || py < std::min({ay, by, cy}) ||
          py > std::max({ay, by, cy}))
        continue;
      const float area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
      if (std::fabs(area) < 1e-12f) continue;
      const float w0 = ((bx - px) * (cy - py) - (by - py) * (cx - px)) / area;
      const float w1 = ((cx - px) * (ay - py) - (cy - py) * (ax - px)) / area;
      const float w2 = 1.0f - w0 - w1;
      constexpr float kEps = 1e-4f;
      if (w0 < kEps || w1 < kEps || w2 < kEps) continue;
      const float wu = w0 / g.camera[3 * o[0] + 2] + w1 / g.camera[3 * o[1] + 2] + w2 / g.camera[3 * o[2] + 2];
      if (wu > wz * (1.0f + 1e-5f)) {  // larger 1/z = nearer
        visible[t] = 0;
        break;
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
  if (!triangle_visible.empty()) occlusion_test(d, g, triangle_visible.data);
  if (view_blend) *view_blend = g.blend;
  error = "";
  return Status::kOk;
}

}  // namespace facet
