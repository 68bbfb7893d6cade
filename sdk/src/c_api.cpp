// The C API (facet/facet.h): opaque handles over facet::Avatar, facet::Trajectory and
// facet::Workspace. Errors are kept per thread in a fixed buffer, so reporting one never allocates.
#include "facet/facet.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <new>
#include <string>
#include <vector>

#include "facet/facet.hpp"
#include "frame_geometry.h"

struct FacetAvatar {
  facet::Avatar avatar;
};
struct FacetTrajectory {
  facet::Trajectory trajectory;
};
struct FacetWorkspace {
  facet::Workspace workspace;
  size_t bytes = 0;
};

namespace {

thread_local char t_last_error[1024] = "";

FacetStatus to_c(facet::Status s) { return static_cast<FacetStatus>(static_cast<int32_t>(s)); }

FacetStatus fail(facet::Status s, const char* message) {
  std::snprintf(t_last_error, sizeof t_last_error, "%s", message ? message : "");
  return to_c(s);
}

FacetStatus report(const facet::Error& e) {
  if (e.ok()) return FACET_OK;
  return fail(e.status, e.message.c_str());
}

facet::Camera to_camera(const FacetCamera& c) {
  facet::Camera out;
  out.width_px = c.width_px;
  out.height_px = c.height_px;
  out.fx_px = c.fx_px;
  out.fy_px = c.fy_px;
  out.cx_px = c.cx_px;
  out.cy_px = c.cy_px;
  for (int i = 0; i < 9; ++i) out.R[static_cast<size_t>(i)] = c.R[i];
  for (int i = 0; i < 3; ++i) out.t[static_cast<size_t>(i)] = c.t[i];
  return out;
}

FacetStatus load_result(facet::Avatar&& avatar, const facet::Error& e, FacetAvatar** out) {
  if (!e.ok()) return report(e);
  auto* h = new (std::nothrow) FacetAvatar;
  if (!h) return fail(facet::Status::kInternal, "out of memory");
  h->avatar = std::move(avatar);
  *out = h;
  return FACET_OK;
}

FacetStatus plan(const FacetAvatar* avatar, const FacetPhoneme* phonemes, size_t count, FacetTrajectory** out,
                 facet::UnknownPhonemePolicy policy, facet::Planner planner = facet::Planner::kAuto) {
  if (!out) return fail(facet::Status::kInvalidArgument, "out is null");
  *out = nullptr;
  if (!avatar) return fail(facet::Status::kInvalidArgument, "avatar is null");
  if (!phonemes && count) return fail(facet::Status::kInvalidArgument, "phonemes is null");
  std::vector<facet::TimedPhoneme> list(count);
  for (size_t i = 0; i < count; ++i) {
    if (!phonemes[i].symbol) return fail(facet::Status::kInvalidArgument, "a phoneme symbol is null");
    list[i].symbol = phonemes[i].symbol;
    list[i].start_s = phonemes[i].start_s;
    list[i].end_s = phonemes[i].end_s;
  }
  facet::PlanOptions options;
  options.unknown_phonemes = policy;
  options.planner = planner;
  auto* h = new (std::nothrow) FacetTrajectory;
  if (!h) return fail(facet::Status::kInternal, "out of memory");
  const facet::Error e = facet::plan_trajectory(avatar->avatar, list, options, &h->trajectory);
  if (!e.ok()) {
    delete h;
    return report(e);
  }
  *out = h;
  return FACET_OK;
}

}  // namespace

