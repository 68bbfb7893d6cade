// Frame geometry: paper eq. 8 (shape from S), eq. 12 (pose and camera), eq. 13 (projection),
// eq. 14 (view blend from the effective viewing yaw).
#include "frame_geometry.h"

#include <algorithm>
#include <cmath>

namespace facet {
namespace {

bool all_finite(Span<const float> s) {
  for (float v : s)
    if (!std::isfinite(v)) return false;
  return true;
}

// Camera centre in model space rotated back into the unposed head frame: P^T * (-R^T t).
void head_frame_camera_centre(const Camera& c, const double P[9], double out[3]) {
  double cc[3];
  for (int i = 0; i < 3; ++i) cc[i] = -(c.R[i] * c.t[0] + c.R[3 + i] * c.t[1] + c.R[6 + i] * c.t[2]);
  for (int i = 0; i < 3; ++i) out[i] = P[i] * cc[0] + P[3 + i] * cc[1] + P[6 + i] * cc[2];
}

// rho[1] = clamp((effective - capture0) / (capture1 - capture0), 0, 1) from the camera centre c
// expressed in the unposed head frame.
ViewBlend blend_from_centre(const Avatar::Data& d, const double c[3]) {
  ViewBlend b;
  b.effective_yaw_rad = static_cast<float>(std::atan2(c[0], c[2]));
  b.capture_yaw_rad[0] = d.views[0].capture_yaw_rad;
  b.capture_yaw_rad[1] = d.views[1].capture_yaw_rad;
  const float span = b.capture_yaw_rad[1] - b.capture_yaw_rad[0];
  float r1 = std::fabs(span) > 1e-6f ? (b.effective_yaw_rad - b.capture_yaw_rad[0]) / span : 0.0f;
  r1 = std::clamp(r1, 0.0f, 1.0f);
  b.rho[0] = 1.0f - r1;
  b.rho[1] = r1;
  return b;
}

// The view nearer the camera's direction without the head pose (ViewBlend::background_view).
uint32_t background_view_of(const Avatar::Data& d, const Camera& camera) {
  const double identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  double c[3];
  head_frame_camera_centre(camera, identity, c);
  const ViewBlend b = blend_from_centre(d, c);
  return b.rho[1] > b.rho[0] ? 1u : 0u;
}

}  // namespace

bool camera_finite(const Camera& c) {
  if (!std::isfinite(c.fx_px) || !std::isfinite(c.fy_px) || !std::isfinite(c.cx_px) || !std::isfinite(c.cy_px))
    return false;
  for (double v : c.R)
    if (!std::isfinite(v)) return false;
  for (double v : c.t)
    if (!std::isfinite(v)) return false;
  return true;
}

void pose_rotation(const Pose& pose, double out[9]) {
  const double cy = std::cos(pose.yaw_rad), sy = std::sin(pose.yaw_rad);
  const double cp = std::cos(pose.pitch_rad), sp = std::sin(pose.pitch_rad);
  const double cr = std::cos(pose.roll_rad), sr = std::sin(pose.roll_rad);
  const double ry[9] = {cy, 0, sy, 0, 1, 0, -sy, 0, cy};
  const double rx[9] = {1, 0, 0, 0, cp, -sp, 0, sp, cp};
  const double rz[9] = {cr, -sr, 0, sr, cr, 0, 0, 0, 1};
  double t[9];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) t[3 * i + j] = rx[3 * i] * rz[j] + rx[3 * i + 1] * rz[3 + j] + rx[3 * i + 2] * rz[6 + j];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out[3 * i + j] = ry[3 * i] * t[j] + ry[3 * i + 1] * t[3 + j] + ry[3 * i + 2] * t[6 + j];
}

void normalize_texture_weights(const float* in, uint32_t n, uint32_t reference, float* out) {
  double sum = 0;
  for (uint32_t i = 0; i < n; ++i) {
    out[i] = in[i] > 0.0f ? in[i] : 0.0f;
    sum += out[i];
  }
  if (!(sum > 0)) {
    for (uint32_t i = 0; i < n; ++i) out[i] = i == reference ? 1.0f : 0.0f;
    return;
  }
  const float inv = static_cast<float>(1.0 / sum);
  for (uint32_t i = 0; i < n; ++i) out[i] *= inv;
}

