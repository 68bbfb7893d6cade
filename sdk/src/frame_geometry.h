// Internal: the geometry of one frame (paper eq. 8, 12, 13, 14), shared by EvaluateJob and
// SynthesizeJob. Everything writes into the caller's workspace; nothing allocates.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "avatar_data.h"
#include "facet/evaluate.hpp"
#include "facet/span.hpp"
#include "facet/status.hpp"

namespace facet {

// The inputs both jobs share. Returns kOk or the failed check (and *error = a static message).
Status validate_frame_inputs(const Avatar* avatar, Span<const float> shape, Span<const float> texture,
                             const Pose& pose, const Camera& camera, Span<std::byte> workspace,
                             const char** error);

// Geometry of a frame, pointers into the workspace.
struct FrameGeometry {
  const float* model = nullptr;         // 3L model space
  const float* camera = nullptr;        // 3L camera space
  const float* screen = nullptr;        // 2L pixels
  const uint8_t* front = nullptr;       // M: front-facing and in front of the camera
  const float* triangle_depth = nullptr;  // M: mean camera z of the triangle's vertices
  const float* texture_weights = nullptr; // N: clamped, renormalized
  const float* rigid_camera = nullptr;  // 3R
  const float* rigid_screen = nullptr;  // 2R
  ViewBlend blend;
  bool mirrored = false;                // drawn as the mirror image (blend.mirrored)
};

// Rotation matrix of a pose, row-major: Ry(yaw) * Rx(pitch) * Rz(roll).
void pose_rotation(const Pose& pose, double out[9]);

// True if every intrinsic and extrinsic value of the camera is finite.
bool camera_finite(const Camera& c);

// Computes the frame geometry into the workspace (inputs already validated).
// With mirror_far_side, a camera more than mirror_beyond_rad past the head's plane of symmetry
// (on the side away from view 1) sees the mirrored head (model_to_camera in evaluate.hpp).
FrameGeometry compute_frame_geometry(const Avatar::Data& d, const float* shape, const float* texture,
                                     const Pose& pose, const Camera& camera, Span<std::byte> workspace,
                                     bool with_rigid, bool mirror_far_side, float mirror_beyond_rad);

// The check both jobs make of their mirroring inputs: kOk, or kInvalidArgument with *error.
Status validate_mirroring(bool mirror_far_side, float mirror_beyond_rad, const char** error);

// Texture weights: clamp >= 0, renormalize to sum 1; all <= 0 -> one-hot reference prototype.
void normalize_texture_weights(const float* in, uint32_t n, uint32_t reference, float* out);

// Near plane (metres): vertices closer than this to the camera plane count as behind it.
constexpr float kNearPlaneM = 1e-4f;

// Whether the triangle of camera-space corners a, b, c (xyz each) faces the camera: all three in
// front of the near plane and the glTF counter-clockwise normal pointing towards the camera
// centre (the origin). Faces, rigid part and (at load) the rigid part against the capture cameras.
// `mirrored`: the corners went through a reflection (a model-to-camera map of determinant -1),
// which turns every normal the corners give round, so the test takes the other sign.
template <class T>
inline bool faces_camera(const T* a, const T* b, const T* c, bool mirrored = false) {
  const T near = static_cast<T>(kNearPlaneM);
  if (!(a[2] > near && b[2] > near && c[2] > near)) return false;
  const T e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const T e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const T n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
  const T s = n[0] * a[0] + n[1] * a[1] + n[2] * a[2];
  return mirrored ? s > T(0) : s < T(0);
}

// Calls fn(y, x_begin, x_end_inclusive) for each row of pixels whose centres lie in the triangle,
// clipped to [0, W) x [0, H). Left edges inclusive, right edges exclusive, so triangles sharing
// an edge do not both draw its pixels.
template <class Fn>
__attribute__((always_inline)) inline void scan_triangle(const float* p0, const float* p1, const float* p2, int W, int H, Fn&& fn) {
  const float area = (p1[0] - p0[0]) * (p2[1] - p0[1]) - (p1[1] - p0[1]) * (p2[0] - p0[0]);
  if (!(std::fabs(area) > 1e-8f)) return;
  const float sgn = area > 0 ? 1.0f : -1.0f;
  const float ymin = std::min({p0[1], p1[1], p2[1]}), ymax = std::max({p0[1], p1[1], p2[1]});
  const int ya = std::max(0, static_cast<int>(std::ceil(std::max(ymin, -1.0f) - 0.5f)));
  const int yb = std::min(H - 1, static_cast<int>(std::floor(std::min(ymax, static_cast<float>(H) + 1.0f) - 0.5f)));
  // Per edge a -> b, interior: sgn ((bx - ax) (yc - ay) - (by - ay) (x - ax)) >= 0, i.e. x on one
  // side of ax + (yc - ay) (bx - ax) / (by - ay): a right bound where sgn (by - ay) > 0, a left one
  // where < 0; a horizontal edge bounds rows (sgn (bx - ax) (yc - ay) >= 0).
  const float* e[3][2] = {{p0, p1}, {p1, p2}, {p2, p0}};
  float slope[3], ax[3], ay[3], flat[3];
  int kind[3];   // 1: right bound, -1: left bound, 0: horizontal
  for (int i = 0; i < 3; ++i) {
    const float* a = e[i][0];
    const float* b = e[i][1];
    const float B = sgn * (b[1] - a[1]);
    kind[i] = B > 0 ? 1 : B < 0 ? -1 : 0;
    ax[i] = a[0], ay[i] = a[1];
    slope[i] = kind[i] ? (b[0] - a[0]) / (b[1] - a[1]) : 0.0f;
    flat[i] = sgn * (b[0] - a[0]);
  }
  for (int y = ya; y <= yb; ++y) {
    const float yc = static_cast<float>(y) + 0.5f;
    float xl = -1.0f, xr = static_cast<float>(W) + 1.0f;
    bool empty = false;
    for (int i = 0; i < 3; ++i) {
      const float x = ax[i] + (yc - ay[i]) * slope[i];
      if (kind[i] > 0) xr = std::min(xr, x);
      else if (kind[i] < 0) xl = std::max(xl, x);
      else if (flat[i] * (yc - ay[i]) < 0) empty = true;
    }
    if (empty || !(xl < xr)) continue;
    const int xa = std::max(0, static_cast<int>(std::ceil(xl - 0.5f)));
    const int xb = std::min(W - 1, static_cast<int>(std::ceil(xr - 0.5f)) - 1);
    if (xa <= xb) fn(y, xa, xb);
  }
}

// Affine map screen (x, y) -> source (u, v) of a triangle: u = a[0] x + a[1] y + a[2],
// v = a[3] x + a[4] y + a[5]. False for a degenerate target triangle.
inline bool affine_from(const float* s0, const float* s1, const float* s2, const float* t0, const float* t1,
                 const float* t2, float a[6]) {
  const float x10 = s1[0] - s0[0], y10 = s1[1] - s0[1], x20 = s2[0] - s0[0], y20 = s2[1] - s0[1];
  const float det = x10 * y20 - x20 * y10;
  if (!(std::fabs(det) > 1e-10f)) return false;
  const float inv = 1.0f / det;
  for (int c = 0; c < 2; ++c) {
    const float d1 = t1[c] - t0[c], d2 = t2[c] - t0[c];
    const float ax = (d1 * y20 - d2 * y10) * inv;
    const float ay = (d2 * x10 - d1 * x20) * inv;
    a[3 * c] = ax;
    a[3 * c + 1] = ay;
    a[3 * c + 2] = t0[c] - ax * s0[0] - ay * s0[1];
  }
  return true;
}

}  // namespace facet
