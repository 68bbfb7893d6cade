// SynthesizeJob: the reference view reproduces the reference prototype, occlusion by depth order,
// RGB / RGBA / stride agreement, view mixing, bad inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "facet/format/image_codec.h"
#include "sdk_test_support.h"

namespace {

using facet_test::reference_parameters;
using facet_test::small_avatar;
using facet_test::synthesize;

// Float bilinear sample (texel centres at i + 0.5, clamped), channel c.
double sample(const facet::ImageView& img, double u, double v, int c) {
  const double x = std::clamp(u - 0.5, 0.0, img.width_px - 1.0), y = std::clamp(v - 0.5, 0.0, img.height_px - 1.0);
  const int x0 = std::min(static_cast<int>(x), static_cast<int>(img.width_px) - 2);
  const int y0 = std::min(static_cast<int>(y), static_cast<int>(img.height_px) - 2);
  const double fx = x - x0, fy = y - y0;
  auto px = [&](int xx, int yy) { return static_cast<double>(img.pixels[(size_t(yy) * img.width_px + xx) * img.channels + c]); };
  return (1 - fy) * ((1 - fx) * px(x0, y0) + fx * px(x0 + 1, y0)) + fy * ((1 - fx) * px(x0, y0 + 1) + fx * px(x0 + 1, y0 + 1));
}


TEST(Synthesize, ReferenceViewReproducesTheReferencePrototype) {
  const facet::Avatar& a = small_avatar();
  const facet::Camera cam = a.capture_camera(0);
  const std::vector<float> p = reference_parameters(a);
  const std::vector<uint8_t> out = synthesize(a, p, {}, cam, 3, false, false);
  const facet::ImageView proto = a.prototype_image(0, a.reference_prototype());
  const facet::ImageView mask = a.mask_image(0);
  const facet::LayoutInfo l = a.layout(0);
  double se = 0;
  size_t n = 0;
  for (uint32_t y = 0; y < cam.height_px; ++y) {
    for (uint32_t x = 0; x < cam.width_px; ++x) {
      // Capture pixel -> layout pixel: (p - origin) / scale (the reference shape is the mean here).
      const double u = (x + 0.5 - l.origin_px[0]) / l.scale, v = (y + 0.5 - l.origin_px[1]) / l.scale;
      if (u < 1 || v < 1 || u > l.width_px - 1 || v > l.height_px - 1) continue;
      if (sample(mask, u, v, 0) < 254.5) continue;  // the covered (fully opaque) region
      for (int c = 0; c < 3; ++c) {
        const double d = out[(size_t(y) * cam.width_px + x) * 3 + c] - sample(proto, u, v, c);
        se += d * d;
      }
      ++n;
    }
  }
  ASSERT_GT(n, 1000u);
  const double mse = se / (3.0 * n);
  const double psnr = 10.0 * std::log10(255.0 * 255.0 / std::max(mse, 1e-12));
  EXPECT_GE(psnr, 40.0) << "mse " << mse << " over " << n << " pixels";
}

TEST(Synthesize, RgbRgbaAndStrideAgree) {
  const facet::Avatar& a = small_avatar();
  const facet::Camera cam = a.capture_camera(0);
  std::vector<float> p = reference_parameters(a);
  p[a.shape_mode_count() + 1] = 0.5f;  // a blend of two prototypes
  p[0] = 0.8f;
  const facet::Pose pose{-0.2f, 0.05f, 0.0f};
  const std::vector<uint8_t> rgb = synthesize(a, p, pose, cam, 3, true, true);
  const std::vector<uint8_t> rgba = synthesize(a, p, pose, cam, 4, true, true);
  const size_t stride = cam.width_px * 3 + 13;
  const std::vector<uint8_t> padded = synthesize(a, p, pose, cam, 3, true, true, stride, 77);
  for (uint32_t y = 0; y < cam.height_px; ++y) {
    for (uint32_t x = 0; x < cam.width_px; ++x) {
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(rgb[(y * cam.width_px + x) * 3 + c], rgba[(y * cam.width_px + x) * 4 + c]);
        ASSERT_EQ(rgb[(y * cam.width_px + x) * 3 + c], padded[y * stride + x * 3 + c]);
      }
      ASSERT_EQ(rgba[(y * cam.width_px + x) * 4 + 3], 255);
    }
    if (y + 1 < cam.height_px) {
      for (size_t k = cam.width_px * 3; k < stride; ++k) ASSERT_EQ(padded[y * stride + k], 77);  // padding untouched
    }
  }
}

TEST(Synthesize, BackgroundIsTheReferenceFrameAndTheFaceIsDrawnOverIt) {
  const facet::Avatar& a = small_avatar();
  const facet::Camera cam = a.capture_camera(0);
  const std::vector<float> p = reference_parameters(a);
  const std::vector<uint8_t> bg_only = synthesize(a, p, {}, cam, 3, true, false, 0, 0);
  const facet::ImageView ref = a.reference_frame(0);
  // Same size as the camera: the background is the reference frame itself. The face is drawn on
  // top, so compare a corner far from it.
  for (uint32_t x = 0; x < 10; ++x)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(bg_only[x * 3 + c], ref.pixels[x * 3 + c]);
  // Without background and rigid part, pixels away from the face keep the caller's values.
  const std::vector<uint8_t> face_only = synthesize(a, p, {}, cam, 3, false, false, 0, 9);
  EXPECT_EQ(face_only[0], 9);
  size_t changed = 0;
  for (uint8_t v : face_only) changed += v != 9;
  EXPECT_GT(changed, 3000u);
}