Status validate_frame_inputs(const Avatar* avatar, Span<const float> shape, Span<const float> texture,
                             const Pose& pose, const Camera& camera, Span<std::byte> workspace,
                             const char** error) {
  auto fail = [error](Status s, const char* msg) {
    *error = msg;
    return s;
  };
  if (!avatar || !avatar->loaded()) return fail(Status::kInvalidArgument, "avatar is null or not loaded");
  const Avatar::Data& d = *avatar->data();
  if (shape.size != d.mode_count) return fail(Status::kBufferSize, "shape: size != avatar shape_mode_count()");
  if (texture.size != d.prototype_count) return fail(Status::kBufferSize, "texture: size != avatar prototype_count()");
  if (d.mode_count && !shape.data) return fail(Status::kInvalidArgument, "shape: null data");
  if (!texture.data) return fail(Status::kInvalidArgument, "texture: null data");
  if (!all_finite(shape)) return fail(Status::kNonFinite, "shape: NaN or infinity");
  if (!all_finite(texture)) return fail(Status::kNonFinite, "texture: NaN or infinity");
  if (!std::isfinite(pose.yaw_rad) || !std::isfinite(pose.pitch_rad) || !std::isfinite(pose.roll_rad))
    return fail(Status::kNonFinite, "pose: NaN or infinity");
  if (!camera_finite(camera)) return fail(Status::kNonFinite, "camera: NaN or infinity");
  if (!(camera.fx_px > 0) || !(camera.fy_px > 0)) return fail(Status::kInvalidArgument, "camera: fx_px, fy_px must be > 0");
  if (camera.width_px == 0 || camera.height_px == 0 || camera.width_px > kMaxFrameSidePx || camera.height_px > kMaxFrameSidePx)
    return fail(Status::kInvalidArgument, "camera: width_px/height_px must be in 1..16384");
  if (workspace.size < d.workspace_bytes || !workspace.data)
    return fail(Status::kWorkspaceTooSmall, "workspace: smaller than avatar workspace_bytes()");
  if (reinterpret_cast<uintptr_t>(workspace.data) % 64 != 0)
    return fail(Status::kInvalidArgument, "workspace: not 64-byte aligned");
  *error = "";
  return Status::kOk;
}

namespace {

// Whether a camera whose centre in the unposed head frame is c lies on the far side of the plane
// of symmetry (the side away from view 1's camera), more than `beyond` radians past it: its signed
// distance s from the plane against its distance |c| from the head origin, |s| > |c| sin(beyond).
// A threshold outside [0, pi/2) (which the jobs refuse) mirrors nothing.
bool on_far_side(const Avatar::Data& d, const double c[3], float beyond) {
  if (!d.mirror_available || !(beyond >= 0.0f && beyond < 1.5707963f)) return false;
  const double s = d.mirror_normal[0] * c[0] + d.mirror_normal[1] * c[1] + d.mirror_normal[2] * c[2] - d.mirror_offset;
  if (!(s * d.mirror_view1_side < 0)) return false;
  const double r = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
  return std::fabs(s) > r * std::sin(static_cast<double>(beyond));
}

// The reflection X -> S X + m about the plane n . X = offset: S = I - 2 n n^T, m = 2 offset n.
void reflection(const Avatar::Data& d, double S[9], double m[3]) {
  const double* n = d.mirror_normal;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) S[3 * i + j] = (i == j ? 1.0 : 0.0) - 2.0 * n[i] * n[j];
    m[i] = 2.0 * d.mirror_offset * n[i];
  }
}

// The posed model -> camera map Xc = A X + tv, A = R_cam P(pose), tv = t_cam (eq. 12); P out.
void posed_map(const Pose& pose, const Camera& camera, double P[9], double A[9], double tv[3]) {
  pose_rotation(pose, P);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      A[3 * i + j] = camera.R[3 * i] * P[j] + camera.R[3 * i + 1] * P[3 + j] + camera.R[3 * i + 2] * P[6 + j];
  for (int i = 0; i < 3; ++i) tv[i] = camera.t[i];
}

