/* engine_loop.c — a game engine's frame loop driving a Facet avatar through the C API (facet.h).
 *
 * This is the shape of a Unity, Unreal or Godot plugin: load the avatar once, plan an utterance
 * from a phoneme alignment (an HTK .lab file, as a forced aligner writes for a voice-over line),
 * then on every tick of the game's own clock (here 60 Hz, not the asset's 25 Hz) sample the
 * trajectory, evaluate the frame and hand its morph weights (to the engine's blend shapes) and
 * texture weights (to the material's 32-layer blend) to the renderer. Nothing per tick allocates.
 *
 *   facet-engine-loop SUBJECT.glb UTTERANCE.lab [--rate HZ] [--yaw DEG] [--mirror]
 *
 * Output (stdout, deterministic, one line per record, numbers with 4 decimals, "-0.0000" never
 * printed):
 *   facet-engine-loop 2
 *   avatar modes=K prototypes=N asset_rate_hz=25
 *   utterance duration_s=D ticks=T rate_hz=60 warnings=W
 *   camera mirrored=0|1      (1: the head is turned to the side the capture views never saw)
 *   tick I t=S rho=R0,R1 m=M0,M1,... w=W0,W1,...
 *   ...
 *   end ticks=T
 * Errors go to stderr with the SDK's message; the exit status is 1 (64 for bad usage).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "facet/facet.h"

/* Prints a value with 4 decimals, mapping values that round to zero to "0.0000". */
static void print_value(float v) {
  if (fabsf(v) < 0.00005f) v = 0.0f;
  printf("%.4f", (double)v);
}

static void print_list(const char* label, const float* v, uint32_t n) {
  uint32_t i;
  printf(" %s=", label);
  for (i = 0; i < n; ++i) {
    if (i > 0) putchar(',');
    print_value(v[i]);
  }
}

static int fail(const char* what, FacetStatus status) {
  fprintf(stderr, "facet-engine-loop: %s failed (%s): %s\n", what, facet_status_name(status),
          facet_last_error_message());
  return 1;
}

/* Parses a whole argument as a finite number; 0 when it is not one. */
static int parse_number(const char* text, double* out) {
  char* end = NULL;
  double v;
  if (text == NULL || *text == '\0') return 0;
  v = strtod(text, &end);
  if (end == text || *end != '\0' || !isfinite(v)) return 0;
  *out = v;
  return 1;
}

/* Says what is wrong with the command line, then how it goes; exit status 64. */
static int usage(const char* problem, const char* arg) {
  if (problem != NULL) fprintf(stderr, "facet-engine-loop: %s%s%s%s\n", problem, arg ? " '" : "", arg ? arg : "", arg ? "'" : "");
  fprintf(stderr, "usage: facet-engine-loop SUBJECT.glb UTTERANCE.lab [--rate HZ] [--yaw DEG] [--mirror]\n");
  return 64;
}