// With background frames (the set without the subject), the background is the background frame of
// the view nearer the camera, and the reference frame still textures the rigid part.
TEST(Synthesize, BackgroundFrameReplacesTheReferenceFrameAsTheBackground) {
  facet::format::SyntheticAssetOptions o = facet_test::small_options();
  o.background_frames = true;
  facet::Avatar a;
  ASSERT_TRUE(facet::Avatar::create(facet::format::make_synthetic_asset(o), &a).ok());
  ASSERT_TRUE(a.has_background_frames());
  EXPECT_FALSE(small_avatar().has_background_frames());
  const facet::ImageView bg = a.background_frame(0), ref = a.reference_frame(0);
  ASSERT_NE(bg.pixels, ref.pixels);
  // Same pixels as the reference frame where it shows the set, different ones where the head is.
  size_t differ = 0;
  for (size_t i = 0; i < size_t{bg.width_px} * bg.height_px * 3; ++i) differ += bg.pixels[i] != ref.pixels[i];
  EXPECT_GT(differ, 1000u);
  EXPECT_EQ(std::memcmp(bg.pixels, ref.pixels, 30), 0);
  const facet::Camera cam = a.capture_camera(0);
  const std::vector<float> p = reference_parameters(a);
  const std::vector<uint8_t> bg_only = synthesize(a, p, {}, cam, 3, true, false, 0, 0);
  for (size_t i = 0; i < bg_only.size(); ++i) {
    // Away from the face (drawn on top), the output is the background frame.
    const size_t x = (i / 3) % cam.width_px, y = (i / 3) / cam.width_px;
    if (x < 20 || y < 10) {
      ASSERT_EQ(bg_only[i], bg.pixels[i]) << "pixel " << x << ", " << y;
    }
  }
  // The rigid part is drawn from the reference frame: with it, the head is back.
  const std::vector<uint8_t> with_rigid = synthesize(a, p, {}, cam, 3, true, true, 0, 0);
  const std::vector<uint8_t> before = synthesize(small_avatar(), p, {}, cam, 3, true, true, 0, 0);
  size_t same_head = 0, head = 0;
  for (size_t i = 0; i < with_rigid.size(); ++i)
    if (bg.pixels[i] != ref.pixels[i]) head++, same_head += with_rigid[i] == before[i];
  EXPECT_GT(same_head, head * 9 / 10);
}

// A background frame is a picture taken by one capture camera, so it belongs to the camera, not to
// the head: a fixed camera keeps its own background while the head turns past the middle between
// the views (where rho favours the other view for the head).
TEST(Synthesize, BackgroundFollowsTheCameraNotTheHead) {
  facet::format::SyntheticAssetOptions o = facet_test::small_options();
  o.background_frames = true;
  facet::format::Asset asset = facet::format::make_synthetic_asset(o);
  // View 1's background frame made a plain magenta, so that the two cannot be taken for each other.
  facet::format::Image& other = asset.views[1].background_frame;
  const std::vector<uint8_t> magenta = [&] {
    std::vector<uint8_t> v(size_t{other.width_px} * other.height_px * 3);
    for (size_t i = 0; i < v.size(); i += 3) v[i] = 250, v[i + 1] = 0, v[i + 2] = 250;
    return v;
  }();
  other.mime_type = "image/png";
  ASSERT_TRUE(facet::format::encode_png(magenta.data(), other.width_px, other.height_px, 3, &other.encoded).ok());
  facet::Avatar a;
  const facet::Error made = facet::Avatar::create(asset, &a);
  ASSERT_TRUE(made.ok()) << made.message;
  const facet::Camera cam0 = a.capture_camera(0), cam1 = a.capture_camera(1);
  const facet::ViewBlend still = facet::compute_view_blend(a, cam0, {});
  const float span = still.capture_yaw_rad[1] - still.capture_yaw_rad[0];
  ASSERT_GT(std::fabs(span), 0.1f);
  // The head turned by three quarters of the way between the views, in whichever direction
  // brings camera 0's view of it towards view 1.
  facet::Pose turned{0.75f * span, 0.0f, 0.0f};
  if (facet::compute_view_blend(a, cam0, turned).rho[1] < 0.5f) turned.yaw_rad = -turned.yaw_rad;
  const facet::ViewBlend b0 = facet::compute_view_blend(a, cam0, turned);
  EXPECT_GT(b0.rho[1], b0.rho[0]);
  EXPECT_EQ(b0.background_view, 0u);
  EXPECT_EQ(still.background_view, 0u);
  EXPECT_EQ(facet::compute_view_blend(a, cam1, {}).background_view, 1u);
  const facet::Pose back{-turned.yaw_rad, 0.0f, 0.0f};
  const facet::ViewBlend b1 = facet::compute_view_blend(a, cam1, back);
  EXPECT_GT(b1.rho[0], b1.rho[1]);
  EXPECT_EQ(b1.background_view, 1u);

  // The frame draws camera 0's background frame, not view 1's, away from the face.
  const std::vector<float> p = reference_parameters(a);
  const std::vector<uint8_t> px = synthesize(a, p, turned, cam0, 3, true, false, 0, 0);
  const facet::ImageView bg0 = a.background_frame(0), bg1 = a.background_frame(1);
  ASSERT_EQ(bg0.width_px, cam0.width_px);
  ASSERT_EQ(bg0.height_px, cam0.height_px);
  ASSERT_EQ(bg1.pixels[0], 250);
  size_t checked = 0;
  for (size_t i = 0; i < px.size(); ++i) {
    const size_t x = (i / 3) % cam0.width_px, y = (i / 3) / cam0.width_px;
    if (x >= 20 && y >= 10) continue;
    ASSERT_EQ(px[i], bg0.pixels[i]) << "pixel " << x << ", " << y;
    ++checked;
  }
  EXPECT_GT(checked, 1000u);
  // And camera 1 draws its own (magenta) background frame, also with the head turned back.
  const std::vector<uint8_t> px1 = synthesize(a, p, back, cam1, 3, true, false, 0, 0);
  EXPECT_EQ(px1[0], 250);
  EXPECT_EQ(px1[1], 0);
  EXPECT_EQ(px1[2], 250);
}

