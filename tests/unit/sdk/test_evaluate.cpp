// EvaluateJob: mean shape at zero parameters, projection, morph / texture weights, view blend,
// back-facing and occluded triangles, bad inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sdk_test_support.h"

namespace {

using facet_test::small_asset;
using facet_test::small_avatar;

struct EvalBuffers {
  std::vector<float> model, cam, screen, morph, tex;
  std::vector<uint8_t> visible;
  explicit EvalBuffers(const facet::Avatar& a)
      : model(3 * a.vertex_count()), cam(3 * a.vertex_count()), screen(2 * a.vertex_count()),
        morph(a.shape_mode_count()), tex(a.prototype_count()), visible(a.triangle_count()) {}
  void attach(facet::EvaluateJob& job) {
    job.model_vertices = model;
    job.camera_vertices = cam;
    job.screen_vertices = screen;
    job.morph_weights = morph;
    job.texture_weights = tex;
    job.triangle_visible = visible;
  }
};

TEST(Evaluate, ZeroParametersGiveTheMeanShapeProjectedOntoTheLayout) {
  const facet::Avatar& a = small_avatar();
  facet::Workspace ws(a);
  std::vector<float> s(a.shape_mode_count(), 0.0f), t(a.prototype_count(), 0.0f);
  t[0] = 1.0f;
  facet::EvaluateJob job;
  job.avatar = &a;
  job.shape = s;
  job.texture = t;
  job.camera = a.capture_camera(0);
  job.workspace = ws.bytes();
  EvalBuffers b(a);
  b.attach(job);
  facet::ViewBlend blend;
  job.view_blend = &blend;
  ASSERT_EQ(job.Run(), facet::Status::kOk) << job.error;
  const auto mean = a.mean_shape();
  for (size_t i = 0; i < mean.size; ++i) EXPECT_EQ(b.model[i], mean[i]);
  // The layout is the mean shape projected into view 0: origin + scale * layout vertex.
  const facet::LayoutInfo l = a.layout(0);
  const auto lv = a.layout_vertices(0);
  for (uint32_t i = 0; i < a.vertex_count(); ++i) {
    EXPECT_NEAR(b.screen[2 * i], l.origin_px[0] + l.scale * lv[2 * i], 2e-3);
    EXPECT_NEAR(b.screen[2 * i + 1], l.origin_px[1] + l.scale * lv[2 * i + 1], 2e-3);
  }
  EXPECT_NEAR(blend.rho[0], 1.0f, 1e-5);
  EXPECT_NEAR(blend.rho[1], 0.0f, 1e-5);
  // Every triangle of the frontal patch faces the frontal camera and nothing occludes it.
  for (uint8_t v : b.visible) EXPECT_EQ(v, 1);
}

TEST(Evaluate, ShapeMorphAndTextureWeights) {
  const facet::Avatar& a = small_avatar();
  facet::Workspace ws(a);
  std::vector<float> s = {0.7f, -1.2f, 0.3f, 2.0f}, t(a.prototype_count(), 0.0f);
  ASSERT_EQ(s.size(), a.shape_mode_count());
  t[1] = 3.0f;
  t[2] = 1.0f;
  t[3] = -5.0f;  // clamped to 0
  facet::EvaluateJob job;
  job.avatar = &a;
  job.shape = s;
  job.texture = t;
  job.pose = {0.1f, -0.05f, 0.02f};
  job.camera = a.capture_camera(0);
  job.workspace = ws.bytes();
  EvalBuffers b(a);
  b.attach(job);
  ASSERT_EQ(job.Run(), facet::Status::kOk) << job.error;
  EXPECT_EQ(b.morph, s);  // glTF morph weights are the coefficients
  EXPECT_FLOAT_EQ(b.tex[1], 0.75f);
  EXPECT_FLOAT_EQ(b.tex[2], 0.25f);
  EXPECT_FLOAT_EQ(b.tex[3], 0.0f);
  // Model vertices = mean + sum s_k sqrt(l_k) u_k (from the asset's unit modes).
  const auto& sh = small_asset().shape;
  for (size_t j = 0; j < 3 * size_t{sh.vertex_count}; j += 5) {
    double v = sh.mean[j];
    for (size_t k = 0; k < sh.mode_count; ++k) v += s[k] * std::sqrt(sh.eigenvalues[k]) * sh.modes[k * 3 * sh.vertex_count + j];
    EXPECT_NEAR(b.model[j], v, 1e-6);
  }
  // Camera space = R * (P * V) + t and the pixels are its pinhole projection.
  const facet::Camera c = a.capture_camera(0);
  for (uint32_t i = 0; i < a.vertex_count(); i += 3) {
    const float* X = &b.cam[3 * i];
    EXPECT_NEAR(b.screen[2 * i], c.fx_px * X[0] / X[2] + c.cx_px, 1e-3);
    EXPECT_NEAR(b.screen[2 * i + 1], c.fy_px * X[1] / X[2] + c.cy_px, 1e-3);
  }
}

TEST(Evaluate, ViewBlendFollowsTheViewingYaw) {
  const facet::Avatar& a = small_avatar();
  const float half = std::atan2(1.0f, 1.0f) * 0.5f;  // 22.5 degrees
  facet::ViewBlend b = facet::compute_view_blend(a, a.capture_camera(1), {});
  EXPECT_NEAR(b.rho[1], 1.0f, 1e-4);
  // Turning the head by -22.5 degrees in front of the frontal camera views it from half-way.
  b = facet::compute_view_blend(a, a.capture_camera(0), {-half, 0.0f, 0.0f});
  EXPECT_NEAR(b.rho[0], 0.5f, 1e-3);
  EXPECT_NEAR(b.rho[1], 0.5f, 1e-3);
  b = facet::compute_view_blend(a, a.capture_camera(0), {-4 * half, 0.0f, 0.0f});  // beyond view 1
  EXPECT_NEAR(b.rho[1], 1.0f, 1e-6);
  b = facet::compute_view_blend(a, a.capture_camera(0), {2 * half, 0.0f, 0.0f});  // the other side
  EXPECT_NEAR(b.rho[0], 1.0f, 1e-6);
}

TEST(Evaluate, BackFacingTrianglesAreHidden) {
  const facet::Avatar& a = small_avatar();
  facet::Workspace ws(a);
  std::vector<float> s(a.shape_mode_count(), 0.0f), t(a.prototype_count(), 1.0f);
  facet::EvaluateJob job;
  job.avatar = &a;
  job.shape = s;
  job.texture = t;
  job.pose = {3.14159f, 0.0f, 0.0f};  // facing away
  job.camera = a.capture_camera(0);
  job.workspace = ws.bytes();
  std::vector<uint8_t> visible(a.triangle_count(), 7);
  job.triangle_visible = visible;
  ASSERT_EQ(job.Run(), facet::Status::kOk);
  for (uint8_t v : visible) EXPECT_EQ(v, 0);
}

// A 4 x 2 vertex strip folded into a Z: cell 0 in front, cell 1 folded back (back-facing),
// cell 2 folded forward again behind cell 0, so cell 2 faces the camera but is occluded.
facet::format::Asset z_fold_asset() {
  facet::format::SyntheticAssetOptions o;
  o.grid_columns = 4;
  o.grid_rows = 2;
  o.mode_count = 2;
  o.prototype_count = 2;
  facet::format::Asset asset = facet::format::make_synthetic_asset(o);
  const float xs[4] = {-0.02f, 0.02f, -0.018f, 0.022f};
  const float zs[4] = {0.10f, 0.10f, 0.09f, 0.08f};
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 4; ++c) {
      float* v = &asset.shape.mean[3 * (r * 4 + c)];
      v[0] = xs[c];
      v[1] = r == 0 ? 0.02f : -0.02f;
      v[2] = zs[c];
    }
  }
  return asset;
}