extern "C" {

const char* facet_status_name(FacetStatus status) {
  return facet::status_name(static_cast<facet::Status>(static_cast<int32_t>(status)));
}

const char* facet_last_error_message(void) { return t_last_error; }

FacetStatus facet_avatar_load_file(const char* path, FacetAvatar** out) {
  if (!out) return fail(facet::Status::kInvalidArgument, "out is null");
  *out = nullptr;
  if (!path) return fail(facet::Status::kInvalidArgument, "path is null");
  facet::Avatar a;
  const facet::Error e = facet::Avatar::load_file(path, &a);
  return load_result(std::move(a), e, out);
}

FacetStatus facet_avatar_load_bytes(const void* data, size_t size, FacetAvatar** out) {
  if (!out) return fail(facet::Status::kInvalidArgument, "out is null");
  *out = nullptr;
  if (!data) return fail(facet::Status::kInvalidArgument, "data is null");
  facet::Avatar a;
  const facet::Error e = facet::Avatar::load_bytes(static_cast<const uint8_t*>(data), size, &a);
  return load_result(std::move(a), e, out);
}

void facet_avatar_release(FacetAvatar* avatar) { delete avatar; }

uint32_t facet_avatar_shape_mode_count(const FacetAvatar* a) { return a ? a->avatar.shape_mode_count() : 0; }
uint32_t facet_avatar_prototype_count(const FacetAvatar* a) { return a ? a->avatar.prototype_count() : 0; }
uint32_t facet_avatar_parameter_count(const FacetAvatar* a) { return a ? a->avatar.parameter_count() : 0; }
uint32_t facet_avatar_vertex_count(const FacetAvatar* a) { return a ? a->avatar.vertex_count() : 0; }
uint32_t facet_avatar_triangle_count(const FacetAvatar* a) { return a ? a->avatar.triangle_count() : 0; }
uint32_t facet_avatar_reference_prototype(const FacetAvatar* a) { return a ? a->avatar.reference_prototype() : 0; }
float facet_avatar_frame_rate_hz(const FacetAvatar* a) { return a ? a->avatar.frame_rate_hz() : 0.0f; }
size_t facet_avatar_workspace_bytes(const FacetAvatar* a) { return a ? a->avatar.workspace_bytes() : 0; }

FacetStatus facet_avatar_capture_camera(const FacetAvatar* a, uint32_t view, FacetCamera* out) {
  if (!a || !out) return fail(facet::Status::kInvalidArgument, "avatar or out is null");
  if (view >= facet::kViewCount) return fail(facet::Status::kOutOfRange, "view must be 0 or 1");
  const facet::Camera c = a->avatar.capture_camera(view);
  out->width_px = c.width_px;
  out->height_px = c.height_px;
  out->fx_px = c.fx_px;
  out->fy_px = c.fy_px;
  out->cx_px = c.cx_px;
  out->cy_px = c.cy_px;
  for (int i = 0; i < 9; ++i) out->R[i] = c.R[static_cast<size_t>(i)];
  for (int i = 0; i < 3; ++i) out->t[i] = c.t[static_cast<size_t>(i)];
  return FACET_OK;
}

FacetStatus facet_avatar_prototype_shape(const FacetAvatar* a, uint32_t prototype, float* out, size_t count) {
  if (!a || !out) return fail(facet::Status::kInvalidArgument, "avatar or out is null");
  if (prototype >= a->avatar.prototype_count()) return fail(facet::Status::kOutOfRange, "prototype out of range");
  const facet::Span<const float> c = a->avatar.prototype_shape_coefficients(prototype);
  if (count != c.size) return fail(facet::Status::kBufferSize, "count != shape_mode_count");
  if (c.size) std::memcpy(out, c.data, c.size * sizeof(float));
  return FACET_OK;
}

FacetStatus facet_workspace_create(const FacetAvatar* a, FacetWorkspace** out) {
  if (!out) return fail(facet::Status::kInvalidArgument, "out is null");
  *out = nullptr;
  if (!a || !a->avatar.loaded()) return fail(facet::Status::kInvalidArgument, "avatar is null");
  auto* h = new (std::nothrow) FacetWorkspace;
  if (!h) return fail(facet::Status::kInternal, "out of memory");
  h->workspace = facet::Workspace(a->avatar);
  h->bytes = a->avatar.workspace_bytes();
  *out = h;
  return FACET_OK;
}

void facet_workspace_release(FacetWorkspace* w) { delete w; }

FacetStatus facet_plan_phonemes(const FacetAvatar* a, const FacetPhoneme* p, size_t n, FacetTrajectory** out) {
  return plan(a, p, n, out, facet::UnknownPhonemePolicy::kSilenceWithWarning);
}

FacetStatus facet_plan_phonemes_strict(const FacetAvatar* a, const FacetPhoneme* p, size_t n, FacetTrajectory** out) {
  return plan(a, p, n, out, facet::UnknownPhonemePolicy::kFail);
}

int facet_avatar_has_dominance_model(const FacetAvatar* a) { return a && a->avatar.has_dominance_model() ? 1 : 0; }
int facet_avatar_has_shape_texture(const FacetAvatar* a) { return a && a->avatar.has_shape_texture() ? 1 : 0; }

FacetStatus facet_plan_phonemes_with_planner(const FacetAvatar* a, const FacetPhoneme* p, size_t n, FacetPlanner planner,
                                             int strict, FacetTrajectory** out) {
  if (planner != FACET_PLANNER_AUTO && planner != FACET_PLANNER_GAUSSIAN && planner != FACET_PLANNER_DOMINANCE) {
    if (out) *out = nullptr;
    return fail(facet::Status::kInvalidArgument, "planner is not a FacetPlanner");
  }
  return plan(a, p, n, out, strict ? facet::UnknownPhonemePolicy::kFail : facet::UnknownPhonemePolicy::kSilenceWithWarning,
              static_cast<facet::Planner>(planner));
}

FacetStatus facet_plan_alignment_file(const FacetAvatar* a, const char* path, FacetTrajectory** out) {
  if (!out) return fail(facet::Status::kInvalidArgument, "out is null");
  *out = nullptr;
  if (!a || !path) return fail(facet::Status::kInvalidArgument, "avatar or path is null");
  auto* h = new (std::nothrow) FacetTrajectory;
  if (!h) return fail(facet::Status::kInternal, "out of memory");
  const facet::Error e = facet::plan_trajectory_from_file(a->avatar, path, {}, &h->trajectory);
  if (!e.ok()) {
    delete h;
    return report(e);
  }
  *out = h;
  return FACET_OK;
}

void facet_trajectory_release(FacetTrajectory* t) { delete t; }
uint32_t facet_trajectory_frame_count(const FacetTrajectory* t) { return t ? t->trajectory.frame_count() : 0; }
double facet_trajectory_duration_s(const FacetTrajectory* t) { return t ? t->trajectory.duration_s() : 0.0; }
size_t facet_trajectory_warning_count(const FacetTrajectory* t) { return t ? t->trajectory.warnings().size() : 0; }
const char* facet_trajectory_warning(const FacetTrajectory* t, size_t i) {
  if (!t || i >= t->trajectory.warnings().size()) return "";
  return t->trajectory.warnings()[i].c_str();
}

FacetStatus facet_trajectory_sample(const FacetTrajectory* t, double time_s, float* parameters, size_t count) {
  if (!t) return fail(facet::Status::kInvalidArgument, "trajectory is null");
  if (!parameters) return fail(facet::Status::kInvalidArgument, "parameters is null");
  const facet::Status s = t->trajectory.sample(time_s, facet::Span<float>(parameters, count));
  if (s == facet::Status::kOk) return FACET_OK;
  return fail(s, s == facet::Status::kBufferSize ? "parameters: count != parameter_count"
                 : s == facet::Status::kNonFinite ? "time_s is not finite"
                                                  : "trajectory is empty");
}

// A frame's parameters are never optional: which of the two pointers is null while its count is
// not 0, else null (a wrong count is kBufferSize, from the job).
static const char* null_parameters(const float* shape, size_t shape_count, const float* texture, size_t texture_count) {
  if (!shape && shape_count) return "shape is null";
  if (!texture && texture_count) return "texture is null";
  return nullptr;
}

constexpr const char* kOptionsMessage = "options: struct_size != sizeof(FacetFrameOptions); start from facet_frame_options_default()";

FacetFrameOptions facet_frame_options_default(void) {
  FacetFrameOptions o;
  o.struct_size = sizeof(FacetFrameOptions);
  o.draw_background = 1;
  o.draw_rigid = 1;
  o.mirror_far_side = 0;
  o.mirror_beyond_rad = facet::kMirrorBeyondRad;
  return o;
}

FacetStatus facet_evaluate(const FacetAvatar* a, FacetWorkspace* w, const float* shape, size_t shape_count,
                           const float* texture, size_t texture_count, const FacetPose* pose,
                           const FacetCamera* camera, FacetEvaluateOutput* out) {
  const FacetFrameOptions o = facet_frame_options_default();
  return facet_evaluate_with_options(a, w, shape, shape_count, texture, texture_count, pose, camera, &o, out);
}

FacetStatus facet_evaluate_with_options(const FacetAvatar* a, FacetWorkspace* w, const float* shape,
                                        size_t shape_count, const float* texture, size_t texture_count,
                                        const FacetPose* pose, const FacetCamera* camera,
                                        const FacetFrameOptions* options, FacetEvaluateOutput* out) {
  if (!a || !w || !pose || !camera || !options || !out)
    return fail(facet::Status::kInvalidArgument, "a required pointer is null");
  if (options->struct_size != sizeof(FacetFrameOptions)) return fail(facet::Status::kInvalidArgument, kOptionsMessage);
  if (const char* why = null_parameters(shape, shape_count, texture, texture_count)) return fail(facet::Status::kInvalidArgument, why);
  facet::EvaluateJob job;
  job.mirror_far_side = options->mirror_far_side != 0;
  job.mirror_beyond_rad = options->mirror_beyond_rad;
  job.avatar = &a->avatar;
  job.shape = facet::Span<const float>(shape, shape_count);
  job.texture = facet::Span<const float>(texture, texture_count);
  job.pose = {pose->yaw_rad, pose->pitch_rad, pose->roll_rad};
  job.camera = to_camera(*camera);
  job.workspace = w->workspace.bytes();
  // A NULL pointer means "not wanted"; a non-NULL pointer with a wrong count is a size error.
  auto span = [](float* p, size_t n) { return facet::Span<float>(p, p ? (n ? n : SIZE_MAX) : 0); };
  job.model_vertices = span(out->model_vertices, out->model_vertices_count);
  job.camera_vertices = span(out->camera_vertices, out->camera_vertices_count);
  job.screen_vertices = span(out->screen_vertices, out->screen_vertices_count);
  job.morph_weights = span(out->morph_weights, out->morph_weights_count);
  job.texture_weights = span(out->texture_weights, out->texture_weights_count);
  job.triangle_visible = facet::Span<uint8_t>(
      out->triangle_visible, out->triangle_visible ? (out->triangle_visible_count ? out->triangle_visible_count : SIZE_MAX) : 0);
  facet::ViewBlend blend;
  job.view_blend = &blend;
  const facet::Status s = job.Run();
  if (s != facet::Status::kOk) return fail(s, job.error);
  out->rho[0] = blend.rho[0];
  out->rho[1] = blend.rho[1];
  return FACET_OK;
}

FacetStatus facet_background_view(const FacetAvatar* a, const FacetCamera* camera, uint32_t* out_view) {
  if (!a || !camera || !out_view) return fail(facet::Status::kInvalidArgument, "a required pointer is null");
  if (!a->avatar.loaded()) return fail(facet::Status::kInvalidArgument, "avatar is not loaded");
  const facet::Camera cam = to_camera(*camera);
  if (!facet::camera_finite(cam)) return fail(facet::Status::kNonFinite, "camera: NaN or infinity");
  *out_view = facet::compute_view_blend(a->avatar, cam, facet::Pose{}).background_view;
  return FACET_OK;
}

FacetStatus facet_model_to_camera(const FacetAvatar* a, const FacetPose* pose, const FacetCamera* camera,
                                  const FacetFrameOptions* options, double R[9], double t[3], int* out_mirrored) {
  if (!a || !pose || !camera || !options || !R || !t)
    return fail(facet::Status::kInvalidArgument, "a required pointer is null");
  if (options->struct_size != sizeof(FacetFrameOptions)) return fail(facet::Status::kInvalidArgument, kOptionsMessage);
  if (!a->avatar.loaded()) return fail(facet::Status::kInvalidArgument, "avatar is not loaded");
  const facet::Camera cam = to_camera(*camera);
  if (!facet::camera_finite(cam)) return fail(facet::Status::kNonFinite, "camera: NaN or infinity");
  if (!std::isfinite(pose->yaw_rad) || !std::isfinite(pose->pitch_rad) || !std::isfinite(pose->roll_rad))
    return fail(facet::Status::kNonFinite, "pose: NaN or infinity");
  const char* problem = "";
  if (facet::validate_mirroring(options->mirror_far_side != 0, options->mirror_beyond_rad, &problem) !=
      facet::Status::kOk)
    return fail(facet::Status::kInvalidArgument, problem);
  const bool m = facet::model_to_camera(a->avatar, cam, {pose->yaw_rad, pose->pitch_rad, pose->roll_rad},
                                        options->mirror_far_side != 0, R, t, options->mirror_beyond_rad);
  if (out_mirrored) *out_mirrored = m ? 1 : 0;
  return FACET_OK;
}

FacetStatus facet_synthesize(const FacetAvatar* a, FacetWorkspace* w, const float* shape, size_t shape_count,
                             const float* texture, size_t texture_count, const FacetPose* pose,
                             const FacetCamera* camera, uint8_t* pixels, size_t pixels_size, uint32_t channels,
                             size_t row_stride_bytes) {
  const FacetFrameOptions o = facet_frame_options_default();
  return facet_synthesize_with_options(a, w, shape, shape_count, texture, texture_count, pose, camera, &o, pixels,
                                       pixels_size, channels, row_stride_bytes);
}

FacetStatus facet_synthesize_with_options(const FacetAvatar* a, FacetWorkspace* w, const float* shape,
                                          size_t shape_count, const float* texture, size_t texture_count,
                                          const FacetPose* pose, const FacetCamera* camera,
                                          const FacetFrameOptions* options, uint8_t* pixels, size_t pixels_size,
                                          uint32_t channels, size_t row_stride_bytes) {
  if (!a || !w || !pose || !camera || !options) return fail(facet::Status::kInvalidArgument, "a required pointer is null");
  if (options->struct_size != sizeof(FacetFrameOptions)) return fail(facet::Status::kInvalidArgument, kOptionsMessage);
  if (const char* why = null_parameters(shape, shape_count, texture, texture_count)) return fail(facet::Status::kInvalidArgument, why);
  if (!pixels) return fail(facet::Status::kInvalidArgument, "pixels is null");
  facet::SynthesizeJob job;
  job.draw_background = options->draw_background != 0;
  job.draw_rigid = options->draw_rigid != 0;
  job.mirror_far_side = options->mirror_far_side != 0;
  job.mirror_beyond_rad = options->mirror_beyond_rad;
  job.avatar = &a->avatar;
  job.shape = facet::Span<const float>(shape, shape_count);
  job.texture = facet::Span<const float>(texture, texture_count);
  job.pose = {pose->yaw_rad, pose->pitch_rad, pose->roll_rad};
  job.camera = to_camera(*camera);
  job.workspace = w->workspace.bytes();
  job.pixels = facet::Span<uint8_t>(pixels, pixels_size);
  job.channels = channels;
  job.row_stride_bytes = row_stride_bytes;
  const facet::Status s = job.Run();
  if (s != facet::Status::kOk) return fail(s, job.error);
  return FACET_OK;
}

}  // extern "C"
