// Internal: the geometry of one frame (paper eq. 8, 12, 13, 14), shared by EvaluateJob and
// SynthesizeJob. Everything writes into the caller's workspace; nothing allocates.
#pragma once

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
};

// Rotation matrix of a pose, row-major: Ry(yaw) * Rx(pitch) * Rz(roll).
void pose_rotation(const Pose& pose, double out[9]);

// Computes the frame geometry into the workspace (inputs already validated).
FrameGeometry compute_frame_geometry(const Avatar::Data& d, const float* shape, const float* texture,
                                     const Pose& pose, const Camera& camera, Span<std::byte> workspace,
                                     bool with_rigid);

// Texture weights: clamp >= 0, renormalize to sum 1; all <= 0 -> one-hot reference prototype.
void normalize_texture_weights(const float* in, uint32_t n, uint32_t reference, float* out);

// Near plane (metres): vertices closer than this to the camera plane count as behind it.
constexpr float kNearPlaneM = 1e-4f;

// Whether the triangle of camera-space corners a, b, c (xyz each) faces the camera: all three in
// front of the near plane and the glTF counter-clockwise normal pointing towards the camera
// centre (the origin). Faces, rigid part and (at load) the rigid part against the capture cameras.
template <class T>
inline bool faces_camera(const T* a, const T* b, const T* c) {
  const T near = static_cast<T>(kNearPlaneM);
  if (!(a[2] > near && b[2] > near && c[2] > near)) return false;
  const T e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const T e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const T n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
  return n[0] * a[0] + n[1] * a[1] + n[2] * a[2] < T(0);
}

}  // namespace facet