// The model -> camera map of a frame: posed_map, with the reflection S X + m folded in when
// mirrored, and the camera centre in the unposed (mirrored) head frame for the view blend.
// Returns mirrored.
bool frame_transform(const Avatar::Data& d, const Pose& pose, const Camera& camera, bool mirror_far_side,
                     float beyond, double A[9], double tv[3], double centre[3]) {
  double P[9];
  posed_map(pose, camera, P, A, tv);
  head_frame_camera_centre(camera, P, centre);
  if (!mirror_far_side || !on_far_side(d, centre, beyond)) return false;
  double S[9], m[3], AS[9], c2[3];
  reflection(d, S, m);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) AS[3 * i + j] = A[3 * i] * S[j] + A[3 * i + 1] * S[3 + j] + A[3 * i + 2] * S[6 + j];
    tv[i] += A[3 * i] * m[0] + A[3 * i + 1] * m[1] + A[3 * i + 2] * m[2];
    // The reflection is its own inverse: the centre seen from the mirrored head is S c + m.
    c2[i] = S[3 * i] * centre[0] + S[3 * i + 1] * centre[1] + S[3 * i + 2] * centre[2] + m[i];
  }
  for (int i = 0; i < 9; ++i) A[i] = AS[i];
  for (int i = 0; i < 3; ++i) centre[i] = c2[i];
  return true;
}

}  // namespace

Status validate_mirroring(bool mirror_far_side, float mirror_beyond_rad, const char** error) {
  if (mirror_far_side && !(mirror_beyond_rad >= 0.0f && mirror_beyond_rad < 1.5707963f)) {
    *error = "mirror_beyond_rad must lie in [0, pi/2)";
    return Status::kInvalidArgument;
  }
  return Status::kOk;
}

ViewBlend compute_view_blend(const Avatar& avatar, const Camera& camera, const Pose& pose, bool mirror_far_side,
                             float mirror_beyond_rad) {
  if (!avatar.loaded()) return ViewBlend();
  double A[9], tv[3], c[3];
  const bool mirrored = frame_transform(*avatar.data(), pose, camera, mirror_far_side, mirror_beyond_rad, A, tv, c);
  ViewBlend b = blend_from_centre(*avatar.data(), c);
  b.background_view = background_view_of(*avatar.data(), camera);
  b.mirrored = mirrored ? 1u : 0u;
  return b;
}

bool model_to_camera(const Avatar& avatar, const Camera& camera, const Pose& pose, bool mirror_far_side,
                     double R[9], double t[3], float mirror_beyond_rad) {
  double A[9], tv[3], c[3], P[9];
  bool mirrored = false;
  if (avatar.loaded())
    mirrored = frame_transform(*avatar.data(), pose, camera, mirror_far_side, mirror_beyond_rad, A, tv, c);
  else posed_map(pose, camera, P, A, tv);
  if (R)
    for (int i = 0; i < 9; ++i) R[i] = A[i];
  if (t)
    for (int i = 0; i < 3; ++i) t[i] = tv[i];
  return mirrored;
}