int main(int argc, char** argv) {
  const char* asset_path = NULL;
  const char* lab_path = NULL;
  double rate_hz = 60.0;
  double yaw_deg = 0.0;
  int mirror = 0;
  int i;
  for (i = 1; i < argc; ++i) {
    if (strcmp(argv[i], "--rate") == 0) {
      if (i + 1 >= argc) return usage("--rate needs a value", NULL);
      if (!parse_number(argv[++i], &rate_hz) || !(rate_hz > 0.0 && rate_hz <= 1000.0))
        return usage("--rate needs ticks per second, a number in (0, 1000], got", argv[i]);
    } else if (strcmp(argv[i], "--yaw") == 0) {
      if (i + 1 >= argc) return usage("--yaw needs a value", NULL);
      if (!parse_number(argv[++i], &yaw_deg) || fabs(yaw_deg) > 180.0)
        return usage("--yaw needs degrees, a number in [-180, 180], got", argv[i]);
    } else if (strcmp(argv[i], "--mirror") == 0) {
      mirror = 1;
    } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
      return usage("unknown option", argv[i]);
    } else if (asset_path == NULL) {
      asset_path = argv[i];
    } else if (lab_path == NULL) {
      lab_path = argv[i];
    } else {
      return usage("unexpected argument", argv[i]);
    }
  }
  if (asset_path == NULL || lab_path == NULL) return usage("needs SUBJECT.glb and UTTERANCE.lab", NULL);

  /* ---- load time: everything that allocates happens here ---- */
  FacetAvatar* avatar = NULL;
  FacetStatus s = facet_avatar_load_file(asset_path, &avatar);
  if (s != FACET_OK) return fail("loading the avatar", s);
  FacetTrajectory* traj = NULL;
  s = facet_plan_alignment_file(avatar, lab_path, &traj);
  if (s != FACET_OK) {
    facet_avatar_release(avatar);
    return fail("planning the utterance", s);
  }
  FacetWorkspace* ws = NULL;
  s = facet_workspace_create(avatar, &ws);
  if (s != FACET_OK) {
    facet_trajectory_release(traj);
    facet_avatar_release(avatar);
    return fail("creating the workspace", s);
  }
  const uint32_t K = facet_avatar_shape_mode_count(avatar);
  const uint32_t N = facet_avatar_prototype_count(avatar);
  const uint32_t D = facet_avatar_parameter_count(avatar);
  FacetCamera camera;
  facet_avatar_capture_camera(avatar, 0, &camera);
  float* params = (float*)malloc(sizeof(float) * D);
  float* morph = (float*)malloc(sizeof(float) * (K ? K : 1));
  float* texture = (float*)malloc(sizeof(float) * (N ? N : 1));
  if (params == NULL || morph == NULL || texture == NULL) {
    fprintf(stderr, "facet-engine-loop: out of memory\n");
    return 1;
  }
  const double duration_s = facet_trajectory_duration_s(traj);
  /* The engine ticks from the clip's start until its end: t = i / rate for every t <= duration. */
  const unsigned long ticks = (unsigned long)floor(duration_s * rate_hz + 1e-9) + 1;
  for (i = 0; i < (int)facet_trajectory_warning_count(traj); ++i)
    fprintf(stderr, "facet-engine-loop: %s\n", facet_trajectory_warning(traj, (size_t)i));

  printf("facet-engine-loop 2\n");
  printf("avatar modes=%u prototypes=%u asset_rate_hz=%g\n", K, N, (double)facet_avatar_frame_rate_hz(avatar));
  printf("utterance duration_s=%.4f ticks=%lu rate_hz=%g warnings=%u\n", duration_s, ticks, rate_hz,
         (unsigned)facet_trajectory_warning_count(traj));

  /* ---- the game loop: per tick only sampling and evaluation, no allocation ---- */
  FacetPose pose;
  pose.yaw_rad = (float)(yaw_deg * 3.14159265358979323846 / 180.0);
  pose.pitch_rad = 0.0f;
  pose.roll_rad = 0.0f;
  /* With --mirror a head turned far to the side the capture views never saw is drawn as the mirror
   * image of the captured side. The engine draws the mesh with the model -> camera map the SDK
   * reports (the reflection folded in when mirrored; then it flips its front-face winding) and
   * evaluates with the same options, so that rho is the mirrored direction's. */
  FacetFrameOptions options = facet_frame_options_default();
  options.mirror_far_side = mirror;
  double model_R[9], model_t[3];
  int mirrored = 0;
  s = facet_model_to_camera(avatar, &pose, &camera, &options, model_R, model_t, &mirrored);
  if (s != FACET_OK) {
    fail("placing the head", s);
    return 1;
  }
  printf("camera mirrored=%d\n", mirrored);
  unsigned long tick;
  int status = 0;
  for (tick = 0; tick < ticks; ++tick) {
    const double t = (double)tick / rate_hz;
    s = facet_trajectory_sample(traj, t, params, D);
    if (s != FACET_OK) {
      status = fail("sampling", s);
      break;
    }
    FacetEvaluateOutput out;
    memset(&out, 0, sizeof out);
    out.morph_weights = morph;
    out.morph_weights_count = K;
    out.texture_weights = texture;
    out.texture_weights_count = N;
    s = facet_evaluate_with_options(avatar, ws, params, K, params + K, N, &pose, &camera, &options, &out);
    if (s != FACET_OK) {
      status = fail("evaluating", s);
      break;
    }
    /* Here an engine would set the mesh's blend-shape weights to morph[] and the material's
     * layer weights to texture[] (and the two view weights to out.rho). */
    printf("tick %lu t=%.4f", tick, t);
    print_list("rho", out.rho, 2);
    print_list("m", morph, K);
    print_list("w", texture, N);
    putchar('\n');
  }
  if (status == 0) printf("end ticks=%lu\n", ticks);

  free(texture);
  free(morph);
  free(params);
  facet_workspace_release(ws);
  facet_trajectory_release(traj);
  facet_avatar_release(avatar);
  return status;
}
