// facet/synthesize.hpp — CPU image synthesis of one frame (paper eq. 14-17, section 5).
//
// For a frame (S, T, pose) and a target camera the job: evaluates the geometry (evaluate.hpp);
// for each view with rho > 0 blends the view's shape-normalized prototypes by T (sRGB-encoded
// values, in the view's texture layout, only over the layout texels the visible target triangles
// sample); warps the blended layout piecewise-affinely onto the target 2-D mesh (the composition
// equals the paper's eq. 15: warp each prototype, then blend), triangles in depth order (painter's
// algorithm, far to near) so occluded parts are hidden; mixes the two views by rho (eq. 14);
// composites the non-rigid part, alpha = the view's feathered mask, over the rigid head part
// (warped from the reference frames through its UVs, depth ordered) and the background (the
// background frame of the dominant view, its reference frame where the asset has none, scaled
// to the output size).
//
//   facet::SynthesizeJob job;
//   job.avatar = &avatar;
//   job.shape = ...; job.texture = ...; job.pose = {0.2f, 0.f, 0.f};
//   job.camera = avatar.capture_camera(0);          // output size = camera size
//   std::vector<uint8_t> rgb(3 * job.camera.width_px * job.camera.height_px);
//   job.pixels = rgb; job.channels = 3;
//   job.workspace = workspace.bytes();
//   if (job.Run() != facet::Status::kOk) std::fprintf(stderr, "%s\n", job.error);
//
// Thread safety: one job per thread, any number of jobs on one Avatar. Run() never allocates,
// locks or does I/O.
#pragma once

#include <cstddef>
#include <cstdint>

#include "facet/avatar.hpp"
#include "facet/evaluate.hpp"
#include "facet/span.hpp"
#include "facet/status.hpp"

namespace facet {

struct SynthesizeJob {
  // ---- inputs ----
  const Avatar* avatar = nullptr;
  Span<const float> shape;        // K, finite
  Span<const float> texture;      // N, finite (clamped >= 0, renormalized)
  Pose pose;
  Camera camera;                  // target camera; the output image is width_px x height_px
  Span<std::byte> workspace;      // >= avatar->workspace_bytes(), 64-byte aligned
  bool draw_background = true;    // false: leave pixels outside the head as they are
  bool draw_rigid = true;         // false: skip the rigid head part
  bool mirror_far_side = false;   // as EvaluateJob::mirror_far_side (the background is never mirrored)
  float mirror_beyond_rad = kMirrorBeyondRad;   // as EvaluateJob::mirror_beyond_rad
  // ---- output ----
  // 8-bit sRGB, top row first; channels 3 (RGB) or 4 (RGBA, alpha = 255 where written).
  // row_stride_bytes 0 means width_px * channels. pixels.size must be exactly
  // (height_px - 1) * stride + width_px * channels (kBufferSize otherwise).
  Span<uint8_t> pixels;
  uint32_t channels = 3;
  size_t row_stride_bytes = 0;
  // ---- optional outputs ----
  ViewBlend* view_blend = nullptr;   // rho used for this frame

  const char* error = "";         // first failed check, static string ("" when ok)

  Status Validate();              // no allocation
  Status Run();                   // Validate(), then render; no allocation
};

}  // namespace facet
