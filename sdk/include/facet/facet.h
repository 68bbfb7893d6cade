/* facet/facet.h — C API of the Facet runtime SDK, for engines that bind C (Unity, Unreal, Godot).
 *
 * Opaque handles over the C++ runtime (facet/facet.hpp): an avatar (immutable, shareable across
 * threads), a trajectory (immutable) and a workspace (one per thread). Every function returns a
 * FacetStatus (0 = FACET_OK); on failure facet_last_error_message() gives a message for the
 * calling thread. Per-frame functions (sample, evaluate, synthesize) never allocate, lock or do
 * I/O. No C++ types or exceptions cross this API. Conventions (axes, cameras, pose, parameter
 * vector, sRGB blending) are those of facet/format/asset.h.
 *
 *   FacetAvatar* avatar = NULL;
 *   if (facet_avatar_load_file("subject.glb", &avatar) != FACET_OK) {
 *     fprintf(stderr, "%s\n", facet_last_error_message());
 *     return 1;
 *   }
 *   FacetTrajectory* traj = NULL;
 *   facet_plan_alignment_file(avatar, "hello.lab", &traj);
 *   FacetWorkspace* ws = NULL;
 *   facet_workspace_create(avatar, &ws);
 *   float params[128];
 *   uint32_t n = facet_avatar_parameter_count(avatar), k = facet_avatar_shape_mode_count(avatar);
 *   FacetCamera cam;
 *   facet_avatar_capture_camera(avatar, 0, &cam);
 *   FacetPose pose = {0.2f, 0.0f, 0.0f};
 *   uint8_t* rgb = malloc((size_t)cam.width_px * cam.height_px * 3);
 *   facet_trajectory_sample(traj, 0.5, params, n);
 *   facet_synthesize(avatar, ws, params, k, params + k, n - k, &pose, &cam,
 *                    rgb, (size_t)cam.width_px * cam.height_px * 3, 3, 0);
 *   facet_workspace_release(ws); facet_trajectory_release(traj); facet_avatar_release(avatar);
 *
 * Thread safety: functions taking a const handle may run concurrently on the same handle; a
 * FacetWorkspace must be used by one thread at a time. Releasing is not thread-safe with use.
 */
#ifndef FACET_FACET_H_
#define FACET_FACET_H_

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Same values as facet::Status. */
typedef enum FacetStatus {
  FACET_OK = 0,
  FACET_INVALID_ARGUMENT = 1,
  FACET_BUFFER_SIZE = 2,
  FACET_NON_FINITE = 3,
  FACET_INVALID_ASSET = 4,
  FACET_IO_ERROR = 5,
  FACET_PARSE_ERROR = 6,
  FACET_UNKNOWN_PHONEME = 7,
  FACET_OUT_OF_RANGE = 8,
  FACET_WORKSPACE_TOO_SMALL = 9,
  FACET_INTERNAL = 10
} FacetStatus;

typedef struct FacetAvatar FacetAvatar;
typedef struct FacetTrajectory FacetTrajectory;
typedef struct FacetWorkspace FacetWorkspace;

/* Pinhole camera, OpenCV convention: Xc = R * X + t (R row-major, t metres); pixel =
 * (fx * Xc.x / Xc.z + cx, fy * Xc.y / Xc.z + cy); the image is width_px x height_px. */
typedef struct FacetCamera {
  uint32_t width_px, height_px;
  double fx_px, fy_px, cx_px, cy_px;
  double R[9];
  double t[3];
} FacetCamera;

/* Head pose, radians: X' = Ry(yaw) * Rx(pitch) * Rz(roll) * X. */
typedef struct FacetPose {
  float yaw_rad, pitch_rad, roll_rad;
} FacetPose;

/* One timed phoneme; symbol is a NUL-terminated UTF-8 string (espeak-ng mnemonic or "sil"). */
typedef struct FacetPhoneme {
  const char* symbol;
  double start_s, end_s;
} FacetPhoneme;

/* Outputs of facet_evaluate; every pointer may be NULL (not written), else it must hold exactly
 * the given number of elements (the *_count fields are checked against the avatar). */