// Each view's weight for a rigid triangle is the share of the triangle's texels that show the
// subject there (differ from the background frame), over 0.9: 255 for an asset without background
// frames. Weighted by rho times these, the capture views draw what they drew, and between them a
// view that shows the set under a triangle gives way to the other.
TEST(Synthesize, RigidViewWeightsComeFromTheBackgroundFrames) {
  const facet::Avatar& plain_small = small_avatar();
  for (uint32_t v = 0; v < 2; ++v) {
    const facet::Span<const uint8_t> w = plain_small.rigid_triangle_view_weight(v);
    ASSERT_EQ(w.size, plain_small.rigid_triangle_count());
    for (size_t t = 0; t < w.size; ++t) ASSERT_EQ(w[t], 255) << "view " << v << " triangle " << t;
  }
  EXPECT_EQ(plain_small.rigid_triangle_view_weight(2).size, 0u);

  facet::format::SyntheticAssetOptions o = facet_test::small_options();
  o.background_frames = true;
  facet::format::Asset asset = facet::format::make_synthetic_asset(o);
  facet::Avatar plain;
  ASSERT_TRUE(facet::Avatar::create(asset, &plain).ok());
  // View 1's background frame made its reference frame: every texel of view 1 shows "the set".
  asset.views[1].background_frame = asset.views[1].reference_frame;
  facet::Avatar onset;
  const facet::Error made = facet::Avatar::create(asset, &onset);
  ASSERT_TRUE(made.ok()) << made.message;
  // Every triangle view 1 textures now weighs 0 there (255 only if it has no texel to tell by);
  // view 0 keeps its weights.
  const facet::Span<const uint8_t> in1 = onset.rigid_triangle_in_view(1), w1 = onset.rigid_triangle_view_weight(1);
  const facet::Span<const uint8_t> w0 = onset.rigid_triangle_view_weight(0);
  size_t zero1 = 0, full0 = 0;
  for (size_t t = 0; t < w1.size; ++t) {
    if (in1[t]) {
      EXPECT_TRUE(w1[t] == 0 || w1[t] == 255) << "triangle " << t << ": " << int{w1[t]};
      zero1 += w1[t] == 0;
    }
    EXPECT_EQ(w0[t], plain.rigid_triangle_view_weight(0)[t]) << "triangle " << t;
    full0 += w0[t] == 255;
  }
  EXPECT_GT(zero1, 10u);
  EXPECT_GT(full0, 10u);

  // The capture views draw exactly what they drew; between the views the rigid part changes.
  const std::vector<float> p = reference_parameters(plain);
  for (uint32_t v = 0; v < 2; ++v) {
    const facet::Camera cam = plain.capture_camera(v);
    EXPECT_EQ(synthesize(onset, p, {}, cam, 3, false, true), synthesize(plain, p, {}, cam, 3, false, true)) << "view " << v;
  }
  const facet::Camera cam0 = plain.capture_camera(0);
  const facet::ViewBlend still = facet::compute_view_blend(plain, cam0, {});
  facet::Pose between{0.5f * (still.capture_yaw_rad[1] - still.capture_yaw_rad[0]), 0.0f, 0.0f};
  if (facet::compute_view_blend(plain, cam0, between).rho[1] < 0.25f) between.yaw_rad = -between.yaw_rad;
  const facet::ViewBlend mid = facet::compute_view_blend(plain, cam0, between);
  ASSERT_GT(mid.rho[1], 0.25f);
  ASSERT_GT(mid.rho[0], 0.25f);
  EXPECT_NE(synthesize(onset, p, between, cam0, 3, false, true), synthesize(plain, p, between, cam0, 3, false, true));
}