TEST(Evaluate, TriangleBehindAnotherIsHidden) {
  facet::Avatar a;
  const facet::Error e = facet::Avatar::create(z_fold_asset(), &a);
  ASSERT_TRUE(e.ok()) << e.message;
  ASSERT_EQ(a.triangle_count(), 6u);  // cells 0, 1, 2 with two triangles each
  facet::Workspace ws(a);
  std::vector<float> s(a.shape_mode_count(), 0.0f), t(a.prototype_count(), 0.5f);
  facet::EvaluateJob job;
  job.avatar = &a;
  job.shape = s;
  job.texture = t;
  job.camera = a.capture_camera(0);
  job.workspace = ws.bytes();
  std::vector<uint8_t> visible(a.triangle_count());
  job.triangle_visible = visible;
  ASSERT_EQ(job.Run(), facet::Status::kOk);
  EXPECT_EQ(visible, (std::vector<uint8_t>{1, 1, 0, 0, 0, 0}));
  // Seen from behind the roles swap: cell 1 faces the camera, cells 0 and 2 do not.
  job.pose = {3.14159265f, 0.0f, 0.0f};
  ASSERT_EQ(job.Run(), facet::Status::kOk);
  EXPECT_EQ(visible, (std::vector<uint8_t>{0, 0, 1, 1, 0, 0}));
}