FrameGeometry compute_frame_geometry(const Avatar::Data& d, const float* shape, const float* texture,
                                     const Pose& pose, const Camera& camera, Span<std::byte> workspace,
                                     bool with_rigid, bool mirror_far_side, float mirror_beyond_rad) {
  const WorkspaceLayout wl = workspace_layout(d);
  float* model = carve<float>(workspace, wl.model_vertices);
  float* cam = carve<float>(workspace, wl.camera_vertices);
  float* scr = carve<float>(workspace, wl.screen_vertices);
  uint8_t* front = carve<uint8_t>(workspace, wl.triangle_front);
  float* depth = carve<float>(workspace, wl.triangle_depth);
  float* tw = carve<float>(workspace, wl.texture_weights);
  const size_t L = d.vertex_count, K = d.mode_count;

  // Eq. 8 with modes pre-scaled by sqrt(eigenvalue): V = mean + sum_k s_k (sqrt(l_k) u_k), the
  // modes with s_k = 0 left out. Blocks of 16 coordinates are summed in registers over the modes
  // (each coordinate's sum in mode order, as a mode-by-mode pass would round it).
  constexpr size_t kBlock = 16;
  const size_t n = 3 * L;
  auto accumulate = [&](size_t j0, size_t r) {
    float acc[kBlock];
    for (size_t i = 0; i < r; ++i) acc[i] = d.mean[j0 + i];
    for (size_t k = 0; k < K; ++k) {
      const float s = shape[k];
      if (s == 0.0f) continue;
      const float* u = d.scaled_modes + k * n + j0;
      for (size_t i = 0; i < r; ++i) acc[i] += s * u[i];
    }
    for (size_t i = 0; i < r; ++i) model[j0 + i] = acc[i];
  };
  size_t j0 = 0;
  for (; j0 + kBlock <= n; j0 += kBlock) accumulate(j0, kBlock);
  if (j0 < n) accumulate(j0, n - j0);

  // Eq. 12: Xc = Rc * (P * V) + tc = (Rc P) V + tc (mirrored: Rc P (S V + m) + tc); eq. 13:
  // pinhole projection.
  double A[9], tv[3], centre[3];
  const bool mirrored = frame_transform(d, pose, camera, mirror_far_side, mirror_beyond_rad, A, tv, centre);
  float Af[9], tf[3];
  for (int i = 0; i < 9; ++i) Af[i] = static_cast<float>(A[i]);
  for (int i = 0; i < 3; ++i) tf[i] = static_cast<float>(tv[i]);
  const float fx = static_cast<float>(camera.fx_px), fy = static_cast<float>(camera.fy_px);
  const float cx = static_cast<float>(camera.cx_px), cy = static_cast<float>(camera.cy_px);
  auto transform = [&](const float* in, size_t n, float* out_cam, float* out_scr) {
    for (size_t i = 0; i < n; ++i) {
      const float x = in[3 * i], y = in[3 * i + 1], z = in[3 * i + 2];
      const float X = Af[0] * x + Af[1] * y + Af[2] * z + tf[0];
      const float Y = Af[3] * x + Af[4] * y + Af[5] * z + tf[1];
      const float Z = Af[6] * x + Af[7] * y + Af[8] * z + tf[2];
      out_cam[3 * i] = X;
      out_cam[3 * i + 1] = Y;
      out_cam[3 * i + 2] = Z;
      const float iz = Z > kNearPlaneM ? 1.0f / Z : 1.0f / kNearPlaneM;
      out_scr[2 * i] = fx * X * iz + cx;
      out_scr[2 * i + 1] = fy * Y * iz + cy;
    }
  };
  transform(model, L, cam, scr);

  // Front-facing: the glTF counter-clockwise normal points towards the camera centre (origin).
  for (size_t t = 0; t < d.triangle_count; ++t) {
    const uint32_t* tri = d.triangles + 3 * t;
    const float* a = cam + 3 * tri[0];
    const float* b = cam + 3 * tri[1];
    const float* c = cam + 3 * tri[2];
    front[t] = faces_camera(a, b, c, mirrored) ? 1 : 0;
    depth[t] = (a[2] + b[2] + c[2]) * (1.0f / 3.0f);
  }

  normalize_texture_weights(texture, d.prototype_count, d.reference_prototype, tw);

  FrameGeometry g;
  g.model = model;
  g.camera = cam;
  g.screen = scr;
  g.front = front;
  g.triangle_depth = depth;
  g.texture_weights = tw;
  if (with_rigid) {
    float* rc = carve<float>(workspace, wl.rigid_camera);
    float* rs = carve<float>(workspace, wl.rigid_screen);
    transform(d.rigid_positions, d.rigid_vertex_count, rc, rs);
    g.rigid_camera = rc;
    g.rigid_screen = rs;
  }
  // Eq. 14: the view blend from the viewing direction in the head frame (the mirrored head's
  // when mirrored); the background belongs to the camera, mirrored or not.
  g.blend = blend_from_centre(d, centre);
  g.blend.background_view = background_view_of(d, camera);
  g.blend.mirrored = mirrored ? 1u : 0u;
  g.mirrored = mirrored;
  return g;
}

}  // namespace facet