// At any output size the background is the nearest resampling of the reference frame: source
// column floor((2x + 1) rw / (2 W)), row likewise, in RGB and RGBA, for downscales that take the
// vector path and ones that do not, upscales, and odd sizes. Pixels the face touches are skipped
// (found as those that differ between two fills of a face-only frame).
TEST(Synthesize, BackgroundIsTheNearestResamplingAtAnySize) {
  const facet::Avatar& a = small_avatar();
  const facet::Camera capture = a.capture_camera(0);
  const std::vector<float> p = reference_parameters(a);
  const facet::ImageView ref = a.reference_frame(0);
  const double scales[][2] = {{0.8, 0.8}, {0.77, 0.9}, {0.5, 0.5}, {0.41, 0.63}, {1.7, 1.3}, {1.0, 0.5}, {3.1, 2.9}};
  for (const auto& sc : scales) {
    facet::Camera cam = capture;
    cam.width_px = static_cast<uint32_t>(std::lround(capture.width_px * sc[0])) | 1u;  // odd widths
    cam.height_px = static_cast<uint32_t>(std::lround(capture.height_px * sc[1]));
    const double sx = double(cam.width_px) / capture.width_px, sy = double(cam.height_px) / capture.height_px;
    cam.fx_px *= sx, cam.cx_px *= sx, cam.fy_px *= sy, cam.cy_px *= sy;
    const std::vector<uint8_t> fill_a = synthesize(a, p, {}, cam, 3, false, false, 0, 9);
    const std::vector<uint8_t> fill_b = synthesize(a, p, {}, cam, 3, false, false, 0, 200);
    for (uint32_t channels : {3u, 4u}) {
      const std::vector<uint8_t> out = synthesize(a, p, {}, cam, channels, true, false, 0, 0);
      size_t checked = 0, wrong = 0;
      for (uint32_t y = 0; y < cam.height_px; ++y) {
        const uint32_t ry = static_cast<uint32_t>((uint64_t{2} * y + 1) * ref.height_px / (uint64_t{2} * cam.height_px));
        for (uint32_t x = 0; x < cam.width_px; ++x) {
          const size_t i3 = (size_t{y} * cam.width_px + x) * 3;
          if (fill_a[i3] != 9 || fill_b[i3] != 200) continue;   // the face drew here
          const uint32_t rx = static_cast<uint32_t>((uint64_t{2} * x + 1) * ref.width_px / (uint64_t{2} * cam.width_px));
          const uint8_t* want = ref.pixels + (size_t{ry} * ref.width_px + rx) * 3;
          const uint8_t* got = out.data() + (size_t{y} * cam.width_px + x) * channels;
          wrong += got[0] != want[0] || got[1] != want[1] || got[2] != want[2] || (channels == 4 && got[3] != 255);
          ++checked;
        }
      }
      EXPECT_GT(checked, size_t{cam.width_px} * cam.height_px / 2) << cam.width_px << "x" << cam.height_px;
      EXPECT_EQ(wrong, 0u) << cam.width_px << "x" << cam.height_px << " channels " << channels;
    }
  }
}

// The blend of the prototypes (eq. 15) is linear in the texture weights, and so are the warp and the
// compositing over black: a frame synthesized with weights w is, to the rounding of its steps, the
// w-weighted sum of the frames of the single prototypes. Odd and even numbers of prototypes, since
// the blend kernel takes them two at a time.
TEST(Synthesize, BlendedFrameIsTheWeightedSumOfThePrototypeFrames) {
  const facet::Avatar& a = small_avatar();
  const facet::Camera cam = a.capture_camera(0);
  const uint32_t K = a.shape_mode_count(), N = a.prototype_count();
  ASSERT_GE(N, 6u);
  std::vector<float> p = reference_parameters(a);
  const facet::Pose pose{-0.2f, 0.05f, 0.0f};
  std::vector<std::vector<uint8_t>> single(N);
  for (uint32_t i = 0; i < N; ++i) {
    std::fill(p.begin() + K, p.end(), 0.0f);
    p[K + i] = 1.0f;
    single[i] = synthesize(a, p, pose, cam, 3, false, false);
  }
  // The test means something only if the prototypes' frames differ.
  int spread = 0;
  for (size_t k = 0; k < single[0].size(); ++k) spread = std::max(spread, std::abs(single[0][k] - single[N - 1][k]));
  EXPECT_GT(spread, 40);
  const std::vector<std::vector<float>> weight_sets = {
      {0.6f, 0.4f}, {0.5f, 0.3f, 0.2f}, {0.3f, 0.25f, 0.2f, 0.15f, 0.1f}, {0.25f, 0.2f, 0.2f, 0.15f, 0.1f, 0.1f}};
  for (const std::vector<float>& w : weight_sets) {
    std::fill(p.begin() + K, p.end(), 0.0f);
    for (size_t i = 0; i < w.size(); ++i) p[K + N - 1 - i] = w[i];  // the last prototypes, not the first ones
    const std::vector<uint8_t> px = synthesize(a, p, pose, cam, 3, false, false);
    int worst = 0;
    double sum = 0;
    size_t drawn = 0;
    for (size_t k = 0; k < px.size(); ++k) {
      double expect = 0;
      for (size_t i = 0; i < w.size(); ++i) expect += w[i] * single[N - 1 - i][k];
      if (expect == 0 && px[k] == 0) continue;
      const double e = std::fabs(px[k] - expect);
      worst = std::max(worst, static_cast<int>(std::ceil(e - 1e-9)));
      sum += e;
      ++drawn;
    }
    ASSERT_GT(drawn, 1000u) << w.size() << " prototypes";
    EXPECT_LE(worst, 2) << w.size() << " prototypes";
    EXPECT_LT(sum / drawn, 0.5) << w.size() << " prototypes";
  }
}