typedef struct FacetEvaluateOutput {
  float* model_vertices;  size_t model_vertices_count;    /* 3 * vertex_count, model space, m */
  float* camera_vertices; size_t camera_vertices_count;   /* 3 * vertex_count, camera space, m */
  float* screen_vertices; size_t screen_vertices_count;   /* 2 * vertex_count, pixels */
  float* morph_weights;   size_t morph_weights_count;     /* shape_mode_count */
  float* texture_weights; size_t texture_weights_count;   /* prototype_count, sum 1 */
  uint8_t* triangle_visible; size_t triangle_visible_count; /* triangle_count, 0/1 */
  float rho[2];                                           /* always written: view blend eq. 14 */
} FacetEvaluateOutput;

/* Name of a status ("BUFFER_SIZE"); never NULL. */
const char* facet_status_name(FacetStatus status);
/* Message of the last failed call on this thread ("" if none). Valid until the next failing call
 * on the same thread. */
const char* facet_last_error_message(void);

/* ---- avatar ---- */
FacetStatus facet_avatar_load_file(const char* path, FacetAvatar** out);
FacetStatus facet_avatar_load_bytes(const void* data, size_t size, FacetAvatar** out);
void facet_avatar_release(FacetAvatar* avatar); /* NULL is fine */
/* Counts; 0 for a NULL avatar. */
uint32_t facet_avatar_shape_mode_count(const FacetAvatar* avatar);
uint32_t facet_avatar_prototype_count(const FacetAvatar* avatar);
uint32_t facet_avatar_parameter_count(const FacetAvatar* avatar);
uint32_t facet_avatar_vertex_count(const FacetAvatar* avatar);
uint32_t facet_avatar_triangle_count(const FacetAvatar* avatar);
uint32_t facet_avatar_reference_prototype(const FacetAvatar* avatar);
float facet_avatar_frame_rate_hz(const FacetAvatar* avatar);
size_t facet_avatar_workspace_bytes(const FacetAvatar* avatar);
/* The calibrated capture camera of view 0 (frontal) or 1 (half-profile). */
FacetStatus facet_avatar_capture_camera(const FacetAvatar* avatar, uint32_t view, FacetCamera* out);
/* The K shape coefficients of a prototype (out must hold count = shape_mode_count floats). */
FacetStatus facet_avatar_prototype_shape(const FacetAvatar* avatar, uint32_t prototype,
                                         float* out, size_t count);

/* ---- workspace (one per thread) ---- */
FacetStatus facet_workspace_create(const FacetAvatar* avatar, FacetWorkspace** out);
void facet_workspace_release(FacetWorkspace* workspace);

/* ---- planning ---- */
/* unknown phonemes map to silence with a warning (facet_trajectory_warning). */
FacetStatus facet_plan_phonemes(const FacetAvatar* avatar, const FacetPhoneme* phonemes,
                                size_t count, FacetTrajectory** out);
/* Same, failing with FACET_UNKNOWN_PHONEME on a phoneme outside the inventory. */
FacetStatus facet_plan_phonemes_strict(const FacetAvatar* avatar, const FacetPhoneme* phonemes,
                                       size_t count, FacetTrajectory** out);
/* Which trajectory model plans (facet::Planner): AUTO, the default of the calls above, plans with
 * the dominance model where the asset has one (FACET_talking_head 1.3) and with the class
 * Gaussians otherwise; DOMINANCE on an asset without one fails with FACET_INVALID_ARGUMENT. */
typedef enum FacetPlanner {
  FACET_PLANNER_AUTO = 0,
  FACET_PLANNER_GAUSSIAN = 1,
  FACET_PLANNER_DOMINANCE = 2
} FacetPlanner;
int facet_avatar_has_dominance_model(const FacetAvatar* avatar); /* 1 or 0 */
/* Whether the asset has a texture by shape (FACET_talking_head 1.4), which every planning call
 * applies to the planned texture weights (facet::PlanOptions::shape_texture). 1 or 0. */
int facet_avatar_has_shape_texture(const FacetAvatar* avatar);
/* facet_plan_phonemes (strict == 0) or facet_plan_phonemes_strict (strict != 0) with the planner. */
FacetStatus facet_plan_phonemes_with_planner(const FacetAvatar* avatar, const FacetPhoneme* phonemes,
                                             size_t count, FacetPlanner planner, int strict,
                                             FacetTrajectory** out);
/* From an HTK .lab or Praat .TextGrid file. */
FacetStatus facet_plan_alignment_file(const FacetAvatar* avatar, const char* path,
                                      FacetTrajectory** out);
