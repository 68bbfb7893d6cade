// facet/evaluate.hpp — one frame's geometry: parameters + pose + camera -> vertices, glTF morph
// weights, texture weights, view blend and the projected 2-D mesh with visibility.
//
// Paper eq. 8 (V = mean + sum s_k u_k), eq. 12 (rotate by the pose, place in the camera), eq. 13
// (pinhole projection) and eq. 14 (the view blend rho). A plain job struct in the style of
// ozz-animation: fill the inputs and the output spans you want, Validate() checks every size,
// Run() validates and computes. Neither allocates, locks or does I/O.
//
//   facet::EvaluateJob job;
//   job.avatar = &avatar;
//   job.shape = facet::Span<const float>(params.data(), avatar.shape_mode_count());
//   job.texture = facet::Span<const float>(params.data() + avatar.shape_mode_count(),
//                                          avatar.prototype_count());
//   job.pose = {0.3f, 0.0f, 0.0f};
//   job.camera = avatar.capture_camera(0);
//   job.workspace = workspace.bytes();
//   std::vector<float> uv(2 * avatar.vertex_count());
//   std::vector<uint8_t> visible(avatar.triangle_count());
//   job.screen_vertices = uv; job.triangle_visible = visible;
//   if (job.Run() != facet::Status::kOk) std::fprintf(stderr, "%s\n", job.error);
//
// Thread safety: a job object belongs to one thread; many jobs may share one Avatar.
#pragma once

#include <cstddef>
#include <cstdint>

#include "facet/avatar.hpp"
#include "facet/span.hpp"
#include "facet/status.hpp"

namespace facet {

// How the two capture views mix for a viewing direction (paper eq. 14): I = rho[0] I_view0 +
// rho[1] I_view1, rho[0] + rho[1] = 1. effective_yaw_rad is the yaw of the direction from the head
// origin to the camera centre in the unposed head frame (atan2(x, z); 0 = straight in front), and
// capture_yaw_rad that of the two capture cameras; rho[1] = clamp((effective - capture[0]) /
// (capture[1] - capture[0]), 0, 1), so views between the capture cameras interpolate and views
// beyond them use the nearer view alone.
//
// background_view is the view whose background frame a synthesized frame draws behind the head:
// the capture view nearer the camera's own direction in the head frame, without the head pose. A
// background frame is a picture taken by one capture camera, so it belongs to the camera, not to
// the head: a fixed camera keeps its background while the head turns (rho follows the head).
struct ViewBlend {
  float rho[2] = {1.0f, 0.0f};
  float effective_yaw_rad = 0.0f;
  float capture_yaw_rad[2] = {0.0f, 0.0f};
  uint32_t background_view = 0;
  // 1 when the frame is drawn as the mirror image of the captured side (mirror_far_side and a
  // camera far enough on the far side of Avatar::mirror_plane), else 0; rho and effective_yaw_rad are then
  // those of the mirrored viewing direction, on the captured side. (A uint32_t, like
  // background_view, so that the struct has no padding bytes.)
  uint32_t mirrored = 0;
};

// Default of EvaluateJob::mirror_beyond_rad (about 37 degrees). On the synthetic subject
// (docs/sdk.md, "The far side of the head") the head as captured scored better at 15 and 30
// degrees past the plane of symmetry and the mirrored head at 45 and 60 (mouth PSNR).
constexpr float kMirrorBeyondRad = 0.65f;

struct EvaluateJob {
  // ---- inputs ----
  const Avatar* avatar = nullptr;
  Span<const float> shape;        // K shape coefficients (standard deviations), finite
  Span<const float> texture;      // N texture weights, finite (clamped >= 0, renormalized)
  Pose pose;                      // radians, finite
  Camera camera;                  // the target camera (finite, fx, fy > 0; width/height > 0)
  Span<std::byte> workspace;      // >= avatar->workspace_bytes(), 64-byte aligned
  // The capture views see one side of the head's plane of symmetry (Avatar::mirror_plane); a
  // camera on the other side sees what was never captured. true: a frame whose camera lies more
  // than mirror_beyond_rad past the plane (in the unposed head frame, the camera centre's distance
  // from the plane over its distance from the head origin exceeds sin(mirror_beyond_rad)) is the
  // mirror image of the captured side, the head reflected about the plane before the pose
  // (model_to_camera), so the far cheek shows the near cheek's texture (and its shading). false
  // (the default): the head as captured. mirror_beyond_rad must lie in [0, pi/2) when
  // mirror_far_side is set.
  bool mirror_far_side = false;
  float mirror_beyond_rad = kMirrorBeyondRad;

  // ---- outputs: every span is optional (empty = not written); a non-empty span must have
  // exactly the stated size (kBufferSize otherwise) ----
  Span<float> model_vertices;     // 3L: V = mean + sum_k s_k sqrt(lambda_k) u_k, model space, m
  Span<float> camera_vertices;    // 3L: R_cam * (P(pose) * V) + t_cam, camera space, metres
  Span<float> screen_vertices;    // 2L: pixels of the target camera (eq. 13)
  Span<float> morph_weights;      // K: the glTF morph weights of the mesh (= shape; see avatar.hpp)
  Span<float> texture_weights;    // N: T clamped >= 0 and renormalized to sum 1 (both views alike)
  // Per 3-D triangle (M = avatar->triangle_count()): 1 if it appears in the target image, 0 if it
  // is back-facing (glTF counter-clockwise front faces), behind the camera, or occluded: its
  // centroid lies inside a nearer front-facing triangle's projection.
  Span<uint8_t> triangle_visible;
  Span<float> rigid_screen_vertices;   // 2 per rigid vertex, pixels
  ViewBlend* view_blend = nullptr;     // optional

  // First failed check or runtime problem, a static string ("" when ok). Never freed.
  const char* error = "";

  // Checks inputs and output sizes. No allocation.
  Status Validate();
  // Validate(), then computes all requested outputs. No allocation. <= 10 us for the demo asset.
  Status Run();
};

// Eq. 14 for a camera and pose alone (no parameters needed). No allocation, thread-safe.
ViewBlend compute_view_blend(const Avatar& avatar, const Camera& camera, const Pose& pose,
                             bool mirror_far_side = false, float mirror_beyond_rad = kMirrorBeyondRad);

// The model -> camera map a job uses for a frame, Xc = R X + t: R = R_cam P(pose), t = t_cam; for a
// mirrored frame (mirror_far_side and a camera past mirror_beyond_rad) R = R_cam P(pose) S and t = R_cam
// P(pose) m + t_cam, where X -> S X + m is the reflection about Avatar::mirror_plane (det R = -1:
// an engine drawing the mesh with it flips its front-face winding). Returns whether mirrored.
// R, t may be null. A mirror_beyond_rad outside [0, pi/2) mirrors nothing here (the jobs refuse
// it). No allocation, thread-safe.
bool model_to_camera(const Avatar& avatar, const Camera& camera, const Pose& pose, bool mirror_far_side,
                     double R[9], double t[3], float mirror_beyond_rad = kMirrorBeyondRad);

}  // namespace facet