// The occlusion test bins centroids into a screen grid; it must hide exactly the triangles that the
// plain all-pairs test hides (centroid strictly inside a nearer front-facing triangle).
std::vector<uint8_t> pairwise_visibility(const facet::Avatar& a, const std::vector<float>& cam,
                                         const std::vector<float>& scr) {
  const auto tris = a.triangles();
  const uint32_t M = a.triangle_count();
  std::vector<uint8_t> front(M), visible(M);
  for (uint32_t t = 0; t < M; ++t) {
    const float* A = &cam[3 * tris[3 * t]];
    const float* B = &cam[3 * tris[3 * t + 1]];
    const float* C = &cam[3 * tris[3 * t + 2]];
    const float e1[3] = {B[0] - A[0], B[1] - A[1], B[2] - A[2]}, e2[3] = {C[0] - A[0], C[1] - A[1], C[2] - A[2]};
    const float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    front[t] = (n[0] * A[0] + n[1] * A[1] + n[2] * A[2] < 0.0f && A[2] > 1e-4f && B[2] > 1e-4f && C[2] > 1e-4f) ? 1 : 0;
  }
  for (uint32_t t = 0; t < M; ++t) {
    visible[t] = front[t];
    if (!front[t]) continue;
    const uint32_t* v = &tris[3 * t];
    const float px = (scr[2 * v[0]] + scr[2 * v[1]] + scr[2 * v[2]]) * (1.0f / 3.0f);
    const float py = (scr[2 * v[0] + 1] + scr[2 * v[1] + 1] + scr[2 * v[2] + 1]) * (1.0f / 3.0f);
    auto iz = [&cam](uint32_t i) { return 1.0f / cam[3 * i + 2]; };
    const float wz = (iz(v[0]) + iz(v[1]) + iz(v[2])) * (1.0f / 3.0f);
    for (uint32_t u = 0; u < M && visible[t]; ++u) {
      if (u == t || !front[u]) continue;
      const uint32_t* o = &tris[3 * u];
      const float ax = scr[2 * o[0]], ay = scr[2 * o[0] + 1], bx = scr[2 * o[1]], by = scr[2 * o[1] + 1];
      const float cx = scr[2 * o[2]], cy = scr[2 * o[2] + 1];
      const float area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
      if (std::fabs(area) < 1e-12f) continue;
      const float inv = 1.0f / area;
      const float w0 = ((bx - px) * (cy - py) - (by - py) * (cx - px)) * inv;
      const float w1 = ((cx - px) * (ay - py) - (cy - py) * (ax - px)) * inv;
      const float w2 = 1.0f - w0 - w1;
      if (w0 < 1e-4f || w1 < 1e-4f || w2 < 1e-4f) continue;
      const float wu = w0 * iz(o[0]) + w1 * iz(o[1]) + w2 * iz(o[2]);
      if (wu > wz * (1.0f + 1e-5f)) visible[t] = 0;
    }
  }
  return visible;
}

