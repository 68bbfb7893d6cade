// Shared fixtures of the sdk unit tests (and the e2e tests): a small synthetic avatar built once
// per process, reference parameters, one synthesized frame.
#pragma once

#include <gtest/gtest.h>

#include <vector>

#include "facet/facet.hpp"
#include "facet/format/synthetic_asset.h"

namespace facet_test {

inline facet::format::SyntheticAssetOptions small_options() {
  facet::format::SyntheticAssetOptions o;
  o.prototype_count = 6;
  o.mode_count = 4;
  o.layout_width_px = 96;
  o.layout_height_px = 72;
  o.frame_width_px = 200;
  o.frame_height_px = 160;
  return o;
}

inline const facet::format::Asset& small_asset() {
  static const facet::format::Asset asset = facet::format::make_synthetic_asset(small_options());
  return asset;
}

inline const facet::Avatar& small_avatar() {
  static const facet::Avatar avatar = [] {
    facet::Avatar a;
    const facet::Error e = facet::Avatar::create(small_asset(), &a);
    EXPECT_TRUE(e.ok()) << e.message;
    return a;
  }();
  return avatar;
}

// One-hot texture weights on the reference prototype and its shape coefficients.
inline std::vector<float> reference_parameters(const facet::Avatar& a) {
  std::vector<float> p(a.parameter_count(), 0.0f);
  const auto s = a.prototype_shape_coefficients(a.reference_prototype());
  for (size_t k = 0; k < s.size; ++k) p[k] = s[k];
  p[a.shape_mode_count() + a.reference_prototype()] = 1.0f;
  return p;
}

// The per-frame inputs EvaluateJob and SynthesizeJob share: parameters p = [S, T], pose, camera,
// workspace and the far-side mirroring.
template <class Job>
void set_frame_inputs(Job* job, const facet::Avatar& a, const std::vector<float>& p, facet::Pose pose,
                      const facet::Camera& cam, facet::Span<std::byte> workspace, bool mirror = false,
                      float beyond = facet::kMirrorBeyondRad) {
  job->avatar = &a;
  job->shape = facet::Span<const float>(p.data(), a.shape_mode_count());
  job->texture = facet::Span<const float>(p.data() + a.shape_mode_count(), a.prototype_count());
  job->pose = pose;
  job->camera = cam;
  job->workspace = workspace;
  job->mirror_far_side = mirror;
  job->mirror_beyond_rad = beyond;
}

// One frame of `a` with parameters p (shape then texture) at `pose`, as SynthesizeJob draws it
// into a buffer filled with `fill` (row stride `stride`, 0: packed), mirroring the far side past
// `beyond` if `mirror`; the view blend into *blend when given.
inline std::vector<uint8_t> synthesize(const facet::Avatar& a, const std::vector<float>& p, facet::Pose pose,
                                       const facet::Camera& cam, uint32_t channels, bool background, bool rigid,
                                       size_t stride = 0, uint8_t fill = 0, bool mirror = false,
                                       float beyond = facet::kMirrorBeyondRad, facet::ViewBlend* blend = nullptr) {
  facet::Workspace ws(a);
  const size_t row = size_t{cam.width_px} * channels;
  const size_t st = stride ? stride : row;
  std::vector<uint8_t> px((cam.height_px - 1) * st + row, fill);
  facet::SynthesizeJob job;
  set_frame_inputs(&job, a, p, pose, cam, ws.bytes(), mirror, beyond);
  job.pixels = px;
  job.channels = channels;
  job.row_stride_bytes = stride;
  job.draw_background = background;
  job.draw_rigid = rigid;
  job.view_blend = blend;
  EXPECT_EQ(job.Run(), facet::Status::kOk) << job.error;
  return px;
}

}  // namespace facet_test