TEST(Synthesize, NovelPosesBetweenTheViewsUseBoth) {
  const facet::Avatar& a = small_avatar();
  const facet::Camera cam = a.capture_camera(0);
  const std::vector<float> p = reference_parameters(a);
  facet::Workspace ws(a);
  std::vector<uint8_t> px(size_t{cam.width_px} * cam.height_px * 3);
  facet::SynthesizeJob job;
  job.avatar = &a;
  job.shape = facet::Span<const float>(p.data(), a.shape_mode_count());
  job.texture = facet::Span<const float>(p.data() + a.shape_mode_count(), a.prototype_count());
  job.pose = {-0.39f, 0.0f, 0.0f};
  job.camera = cam;
  job.workspace = ws.bytes();
  job.pixels = px;
  facet::ViewBlend blend;
  job.view_blend = &blend;
  ASSERT_EQ(job.Run(), facet::Status::kOk) << job.error;
  EXPECT_GT(blend.rho[0], 0.3f);
  EXPECT_GT(blend.rho[1], 0.3f);
  // Rendering is deterministic (same job, same pixels).
  const std::vector<uint8_t> a0 = synthesize(a, p, {-0.39f, 0.0f, 0.0f}, cam, 3, true, true);
  EXPECT_EQ(px, a0);  // deterministic
}

TEST(Synthesize, RigidTrianglesTakeTheirTextureOnlyFromTheViewsThatSeeThem) {
  // The synthetic rigid part is an ellipsoid cap round the head: its back faces away from the
  // frontal camera, its front faces it.
  const facet::Avatar& a = small_avatar();
  const facet::Span<const uint8_t> in0 = a.rigid_triangle_in_view(0);
  ASSERT_EQ(in0.size, a.rigid_triangle_count());
  size_t seen = 0;
  for (size_t t = 0; t < in0.size; ++t) seen += in0[t];
  EXPECT_GT(seen, 0u);
  EXPECT_LT(seen, in0.size);
  EXPECT_EQ(a.rigid_triangle_in_view(2).size, 0u);

  // Of the triangles that face the frontal camera, texture coordinates outside [0, 1] in view 1
  // take every one out of view 1: then what they are does not matter, and at a pose between the
  // views the rigid part differs from the two-view blend of the asset as it was, but not at the
  // frontal view (rho = (1, 0)).
  auto without_view1 = [&in0](float uv) {
    facet::format::Asset asset = facet_test::small_asset();
    std::vector<uint32_t> kept;
    for (size_t t = 0; t < in0.size; ++t)
      if (in0[t]) kept.insert(kept.end(), asset.rigid.triangles.begin() + 3 * t, asset.rigid.triangles.begin() + 3 * t + 3);
    asset.rigid.triangles = kept;
    for (float& x : asset.rigid.uv1) x = uv;
    facet::Avatar out;
    EXPECT_TRUE(facet::Avatar::create(asset, &out).ok());
    return out;
  };
  const facet::Avatar b = without_view1(-1.0f), c = without_view1(2.5f), kept = without_view1(0.5f);
  for (size_t t = 0; t < b.rigid_triangle_in_view(1).size; ++t) EXPECT_EQ(b.rigid_triangle_in_view(1)[t], 0);
  const std::vector<float> p = reference_parameters(a);
  const facet::Camera cam = a.capture_camera(0);
  const facet::Pose between{-0.39f, 0.0f, 0.0f};
  EXPECT_EQ(synthesize(b, p, between, cam, 3, true, true), synthesize(c, p, between, cam, 3, true, true));
  EXPECT_NE(synthesize(kept, p, between, cam, 3, true, true), synthesize(b, p, between, cam, 3, true, true));
  EXPECT_EQ(synthesize(kept, p, {}, cam, 3, true, true), synthesize(b, p, {}, cam, 3, true, true));
}

// The small asset with its reference frames replaced by px(view, x, y, rgb).
template <class Fn>
facet::format::Asset with_reference_frames(Fn&& px) {
  facet::format::Asset asset = facet_test::small_asset();
  for (uint32_t v = 0; v < 2; ++v) {
    const uint32_t w = asset.cameras[v].image_width_px, h = asset.cameras[v].image_height_px;
    std::vector<uint8_t> img(size_t{w} * h * 3);
    for (uint32_t y = 0; y < h; ++y)
      for (uint32_t x = 0; x < w; ++x) px(v, x, y, &img[(size_t{y} * w + x) * 3]);
    EXPECT_TRUE(facet::format::encode_png(img.data(), w, h, 3, &asset.views[v].reference_frame.encoded).ok());
  }
  return asset;
}

