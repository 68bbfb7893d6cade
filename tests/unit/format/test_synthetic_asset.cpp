// make_synthetic_asset: valid, deterministic, geometrically what it promises.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "facet/format/gltf_io.h"
#include "facet/format/image_codec.h"
#include "facet/format/synthetic_asset.h"
#include "facet/format/validate.h"
#include "format_test_support.h"

namespace facet::format {
namespace {

TEST(SyntheticAsset, DefaultIsValid) {
  const Asset a = make_synthetic_asset({});
  const ValidationReport r = validate(a);
  EXPECT_EQ(r.num_errors(), 0) << r.to_text();
  EXPECT_EQ(r.num_warnings(), 0) << r.to_text();
  EXPECT_EQ(a.prototype_count, 4u);
  EXPECT_EQ(a.shape.mode_count, 3u);
  EXPECT_EQ(a.views[0].width_px, 64u);
  EXPECT_EQ(a.views[0].height_px, 48u);
  EXPECT_EQ(a.cameras[0].image_width_px, 160u);
}

TEST(SyntheticAsset, SameOptionsSameAssetOtherSeedOtherAsset) {
  const Asset a = make_synthetic_asset({}), b = make_synthetic_asset({});
  testing::expect_same_asset(a, b);
  SyntheticAssetOptions o;
  o.seed = 7;
  const Asset c = make_synthetic_asset(o);
  EXPECT_NE(a.prototype_shape_coefficients, c.prototype_shape_coefficients);
}

TEST(SyntheticAsset, GeometryIsAMouthPatchOnTheHeadInMetres) {
  const Asset a = make_synthetic_asset({});
  float xmin = 1, xmax = -1;
  for (size_t i = 0; i < a.shape.vertex_count; ++i) {
    const float x = a.shape.mean[3 * i], y = a.shape.mean[3 * i + 1], z = a.shape.mean[3 * i + 2];
    xmin = std::min(xmin, x);
    xmax = std::max(xmax, x);
    EXPECT_LT(y, 0.0f);                        // below the head centre
    EXPECT_GT(z, 0.0f);                        // on the front (+Z)
    EXPECT_LT(std::sqrt(x * x + y * y + z * z), 0.11f);
  }
  EXPECT_NEAR(xmax - xmin, 0.08f, 1e-4f);
  // View 0 frontal at 0.6 m: R = diag(1,-1,-1), t = (0, 0, 0.6).
  const Camera& c0 = a.cameras[0];
  EXPECT_NEAR(c0.R[0], 1.0, 1e-12);
  EXPECT_NEAR(c0.R[4], -1.0, 1e-12);
  EXPECT_NEAR(c0.R[8], -1.0, 1e-12);
  EXPECT_NEAR(c0.t[2], 0.6, 1e-12);
  // View 1 turned 45 degrees: its optical axis (third row of R) makes 45 degrees with view 0's.
  const Camera& c1 = a.cameras[1];
  const double cosang = c0.R[6] * c1.R[6] + c0.R[7] * c1.R[7] + c0.R[8] * c1.R[8];
  EXPECT_NEAR(cosang, std::cos(M_PI / 4), 1e-9);
}

TEST(SyntheticAsset, LayoutIsTheProjectedMeanShape) {
  const Asset a = make_synthetic_asset({});
  for (size_t vi = 0; vi < 2; ++vi) {
    const Camera& c = a.cameras[vi];
    const ViewLayout& v = a.views[vi];
    for (size_t i = 0; i < a.shape.vertex_count; ++i) {
      const double X[3] = {a.shape.mean[3 * i], a.shape.mean[3 * i + 1], a.shape.mean[3 * i + 2]};
      double xc[3];
      for (int r = 0; r < 3; ++r) xc[r] = c.R[r * 3] * X[0] + c.R[r * 3 + 1] * X[1] + c.R[r * 3 + 2] * X[2] + c.t[r];
      const double u = c.fx_px * xc[0] / xc[2] + c.cx_px, w = c.fy_px * xc[1] / xc[2] + c.cy_px;
      EXPECT_NEAR(v.origin_px[0] + v.scale * v.vertices_px[2 * i], u, 1e-3);
      EXPECT_NEAR(v.origin_px[1] + v.scale * v.vertices_px[2 * i + 1], w, 1e-3);
    }
    EXPECT_FALSE(v.triangles.empty());
  }
}

TEST(SyntheticAsset, PrototypesDiffer) {
  const Asset a = make_synthetic_asset({});
  std::vector<uint8_t> p0, p1;
  ASSERT_TRUE(decode_image(a.views[0].prototypes[0], &p0).ok());
  ASSERT_TRUE(decode_image(a.views[0].prototypes[3], &p1).ok());
  size_t differ = 0;
  for (size_t i = 0; i < p0.size(); ++i) differ += p0[i] != p1[i];
  EXPECT_GT(differ, p0.size() / 20);
}

TEST(SyntheticAsset, PhonemeModelHasSilence) {
  const Asset a = make_synthetic_asset({});
  EXPECT_EQ(a.phonemes.class_names[a.phonemes.silence_class], "sil");
  EXPECT_EQ(a.phonemes.parameter_count, a.shape.mode_count + a.prototype_count);
  bool has_a = false;
  for (const auto& e : a.phonemes.inventory) has_a = has_a || e.first == "a";
  EXPECT_TRUE(has_a);
}

TEST(SyntheticAsset, BenchmarkSizeIsValidAndFast) {
  SyntheticAssetOptions o;
  o.prototype_count = 32;
  o.mode_count = 11;
  o.layout_width_px = 256;
  o.layout_height_px = 192;
  const auto t0 = std::chrono::steady_clock::now();
  const Asset a = make_synthetic_asset(o);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(s, 10.0);  // generous for sanitizer builds; about 0.5 s in Release
  EXPECT_EQ(validate(a).num_errors(), 0) << validate(a).to_text();
  EXPECT_EQ(a.views[1].prototypes.size(), 32u);
}

}  // namespace
}  // namespace facet::format