TEST(Evaluate, GridOcclusionEqualsThePairwiseTest) {
  facet::format::SyntheticAssetOptions o = facet_test::small_options();
  o.grid_columns = 13;
  o.grid_rows = 9;
  facet::Avatar a;
  ASSERT_TRUE(facet::Avatar::create(facet::format::make_synthetic_asset(o), &a).ok());
  facet::Workspace ws(a);
  std::vector<float> s(a.shape_mode_count(), 0.0f), t(a.prototype_count(), 1.0f);
  std::vector<float> cam(3 * a.vertex_count()), scr(2 * a.vertex_count());
  std::vector<uint8_t> visible(a.triangle_count());
  int hidden_total = 0, checked = 0;
  for (int i = 0; i < 24; ++i) {
    for (uint32_t k = 0; k < s.size(); ++k) s[k] = 1.5f * std::sin(0.7f * static_cast<float>(i + 3 * k));
    facet::EvaluateJob job;
    job.avatar = &a;
    job.shape = s;
    job.texture = t;
    // Yaw far past the capture views folds the patch over itself.
    job.pose = {-1.4f + 0.12f * static_cast<float>(i), 0.3f * std::sin(static_cast<float>(i)), 0.1f};
    job.camera = a.capture_camera(static_cast<uint32_t>(i) % 2);
    job.workspace = ws.bytes();
    job.camera_vertices = cam;
    job.screen_vertices = scr;
    job.triangle_visible = visible;
    ASSERT_EQ(job.Run(), facet::Status::kOk);
    EXPECT_EQ(visible, pairwise_visibility(a, cam, scr)) << "pose " << i;
    for (size_t k = 0; k < visible.size(); ++k) hidden_total += !visible[k];
    ++checked;
  }
  EXPECT_EQ(checked, 24);
  EXPECT_GT(hidden_total, 0);
}

TEST(Evaluate, BadInputsReturnTheRightStatus) {
  const facet::Avatar& a = small_avatar();
  facet::Workspace ws(a);
  std::vector<float> s(a.shape_mode_count(), 0.0f), t(a.prototype_count(), 1.0f);
  auto make = [&] {
    facet::EvaluateJob job;
    job.avatar = &a;
    job.shape = s;
    job.texture = t;
    job.camera = a.capture_camera(0);
    job.workspace = ws.bytes();
    return job;
  };
  facet::EvaluateJob job = make();
  EXPECT_EQ(job.Validate(), facet::Status::kOk);
  job.avatar = nullptr;
  EXPECT_EQ(job.Run(), facet::Status::kInvalidArgument);
  job = make();
  job.shape = facet::Span<const float>(s.data(), s.size() - 1);
  EXPECT_EQ(job.Run(), facet::Status::kBufferSize);
  EXPECT_STRNE(job.error, "");
  job = make();
  std::vector<float> nan_s = s;
  nan_s[1] = NAN;
  job.shape = nan_s;
  EXPECT_EQ(job.Run(), facet::Status::kNonFinite);
  job = make();
  job.pose.pitch_rad = INFINITY;
  EXPECT_EQ(job.Run(), facet::Status::kNonFinite);
  job = make();
  job.camera.fx_px = 0;
  EXPECT_EQ(job.Run(), facet::Status::kInvalidArgument);
  job = make();
  job.workspace = facet::Span<std::byte>(ws.bytes().data, ws.bytes().size - 1);
  EXPECT_EQ(job.Run(), facet::Status::kWorkspaceTooSmall);
  job = make();
  std::vector<float> wrong(3 * a.vertex_count() + 3);
  job.model_vertices = wrong;
  EXPECT_EQ(job.Run(), facet::Status::kBufferSize);
  job = make();
  std::vector<uint8_t> vis(a.triangle_count() - 1);
  job.triangle_visible = vis;
  EXPECT_EQ(job.Run(), facet::Status::kBufferSize);
}

}  // namespace