// Pixels of a frame at `pose` that the rigid part draws and the face does not touch: drawn (the
// same over two fills) in frames with the rigid part, untouched (the fill) in face-only frames.
std::vector<uint8_t> rigid_only_pixels(const facet::Avatar& a, facet::Pose pose) {
  const facet::Camera cam = a.capture_camera(0);
  const std::vector<float> p = reference_parameters(a);
  const auto r0 = synthesize(a, p, pose, cam, 3, false, true, 0, 0), r1 = synthesize(a, p, pose, cam, 3, false, true, 0, 255);
  const auto f0 = synthesize(a, p, pose, cam, 3, false, false, 0, 0), f1 = synthesize(a, p, pose, cam, 3, false, false, 0, 255);
  std::vector<uint8_t> mask(size_t{cam.width_px} * cam.height_px, 0);
  for (size_t i = 0; i < mask.size(); ++i) {
    bool drawn = true, face = false;
    for (int c = 0; c < 3; ++c)
      drawn = drawn && r0[3 * i + c] == r1[3 * i + c], face = face || f0[3 * i + c] != 0 || f1[3 * i + c] != 255;
    mask[i] = drawn && !face;
  }
  return mask;
}

// Where both views texture a rigid triangle, its pixels mix the two reference frames by rho (the
// SDK blends them once per frame, in the dominant view's frame, and samples that): with frames of
// one colour each, every rigid pixel is exactly one view's colour or the mix, on either side of
// the middle between the views.
TEST(Synthesize, RigidPartMixesTheViewsByRhoOnEitherSideOfTheMiddle) {
  const uint8_t colour[2][3] = {{200, 40, 10}, {10, 60, 230}};
  facet::Avatar a;
  ASSERT_TRUE(facet::Avatar::create(with_reference_frames([&](uint32_t v, uint32_t, uint32_t, uint8_t* rgb) {
                                      std::memcpy(rgb, colour[v], 3);
                                    }),
                                    &a)
                  .ok());
  const facet::Camera cam = a.capture_camera(0);
  for (const float yaw : {-0.25f, -0.55f}) {
    const facet::ViewBlend blend = facet::compute_view_blend(a, cam, {yaw, 0.0f, 0.0f});
    const uint32_t q1 = static_cast<uint32_t>(std::lround(blend.rho[1] / (blend.rho[0] + blend.rho[1]) * 256.0f));
    ASSERT_GT(q1, 0u);
    ASSERT_LT(q1, 256u);
    uint8_t mix[3];
    for (int c = 0; c < 3; ++c) mix[c] = static_cast<uint8_t>((colour[0][c] * (256 - q1) + colour[1][c] * q1 + 128) >> 8);
    const std::vector<uint8_t> only = rigid_only_pixels(a, {yaw, 0.0f, 0.0f});
    const std::vector<uint8_t> px = synthesize(a, reference_parameters(a), {yaw, 0.0f, 0.0f}, cam, 3, false, true);
    size_t mixed = 0, single = 0, other = 0;
    for (size_t i = 0; i < only.size(); ++i) {
      if (!only[i]) continue;
      const uint8_t* o = &px[3 * i];
      if (std::memcmp(o, mix, 3) == 0) ++mixed;
      else if (std::memcmp(o, colour[0], 3) == 0 || std::memcmp(o, colour[1], 3) == 0) ++single;
      else ++other;
    }
    EXPECT_GT(mixed, 1000u) << "yaw " << yaw << " q1 " << q1;
    EXPECT_EQ(other, 0u) << "yaw " << yaw << " (" << mixed << " mixed, " << single << " one view)";
  }
  // The two sides: view 1 dominant at -0.25, view 2 at -0.55.
  EXPECT_LT(facet::compute_view_blend(a, cam, {-0.25f, 0.0f, 0.0f}).rho[1], 0.5f);
  EXPECT_GT(facet::compute_view_blend(a, cam, {-0.55f, 0.0f, 0.0f}).rho[1], 0.5f);
}

// The same with view `scaled`'s camera and frames at another size (the canvases are the size of
// their own view's frame): every rigid pixel is still one view's colour or the exact mix.
TEST(Synthesize, RigidPartMixesTheViewsWhenTheirFramesDifferInSize) {
  const uint8_t colour[2][3] = {{200, 40, 10}, {10, 60, 230}};
  for (const double scale : {0.75, 1.6}) {
    for (int scaled = 0; scaled < 2; ++scaled) {
      facet::format::Asset asset = with_reference_frames([&](uint32_t v, uint32_t, uint32_t, uint8_t* rgb) {
        std::memcpy(rgb, colour[v], 3);
      });
      facet::format::Camera& c = asset.cameras[static_cast<size_t>(scaled)];
      const uint32_t w = static_cast<uint32_t>(c.image_width_px * scale), h = static_cast<uint32_t>(c.image_height_px * scale);
      c.fx_px *= double(w) / c.image_width_px, c.cx_px *= double(w) / c.image_width_px;
      c.fy_px *= double(h) / c.image_height_px, c.cy_px *= double(h) / c.image_height_px;
      c.image_width_px = w, c.image_height_px = h;
      facet::format::Image& ref = asset.views[static_cast<size_t>(scaled)].reference_frame;
      std::vector<uint8_t> px(size_t{w} * h * 3);
      for (size_t i = 0; i < px.size(); i += 3) std::memcpy(&px[i], colour[scaled], 3);
      ASSERT_TRUE(facet::format::encode_png(px.data(), w, h, 3, &ref.encoded).ok());
      ref.width_px = w, ref.height_px = h;
      facet::Avatar a;
      const facet::Error e = facet::Avatar::create(asset, &a);
      ASSERT_TRUE(e.ok()) << e.message;
      for (const float yaw : {-0.25f, -0.55f}) {
        const facet::Camera cam = a.capture_camera(0);
        const facet::ViewBlend blend = facet::compute_view_blend(a, cam, {yaw, 0.0f, 0.0f});
        const uint32_t q1 = static_cast<uint32_t>(std::lround(blend.rho[1] / (blend.rho[0] + blend.rho[1]) * 256.0f));
        uint8_t mix[3];
        for (int ch = 0; ch < 3; ++ch) mix[ch] = static_cast<uint8_t>((colour[0][ch] * (256 - q1) + colour[1][ch] * q1 + 128) >> 8);
        const std::vector<uint8_t> only = rigid_only_pixels(a, {yaw, 0.0f, 0.0f});
        const std::vector<uint8_t> out = synthesize(a, reference_parameters(a), {yaw, 0.0f, 0.0f}, cam, 3, false, true);
        size_t mixed = 0, other = 0;
        for (size_t i = 0; i < only.size(); ++i) {
          if (!only[i]) continue;
          const uint8_t* o = &out[3 * i];
          if (std::memcmp(o, mix, 3) == 0) ++mixed;
          else if (std::memcmp(o, colour[0], 3) != 0 && std::memcmp(o, colour[1], 3) != 0) ++other;
        }
        EXPECT_GT(mixed, 1000u) << "view " << scaled << " scaled " << scale << ", yaw " << yaw;
        EXPECT_EQ(other, 0u) << "view " << scaled << " scaled " << scale << ", yaw " << yaw;
      }
    }
  }
}