void facet_trajectory_release(FacetTrajectory* trajectory);
uint32_t facet_trajectory_frame_count(const FacetTrajectory* trajectory);
double facet_trajectory_duration_s(const FacetTrajectory* trajectory);
size_t facet_trajectory_warning_count(const FacetTrajectory* trajectory);
const char* facet_trajectory_warning(const FacetTrajectory* trajectory, size_t index); /* or "" */
/* Parameters [S, T] at time_s; parameters must hold count = parameter_count floats. */
FacetStatus facet_trajectory_sample(const FacetTrajectory* trajectory, double time_s,
                                    float* parameters, size_t count);

/* ---- per frame ---- */
/* Options of the *_with_options calls; start from facet_frame_options_default(), which sets
 * struct_size (a struct not made by it, a zeroed one for instance, is refused with
 * FACET_INVALID_ARGUMENT, so that fields added later cannot be read from old callers' memory). */
typedef struct FacetFrameOptions {
  size_t struct_size;  /* sizeof(FacetFrameOptions) */
  int draw_background; /* nonzero (default): the background frame behind the head; 0: pixels
                          outside the head are left as they are (for engines that draw their own) */
  int draw_rigid;      /* nonzero (default): the rigid head part; 0: the non-rigid face alone */
  int mirror_far_side; /* nonzero: a camera more than mirror_beyond_rad past the head's plane of
                          symmetry on the side the capture views never saw sees the mirror image of
                          the captured side; 0 (default): the head as captured
                          (facet/evaluate.hpp mirror_far_side) */
  float mirror_beyond_rad; /* in [0, pi/2); default 0.65 (about 37 degrees) */
} FacetFrameOptions;
FacetFrameOptions facet_frame_options_default(void);

FacetStatus facet_evaluate(const FacetAvatar* avatar, FacetWorkspace* workspace,
                           const float* shape, size_t shape_count, const float* texture,
                           size_t texture_count, const FacetPose* pose, const FacetCamera* camera,
                           FacetEvaluateOutput* out);
/* facet_evaluate with options (mirror_far_side and mirror_beyond_rad apply to it). */
FacetStatus facet_evaluate_with_options(const FacetAvatar* avatar, FacetWorkspace* workspace,
                                        const float* shape, size_t shape_count, const float* texture,
                                        size_t texture_count, const FacetPose* pose,
                                        const FacetCamera* camera, const FacetFrameOptions* options,
                                        FacetEvaluateOutput* out);
/* The model -> camera map of a frame, Xc = R X + t (R row-major), pose folded in and, for a mirrored
 * frame (options->mirror_far_side and a camera far enough on the far side), the reflection about the plane
 * of symmetry too; then det R = -1 and *out_mirrored = 1 (may be NULL): an engine drawing the mesh
 * with it flips its front-face winding. */
FacetStatus facet_model_to_camera(const FacetAvatar* avatar, const FacetPose* pose,
                                  const FacetCamera* camera, const FacetFrameOptions* options,
                                  double R[9], double t[3], int* out_mirrored);
/* The view (0 or 1) whose background frame a frame of this camera draws behind the head: the
 * capture view nearer the camera's own direction, whatever the head pose (a background frame is a
 * picture taken by that camera). For engines that draw the background themselves. */
FacetStatus facet_background_view(const FacetAvatar* avatar, const FacetCamera* camera, uint32_t* out_view);
/* Renders into pixels (8-bit sRGB, channels 3 or 4, row_stride_bytes 0 = tight); pixels_size must
 * be (height - 1) * stride + width * channels of the camera's image size. */
FacetStatus facet_synthesize(const FacetAvatar* avatar, FacetWorkspace* workspace,
                             const float* shape, size_t shape_count, const float* texture,
                             size_t texture_count, const FacetPose* pose,
                             const FacetCamera* camera, uint8_t* pixels, size_t pixels_size,
                             uint32_t channels, size_t row_stride_bytes);
/* facet_synthesize with options (background, rigid part, mirroring). */
FacetStatus facet_synthesize_with_options(const FacetAvatar* avatar, FacetWorkspace* workspace,
                                          const float* shape, size_t shape_count, const float* texture,
                                          size_t texture_count, const FacetPose* pose,
                                          const FacetCamera* camera, const FacetFrameOptions* options,
                                          uint8_t* pixels, size_t pixels_size, uint32_t channels,
                                          size_t row_stride_bytes);

#ifdef __cplusplus
}
#endif

#endif /* FACET_FACET_H_ */
