// mirror_far_side: the plane of symmetry found at load, frames on the captured side and short of
// mirror_beyond_rad past the plane untouched, far-side frames the mirror image of the captured side
// (geometry, visibility, view blend and pixels), bad thresholds, the C API's options, and assets
// without the landmarks for a plane.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <vector>

#include "facet/facet.h"
#include "facet/format/gltf_io.h"
#include "sdk_test_support.h"

namespace {

using facet_test::reference_parameters;
using facet_test::small_asset;
using facet_test::small_avatar;

// One frame of the reference parameters with mirror_far_side set or not, into a zeroed RGB buffer.
std::vector<uint8_t> frame(const facet::Avatar& a, facet::Pose pose, const facet::Camera& cam, bool mirror,
                           bool background, facet::ViewBlend* blend = nullptr,
                           float beyond = facet::kMirrorBeyondRad, bool rigid = true) {
  return facet_test::synthesize(a, reference_parameters(a), pose, cam, 3, background, rigid, 0, 0, mirror, beyond,
                                blend);
}

struct Geometry {
  std::vector<float> screen, camera, model;
  std::vector<uint8_t> visible;
  facet::ViewBlend blend;
};

Geometry geometry(const facet::Avatar& a, facet::Pose pose, const facet::Camera& cam, bool mirror) {
  const std::vector<float> p = reference_parameters(a);
  facet::Workspace ws(a);
  Geometry g;
  g.screen.resize(2 * size_t{a.vertex_count()});
  g.camera.resize(3 * size_t{a.vertex_count()});
  g.model.resize(3 * size_t{a.vertex_count()});
  g.visible.resize(a.triangle_count());
  facet::EvaluateJob job;
  facet_test::set_frame_inputs(&job, a, p, pose, cam, ws.bytes(), mirror);
  job.screen_vertices = g.screen;
  job.camera_vertices = g.camera;
  job.model_vertices = g.model;
  job.triangle_visible = g.visible;
  job.view_blend = &g.blend;
  EXPECT_EQ(job.Run(), facet::Status::kOk) << job.error;
  return g;
}

// The synthetic subject is symmetric about x = 0 and its frontal camera lies on that plane, with
// its x axis along the plane's normal and its principal point in the middle of the image.
TEST(Mirror, PlaneOfSymmetryIsFoundFromTheLandmarks) {
  double n[3] = {0, 0, 0}, offset = 1;
  ASSERT_TRUE(small_avatar().mirror_plane(n, &offset));
  EXPECT_NEAR(std::fabs(n[0]), 1.0, 1e-6);
  EXPECT_NEAR(n[1], 0.0, 1e-3);
  EXPECT_NEAR(n[2], 0.0, 1e-3);
  EXPECT_NEAR(offset, 0.0, 1e-4);
  const facet::Camera cam = small_avatar().capture_camera(0);
  EXPECT_DOUBLE_EQ(cam.cx_px, 0.5 * cam.width_px);
}

TEST(Mirror, CapturedSideFramesAreUnchanged) {
  const facet::Avatar& a = small_avatar();
  // Head yaw < 0 turns the face towards the half-profile camera (decisions.md #8).
  for (const float yaw : {-0.6f, -0.2f, 0.0f})
    for (uint32_t view = 0; view < 2; ++view) {
      const facet::Camera cam = a.capture_camera(view);
      facet::ViewBlend b0, b1;
      EXPECT_EQ(frame(a, {yaw, 0.05f, 0.0f}, cam, false, true, &b0), frame(a, {yaw, 0.05f, 0.0f}, cam, true, true, &b1))
          << "yaw " << yaw << " view " << view;
      EXPECT_EQ(b1.mirrored, 0u);
      EXPECT_EQ(b0.rho[1], b1.rho[1]);
    }
}

TEST(Mirror, FarSideFrameIsTheMirrorImageOfTheCapturedSide) {
  const facet::Avatar& a = small_avatar();
  const facet::Camera cam = a.capture_camera(0);
  const uint32_t W = cam.width_px, H = cam.height_px;
  for (const float yaw : {0.8f, 1.0f}) {   // past kMirrorBeyondRad (0.65)
    facet::ViewBlend far_blend, near_blend, plain_blend;
    const std::vector<uint8_t> far = frame(a, {yaw, 0.0f, 0.0f}, cam, true, false, &far_blend);
    const std::vector<uint8_t> near = frame(a, {-yaw, 0.0f, 0.0f}, cam, false, false, &near_blend);
    const std::vector<uint8_t> plain = frame(a, {yaw, 0.0f, 0.0f}, cam, false, false, &plain_blend);
    EXPECT_EQ(far_blend.mirrored, 1u);
    EXPECT_EQ(plain_blend.mirrored, 0u);
    // Mirrored, the view blend is that of the captured side's pose.
    EXPECT_NEAR(far_blend.rho[1], near_blend.rho[1], 1e-4f);
    EXPECT_GT(far_blend.rho[1], 0.2f);
    EXPECT_EQ(plain_blend.rho[1], 0.0f);
    // Pixel (x, y) of the far-side frame is pixel (W - 1 - x, y) of the captured side's.
    long drawn = 0, off = 0, plain_off = 0;
    double sum = 0;
    for (uint32_t y = 0; y < H; ++y)
      for (uint32_t x = 0; x < W; ++x) {
        const uint8_t* f = &far[(size_t(y) * W + x) * 3];
        const uint8_t* m = &near[(size_t(y) * W + (W - 1 - x)) * 3];
        const uint8_t* q = &plain[(size_t(y) * W + x) * 3];
        if (f[0] + f[1] + f[2] + m[0] + m[1] + m[2] == 0) continue;
        ++drawn;
        int worst = 0, worst_plain = 0;
        for (int c = 0; c < 3; ++c) {
          worst = std::max(worst, std::abs(f[c] - m[c]));
          worst_plain = std::max(worst_plain, std::abs(q[c] - m[c]));
          sum += std::abs(f[c] - m[c]);
        }
        off += worst > 8;
        plain_off += worst_plain > 8;
      }
    ASSERT_GT(drawn, 2000) << "yaw " << yaw;
    EXPECT_LT(static_cast<double>(off) / drawn, 0.01) << "yaw " << yaw << ": " << off << " of " << drawn;
    EXPECT_LT(sum / (3.0 * drawn), 1.0) << "yaw " << yaw;
    // Unmirrored, the far side is another picture (the check above can fail).
    EXPECT_GT(static_cast<double>(plain_off) / drawn, 0.05) << "yaw " << yaw;
  }
}

TEST(Mirror, FramesShortOfTheThresholdAreNotMirrored) {
  const facet::Avatar& a = small_avatar();
  const facet::Camera cam = a.capture_camera(0);
  // The frontal camera lies on the plane, so the head yaw is its angle past the plane.
  facet::ViewBlend b;
  EXPECT_EQ(frame(a, {0.5f, 0.0f, 0.0f}, cam, true, true, &b), frame(a, {0.5f, 0.0f, 0.0f}, cam, false, true));
  EXPECT_EQ(b.mirrored, 0u);
  frame(a, {0.5f, 0.0f, 0.0f}, cam, true, true, &b, 0.4f);
  EXPECT_EQ(b.mirrored, 1u);
  frame(a, {0.5f, 0.0f, 0.0f}, cam, true, true, &b, 0.6f);
  EXPECT_EQ(b.mirrored, 0u);
  EXPECT_EQ(facet::compute_view_blend(a, cam, {0.5f, 0.0f, 0.0f}, true, 0.4f).mirrored, 1u);
  EXPECT_FALSE(facet::model_to_camera(a, cam, {0.5f, 0.0f, 0.0f}, true, nullptr, nullptr));
}

TEST(Mirror, ThresholdOutsideItsRangeIsRefused) {
  const facet::Avatar& a = small_avatar();
  const std::vector<float> p = reference_parameters(a);
  facet::Workspace ws(a);
  std::vector<uint8_t> px(size_t{a.capture_camera(0).width_px} * a.capture_camera(0).height_px * 3);
  for (const float beyond : {-0.1f, 1.6f, std::nanf("")}) {
    facet::SynthesizeJob job;
    job.avatar = &a;
    job.shape = facet::Span<const float>(p.data(), a.shape_mode_count());
    job.texture = facet::Span<const float>(p.data() + a.shape_mode_count(), a.prototype_count());
    job.camera = a.capture_camera(0);
    job.workspace = ws.bytes();
    job.pixels = px;
    job.mirror_far_side = true;
    job.mirror_beyond_rad = beyond;
    EXPECT_EQ(job.Run(), facet::Status::kInvalidArgument) << beyond;
    EXPECT_STREQ(job.error, "mirror_beyond_rad must lie in [0, pi/2)");
    job.mirror_far_side = false;   // ignored when not mirroring
    EXPECT_EQ(job.Run(), facet::Status::kOk) << beyond;
    facet::EvaluateJob ev;
    ev.avatar = &a;
    ev.shape = job.shape;
    ev.texture = job.texture;
    ev.camera = job.camera;
    ev.workspace = ws.bytes();
    ev.mirror_far_side = true;
    ev.mirror_beyond_rad = beyond;
    EXPECT_EQ(ev.Run(), facet::Status::kInvalidArgument) << beyond;
  }
}

TEST(Mirror, FarSideGeometryIsTheMirrorImage) {
  const facet::Avatar& a = small_avatar();
  const facet::Camera cam = a.capture_camera(0);
  const Geometry far = geometry(a, {0.9f, 0.0f, 0.0f}, cam, true);
  const Geometry near = geometry(a, {-0.9f, 0.0f, 0.0f}, cam, false);
  EXPECT_EQ(far.blend.mirrored, 1u);
  EXPECT_EQ(far.visible, near.visible);
  size_t shown = 0;
  for (uint8_t v : far.visible) shown += v;
  EXPECT_GT(shown, far.visible.size() / 4);
  for (size_t i = 0; i < far.screen.size() / 2; ++i) {
    EXPECT_NEAR(far.screen[2 * i], static_cast<float>(cam.width_px) - near.screen[2 * i], 1e-2f) << "vertex " << i;
    EXPECT_NEAR(far.screen[2 * i + 1], near.screen[2 * i + 1], 1e-2f) << "vertex " << i;
  }
  // The map the job used: a reflection folded in (det -1), as model_to_camera reports it.
  double R[9], t[3];
  EXPECT_TRUE(facet::model_to_camera(a, cam, {0.9f, 0.0f, 0.0f}, true, R, t));
  const double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
                     R[2] * (R[3] * R[7] - R[4] * R[6]);
  EXPECT_NEAR(det, -1.0, 1e-6);   // the capture camera's rotation is stored in single precision
  EXPECT_FALSE(facet::model_to_camera(a, cam, {0.9f, 0.0f, 0.0f}, false, R, t));
  EXPECT_FALSE(facet::model_to_camera(a, cam, {-0.9f, 0.0f, 0.0f}, true, R, t));
  EXPECT_EQ(facet::compute_view_blend(a, cam, {0.9f, 0.0f, 0.0f}, true).mirrored, 1u);
}

// A head off the origin: the plane no longer passes through it, so the reflection's translation
// counts (2 x 6 mm here). Mirrored, every vertex goes through X -> X - 2 (n . X - offset) n (the
// plane of Avatar::mirror_plane) before the unmirrored map, and model_to_camera reports the map the
// vertices went through.
TEST(Mirror, ReflectionAboutAPlaneOffTheOrigin) {
  facet::format::Asset asset = small_asset();
  constexpr float kShiftM = 0.006f;
  for (size_t i = 0; i < asset.shape.mean.size(); i += 3) asset.shape.mean[i] += kShiftM;
  for (size_t i = 0; i < asset.rigid.positions.size(); i += 3) asset.rigid.positions[i] += kShiftM;
  facet::Avatar a;
  ASSERT_TRUE(facet::Avatar::create(asset, &a).ok());
  double n[3], offset = 0;
  ASSERT_TRUE(a.mirror_plane(n, &offset));
  EXPECT_NEAR(offset * (n[0] > 0 ? 1 : -1), kShiftM, 1e-4);
  const facet::Camera cam = a.capture_camera(0);
  const facet::Pose pose{0.9f, 0.1f, 0.0f};
  const size_t L = a.vertex_count();
  const Geometry g = geometry(a, pose, cam, true);
  ASSERT_EQ(g.blend.mirrored, 1u);
  const std::vector<float>& mirrored = g.camera;
  const std::vector<float>& model = g.model;
  double R[9], t[3], R0[9], t0[3];
  ASSERT_TRUE(facet::model_to_camera(a, cam, pose, true, R, t));
  ASSERT_FALSE(facet::model_to_camera(a, cam, pose, false, R0, t0));
  for (size_t v = 0; v < L; ++v) {
    double X[3] = {model[3 * v], model[3 * v + 1], model[3 * v + 2]};
    const double d = n[0] * X[0] + n[1] * X[1] + n[2] * X[2] - offset;
    double Y[3];
    for (int k = 0; k < 3; ++k) Y[k] = X[k] - 2 * d * n[k];
    for (int r = 0; r < 3; ++r) {
      const double via_plane = R0[3 * r] * Y[0] + R0[3 * r + 1] * Y[1] + R0[3 * r + 2] * Y[2] + t0[r];
      const double via_map = R[3 * r] * X[0] + R[3 * r + 1] * X[1] + R[3 * r + 2] * X[2] + t[r];
      EXPECT_NEAR(via_plane, mirrored[3 * v + r], 2e-5) << "vertex " << v;
      EXPECT_NEAR(via_map, mirrored[3 * v + r], 2e-5) << "vertex " << v;
    }
  }
}

TEST(Mirror, BackgroundIsNotMirrored) {
  const facet::Avatar& a = small_avatar();
  const facet::Camera cam = a.capture_camera(0);
  const std::vector<uint8_t> with = frame(a, {0.9f, 0.0f, 0.0f}, cam, true, true);
  const std::vector<uint8_t> head = frame(a, {0.9f, 0.0f, 0.0f}, cam, true, false);
  const std::vector<uint8_t> plain = frame(a, {0.9f, 0.0f, 0.0f}, cam, false, true);
  // Where neither frame draws the head, the mirrored frame shows the background as it is.
  const std::vector<uint8_t> plain_head = frame(a, {0.9f, 0.0f, 0.0f}, cam, false, false);
  long compared = 0;
  for (size_t i = 0; i + 2 < with.size(); i += 3) {
    const bool head_here = head[i] + head[i + 1] + head[i + 2] + plain_head[i] + plain_head[i + 1] + plain_head[i + 2] > 0;
    if (head_here) continue;
    ++compared;
    for (int c = 0; c < 3; ++c) ASSERT_EQ(with[i + c], plain[i + c]) << "pixel " << i / 3;
  }
  EXPECT_GT(compared, 1000);
}

TEST(Mirror, AssetsWithoutMirrorPairsAreNeverMirrored) {
  facet::format::Asset asset = small_asset();
  for (int32_t& id : asset.shape.landmark_ids) id = -1;
  for (int32_t& id : asset.rigid.landmark_ids) id = -1;
  facet::Avatar a;
  ASSERT_TRUE(facet::Avatar::create(asset, &a).ok());
  double n[3] = {7, 7, 7};
  EXPECT_FALSE(a.mirror_plane(n, nullptr));
  EXPECT_EQ(n[0], 7.0);
  const facet::Camera cam = a.capture_camera(0);
  facet::ViewBlend b;
  EXPECT_EQ(frame(a, {0.9f, 0.0f, 0.0f}, cam, true, true, &b), frame(a, {0.9f, 0.0f, 0.0f}, cam, false, true));
  EXPECT_EQ(b.mirrored, 0u);
}

TEST(Mirror, CApiOptionsMatchTheJobs) {
  const facet::Avatar& a = small_avatar();
  FacetAvatar* ca = nullptr;
  std::vector<uint8_t> glb;
  ASSERT_TRUE(facet::format::write_glb(small_asset(), &glb).ok());
  ASSERT_EQ(facet_avatar_load_bytes(glb.data(), glb.size(), &ca), FACET_OK);
  FacetWorkspace* ws = nullptr;
  ASSERT_EQ(facet_workspace_create(ca, &ws), FACET_OK);
  const std::vector<float> p = reference_parameters(a);
  const uint32_t K = a.shape_mode_count(), N = a.prototype_count();
  FacetCamera cam;
  ASSERT_EQ(facet_avatar_capture_camera(ca, 0, &cam), FACET_OK);
  const FacetPose pose = {0.9f, 0.0f, 0.0f};
  FacetFrameOptions o = facet_frame_options_default();
  EXPECT_EQ(o.draw_background, 1);
  EXPECT_EQ(o.draw_rigid, 1);
  EXPECT_EQ(o.mirror_far_side, 0);
  o.mirror_far_side = 1;
  o.draw_background = 0;
  std::vector<uint8_t> px(size_t{cam.width_px} * cam.height_px * 3, 0);
  ASSERT_EQ(facet_synthesize_with_options(ca, ws, p.data(), K, p.data() + K, N, &pose, &cam, &o, px.data(), px.size(), 3, 0),
            FACET_OK);
  EXPECT_EQ(px, frame(a, {0.9f, 0.0f, 0.0f}, a.capture_camera(0), true, false));
  double R[9], t[3];
  int mirrored = -1;
  ASSERT_EQ(facet_model_to_camera(ca, &pose, &cam, &o, R, t, &mirrored), FACET_OK);
  EXPECT_EQ(mirrored, 1);
  std::vector<float> screen(2 * size_t{a.vertex_count()});
  FacetEvaluateOutput out = {};
  out.screen_vertices = screen.data();
  out.screen_vertices_count = screen.size();
  ASSERT_EQ(facet_evaluate_with_options(ca, ws, p.data(), K, p.data() + K, N, &pose, &cam, &o, &out), FACET_OK);
  EXPECT_EQ(screen, geometry(a, {0.9f, 0.0f, 0.0f}, a.capture_camera(0), true).screen);
  EXPECT_EQ(facet_synthesize_with_options(ca, ws, p.data(), K, p.data() + K, N, &pose, &cam, nullptr, px.data(), px.size(), 3, 0),
            FACET_INVALID_ARGUMENT);
  // Options not made by facet_frame_options_default (a zeroed struct) are refused.
  FacetFrameOptions zero = {};
  EXPECT_EQ(facet_synthesize_with_options(ca, ws, p.data(), K, p.data() + K, N, &pose, &cam, &zero, px.data(), px.size(), 3, 0),
            FACET_INVALID_ARGUMENT);
  EXPECT_EQ(facet_evaluate_with_options(ca, ws, p.data(), K, p.data() + K, N, &pose, &cam, &zero, &out), FACET_INVALID_ARGUMENT);
  EXPECT_EQ(facet_model_to_camera(ca, &pose, &cam, &zero, R, t, &mirrored), FACET_INVALID_ARGUMENT);
  // The threshold and draw_rigid reach the jobs.
  FacetFrameOptions d = facet_frame_options_default();
  EXPECT_FLOAT_EQ(d.mirror_beyond_rad, facet::kMirrorBeyondRad);
  d.mirror_far_side = 1;
  const FacetPose half = {0.5f, 0.0f, 0.0f};
  ASSERT_EQ(facet_model_to_camera(ca, &half, &cam, &d, R, t, &mirrored), FACET_OK);
  EXPECT_EQ(mirrored, 0);
  d.mirror_beyond_rad = 0.4f;
  ASSERT_EQ(facet_model_to_camera(ca, &half, &cam, &d, R, t, &mirrored), FACET_OK);
  EXPECT_EQ(mirrored, 1);
  d.draw_rigid = 0;
  ASSERT_EQ(facet_synthesize_with_options(ca, ws, p.data(), K, p.data() + K, N, &half, &cam, &d, px.data(), px.size(), 3, 0),
            FACET_OK);
  EXPECT_EQ(px, frame(a, {0.5f, 0.0f, 0.0f}, a.capture_camera(0), true, true, nullptr, 0.4f, false));
  d.mirror_beyond_rad = 1.6f;
  EXPECT_EQ(facet_model_to_camera(ca, &half, &cam, &d, R, t, &mirrored), FACET_INVALID_ARGUMENT);
  EXPECT_EQ(facet_synthesize_with_options(ca, ws, p.data(), K, p.data() + K, N, &half, &cam, &d, px.data(), px.size(), 3, 0),
            FACET_INVALID_ARGUMENT);
  facet_workspace_release(ws);
  facet_avatar_release(ca);
}

}  // namespace