// Blending the reference frames once per frame in the dominant view's frame (with the other view
// warped there at load) draws nearly what sampling both views per pixel draws: the same asset with
// every rigid triangle twice, so that each overlaps its twin in both views and none is blended
// that way, is the per-pixel reference.
TEST(Synthesize, RigidPartBlendedOnceIsCloseToBothViewsSampledPerPixel) {
  const facet::Avatar& a = small_avatar();
  facet::format::Asset twice = facet_test::small_asset();
  const std::vector<uint32_t> tris = twice.rigid.triangles;
  twice.rigid.triangles.insert(twice.rigid.triangles.end(), tris.begin(), tris.end());
  facet::Avatar b;
  ASSERT_TRUE(facet::Avatar::create(twice, &b).ok());
  const facet::Camera cam = a.capture_camera(0);
  const std::vector<float> p = reference_parameters(a);
  for (const float yaw : {-0.25f, -0.55f}) {
    const std::vector<uint8_t> only = rigid_only_pixels(a, {yaw, 0.0f, 0.0f});
    const std::vector<uint8_t> x = synthesize(a, p, {yaw, 0.0f, 0.0f}, cam, 3, false, true);
    const std::vector<uint8_t> y = synthesize(b, p, {yaw, 0.0f, 0.0f}, cam, 3, false, true);
    double se = 0;
    size_t n = 0, differ = 0;
    for (size_t i = 0; i < only.size(); ++i) {
      if (!only[i]) continue;
      ++n;
      for (int c = 0; c < 3; ++c) {
        const double d = double(x[3 * i + c]) - y[3 * i + c];
        se += d * d;
        differ += d != 0;
      }
    }
    ASSERT_GT(n, 2000u);
    const double psnr = 10.0 * std::log10(255.0 * 255.0 / std::max(se / (3.0 * n), 1e-12));
    EXPECT_GE(psnr, 40.0) << "yaw " << yaw << " over " << n << " rigid pixels";
    EXPECT_GT(differ, 0u) << "yaw " << yaw << ": the once-blended path was not taken";
  }
}

// The rigid part is left out only where the face replaces it (the pixels of its triangles whose
// masks are 255 wherever they sample): a frame leaves no pixel at the caller's fill that the
// same frame of the asset with masks of at most 200 (no face pixel opaque, the rigid part drawn
// whole) covers. (The converse does not hold: beyond about 0.4 rad the face's edge passes the
// synthetic head's, and there the see-through face shows the fill.)
TEST(Synthesize, RigidPartIsLeftOutOnlyUnderOpaqueFacePixels) {
  const facet::Avatar& a = small_avatar();
  facet::format::Asset seethrough = facet_test::small_asset();
  for (auto& v : seethrough.views) {
    std::vector<uint8_t> m;
    ASSERT_TRUE(facet::format::decode_image(v.mask, &m).ok());
    for (uint8_t& x : m) x = std::min<uint8_t>(x, 200);
    ASSERT_TRUE(facet::format::encode_png(m.data(), v.mask.width_px, v.mask.height_px, 1, &v.mask.encoded).ok());
  }
  facet::Avatar b;
  ASSERT_TRUE(facet::Avatar::create(seethrough, &b).ok());
  const facet::Camera cam = a.capture_camera(0);
  const std::vector<float> p = reference_parameters(a);
  for (const float yaw : {0.0f, -0.3f, -0.6f, 0.3f}) {
    const facet::Pose pose{yaw, 0.05f, 0.0f};
    const auto a0 = synthesize(a, p, pose, cam, 3, false, true, 0, 0), a1 = synthesize(a, p, pose, cam, 3, false, true, 0, 255);
    const auto b0 = synthesize(b, p, pose, cam, 3, false, true, 0, 0), b1 = synthesize(b, p, pose, cam, 3, false, true, 0, 255);
    size_t drawn = 0, missing = 0, face_differs = 0;
    for (size_t i = 0; i < a0.size(); i += 3) {
      bool fill_a = false, fill_b = false;   // the pixel shows the fill (differs between the two)
      for (int c = 0; c < 3; ++c) fill_a = fill_a || a0[i + c] != a1[i + c], fill_b = fill_b || b0[i + c] != b1[i + c];
      drawn += !fill_b;
      missing += fill_a && !fill_b;
      face_differs += !fill_b && std::memcmp(&a0[i], &b0[i], 3) != 0;
    }
    EXPECT_GT(drawn, 5000u) << "yaw " << yaw;
    EXPECT_GT(face_differs, 200u) << "yaw " << yaw;   // alpha 200 shows what lies beneath
    EXPECT_EQ(missing, 0u) << "yaw " << yaw << ": pixels left at the fill that the rigid part covers";
  }
}

TEST(Synthesize, OccludedTriangleIsHiddenInTheImage) {
  // Z-folded strip (see test_evaluate.cpp): cell 2 lies behind cell 0; with painter's order the
  // pixels where both project show cell 0's texture. Render with prototype 1 only and compare to
  // a render where cell 2 is moved away (so only cell 0 covers those pixels).
  facet::format::SyntheticAssetOptions o;
  o.grid_columns = 4;
  o.grid_rows = 2;
  o.mode_count = 2;
  o.prototype_count = 2;
  auto build = [&](float cell2_dx) {
    facet::format::Asset asset = facet::format::make_synthetic_asset(o);
    const float xs[4] = {-0.02f, 0.02f, -0.018f + cell2_dx, 0.022f + cell2_dx};
    const float zs[4] = {0.10f, 0.10f, 0.09f, 0.08f};
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 4; ++c) {
        float* v = &asset.shape.mean[3 * (r * 4 + c)];
        v[0] = xs[c], v[1] = r == 0 ? 0.02f : -0.02f, v[2] = zs[c];
      }
    facet::Avatar a;
    EXPECT_TRUE(facet::Avatar::create(asset, &a).ok());
    return a;
  };
  const facet::Avatar folded = build(0.0f), apart = build(0.5f);  // 50 cm away: off screen
  const std::vector<float> p = {0.0f, 0.0f, 0.0f, 1.0f};
  const facet::Camera cam = folded.capture_camera(0);
  const std::vector<uint8_t> img_folded = synthesize(folded, p, {}, cam, 3, false, false);
  const std::vector<uint8_t> img_apart = synthesize(apart, p, {}, cam, 3, false, false);
  // Centre of the image: inside cell 0, and inside cell 2's projection in the folded asset.
  const size_t centre = (size_t(cam.height_px / 2) * cam.width_px + cam.width_px / 2) * 3;
  size_t same = 0, total = 0;
  for (int dy = -3; dy <= 3; ++dy)
    for (int dx = -3; dx <= 3; ++dx) {
      const size_t i = centre + (size_t(dy) * cam.width_px + size_t(dx)) * 3;
      for (int c = 0; c < 3; ++c) same += img_folded[i + c] == img_apart[i + c], ++total;
    }
  EXPECT_EQ(same, total);
}

TEST(Synthesize, BadInputsReturnTheRightStatus) {
  const facet::Avatar& a = small_avatar();
  const facet::Camera cam = a.capture_camera(0);
  const std::vector<float> p = reference_parameters(a);
  facet::Workspace ws(a);
  std::vector<uint8_t> px(size_t{cam.width_px} * cam.height_px * 3);
  auto make = [&] {
    facet::SynthesizeJob job;
    job.avatar = &a;
    job.shape = facet::Span<const float>(p.data(), a.shape_mode_count());
    job.texture = facet::Span<const float>(p.data() + a.shape_mode_count(), a.prototype_count());
    job.camera = cam;
    job.workspace = ws.bytes();
    job.pixels = px;
    return job;
  };
  facet::SynthesizeJob job = make();
  EXPECT_EQ(job.Validate(), facet::Status::kOk);
  job.pixels = facet::Span<uint8_t>(px.data(), px.size() - 1);
  EXPECT_EQ(job.Run(), facet::Status::kBufferSize);
  job = make();
  job.channels = 4;  // buffer is RGB-sized
  EXPECT_EQ(job.Run(), facet::Status::kBufferSize);
  job = make();
  job.channels = 2;
  EXPECT_EQ(job.Run(), facet::Status::kInvalidArgument);
  job = make();
  job.row_stride_bytes = 5;
  EXPECT_EQ(job.Run(), facet::Status::kInvalidArgument);
  job = make();
  std::vector<float> nan_t(p.begin() + a.shape_mode_count(), p.end());
  nan_t[0] = NAN;
  job.texture = nan_t;
  EXPECT_EQ(job.Run(), facet::Status::kNonFinite);
  job = make();
  job.camera.width_px = 0;
  EXPECT_EQ(job.Run(), facet::Status::kInvalidArgument);
  job = make();
  job.workspace = {};
  EXPECT_EQ(job.Run(), facet::Status::kWorkspaceTooSmall);
}

}  // namespace
