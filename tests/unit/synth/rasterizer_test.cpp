// The synthetic subject's software rasterizer: coverage of a known triangle, anti-aliased edges,
// culling, depth order, perspective-correct texture coordinates.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "rasterizer.h"

namespace facet::exporter::synth {
namespace {

RasterVertex vtx(float x, float y, float inv_w, float u = 0, float v = 0, float grey = 1) {
  RasterVertex r;
  r.x = x;
  r.y = y;
  r.inv_w = inv_w;
  r.u = u;
  r.v = v;
  r.mul[0] = r.mul[1] = r.mul[2] = grey;
  return r;
}

struct Target {
  int w, h;
  std::vector<uint8_t> bgr;
  Rasterizer r;
  Target(int w_, int h_) : w(w_), h(h_), bgr(static_cast<size_t>(w_) * h_ * 3, 0) {
    r.begin(w, h, nullptr, PixelRect{0, 0, w, h});
  }
  int at(int x, int y, int ch = 0) const { return bgr[(static_cast<size_t>(y) * w + x) * 3 + ch]; }
};

TEST(Rasterizer, KnownTriangleCoverageAndAntiAliasing) {
  Target t(64, 64);
  // Counter-clockwise on the y-down screen: front facing; the edges miss the sample grid.
  const std::vector<RasterVertex> v = {vtx(10.1f, 10.1f, 1), vtx(10.1f, 50.1f, 1), vtx(50.1f, 10.1f, 1)};
  t.r.draw(v, {0, 1, 2}, nullptr, CullMode::kBack);
  t.r.resolve(t.bgr.data());
  double sum = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) sum += t.at(x, y) / 255.0;
  // Exactly the samples of the 2x2 grid per pixel that lie inside, counted here independently.
  int inside = 0;
  for (int py = 0; py < 64; ++py)
    for (int px = 0; px < 64; ++px)
      for (double sy : {0.25, 0.75})
        for (double sx : {0.25, 0.75}) {
          const double x = px + sx, y = py + sy;
          inside += (x > 10.1 && y > 10.1 && x + y < 60.2) ? 1 : 0;
        }
  EXPECT_EQ(t.r.samples_written(), static_cast<uint64_t>(inside));
  EXPECT_NEAR(sum, inside / 4.0, 0.5);      // the resolve averages the samples
  EXPECT_NEAR(sum, 800.0, 12.0);            // about the triangle's area, 40 * 40 / 2
  EXPECT_EQ(t.at(20, 20), 255);             // inside
  EXPECT_EQ(t.at(45, 45), 0);               // beyond the hypotenuse
  EXPECT_EQ(t.at(5, 30), 0);                // left of the vertical edge
  // The hypotenuse x + y = 60.2 crosses pixel (29, 30) near its middle: partial coverage.
  EXPECT_GT(t.at(29, 30), 30);
  EXPECT_LT(t.at(29, 30), 225);
}

TEST(Rasterizer, SharedEdgesAreWatertight) {
  // A square split along its diagonal, whose edges pass exactly through sample positions: every
  // sample is covered exactly once (no gap, no double hit).
  Target t(48, 48);
  const std::vector<RasterVertex> v = {vtx(4, 4, 1), vtx(4, 44, 1), vtx(44, 44, 1), vtx(44, 4, 1)};
  t.r.draw(v, {0, 1, 2, 0, 2, 3}, nullptr, CullMode::kBack);
  EXPECT_EQ(t.r.samples_written(), 4u * 40u * 40u);
  t.r.resolve(t.bgr.data());
  for (int y = 4; y < 44; ++y)
    for (int x = 4; x < 44; ++x) ASSERT_EQ(t.at(x, y), 255) << x << "," << y;
  EXPECT_EQ(t.at(3, 20), 0);
  EXPECT_EQ(t.at(44, 20), 0);
}

TEST(Rasterizer, BackFacesAreCulledUnlessDoubleSided) {
  Target t(32, 32);
  const std::vector<RasterVertex> v = {vtx(4, 4, 1), vtx(28, 4, 1), vtx(4, 28, 1)};   // clockwise
  t.r.draw(v, {0, 1, 2}, nullptr, CullMode::kBack);
  EXPECT_EQ(t.r.samples_written(), 0u);
  t.r.draw(v, {0, 1, 2}, nullptr, CullMode::kNone);
  EXPECT_GT(t.r.samples_written(), 4u * 250u);
}

TEST(Rasterizer, NearerSurfaceWinsInEitherDrawOrder) {
  for (int order = 0; order < 2; ++order) {
    Target t(32, 32);
    // Two squares over the whole target: grey 0.8 at depth 1 m, grey 0.2 at depth 2 m.
    auto square = [](float inv_w, float grey) {
      return std::vector<RasterVertex>{vtx(0, 0, inv_w, 0, 0, grey), vtx(0, 32, inv_w, 0, 0, grey),
                                       vtx(32, 32, inv_w, 0, 0, grey), vtx(32, 0, inv_w, 0, 0, grey)};
    };
    const std::vector<uint32_t> idx = {0, 1, 2, 0, 2, 3};
    if (order == 0) {
      t.r.draw(square(1.0f, 0.8f), idx, nullptr, CullMode::kBack);
      t.r.draw(square(0.5f, 0.2f), idx, nullptr, CullMode::kBack);
    } else {
      t.r.draw(square(0.5f, 0.2f), idx, nullptr, CullMode::kBack);
      t.r.draw(square(1.0f, 0.8f), idx, nullptr, CullMode::kBack);
    }
    t.r.resolve(t.bgr.data());
    EXPECT_EQ(t.at(16, 16), 204) << "order " << order;
    EXPECT_EQ(t.at(0, 31), 204) << "order " << order;
    EXPECT_FLOAT_EQ(t.r.depth_at(16.5f, 16.5f), 1.0f);
    EXPECT_TRUE(std::isinf(Target(8, 8).r.depth_at(2, 2)));
  }
}

TEST(Rasterizer, TextureCoordinatesArePerspectiveCorrect) {
  // A texture of two texels: black | white.
  Texture tex;
  tex.width = 2;
  tex.height = 1;
  tex.rgb = {0, 0, 0, 255, 255, 255};
  Target t(64, 8);
  // A quad whose left edge is 1 m away and right edge 3 m away, u from 0 to 1.
  const std::vector<RasterVertex> v = {vtx(0, 0, 1.0f, 0, 0.5f), vtx(0, 8, 1.0f, 0, 0.5f),
                                       vtx(64, 8, 1.0f / 3, 1, 0.5f), vtx(64, 0, 1.0f / 3, 1, 0.5f)};
  t.r.draw(v, {0, 1, 2, 0, 2, 3}, &tex, CullMode::kBack);
  t.r.resolve(t.bgr.data());
  // u(x) = (s/3) / ((1 - s) + s/3) with s = x/64: u = 0.5 (grey 0.5) at s = 0.75, not at the middle.
  int crossing = -1;
  for (int x = 0; x + 1 < 64; ++x)
    if (t.at(x, 4) < 128 && t.at(x + 1, 4) >= 128) crossing = x;
  EXPECT_NEAR(crossing, 47, 1);
  for (int x : {8, 24, 40, 56}) {
    const double s = (x + 0.5) / 64.0, u = (s / 3) / ((1 - s) + s / 3);
    const double expected = std::clamp(u * 2 - 0.5, 0.0, 1.0) * 255;   // bilinear between the texel centres
    EXPECT_NEAR(t.at(x, 4), expected, 3.0) << "x " << x;
  }
}

TEST(Rasterizer, MipLevelsAverageTheTexture) {
  Texture tex;
  tex.width = 8;
  tex.height = 8;
  tex.rgb.resize(8 * 8 * 3);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x)
      for (int c = 0; c < 3; ++c) tex.rgb[(y * 8 + x) * 3 + c] = ((x + y) & 1) ? 255 : 0;
  tex.build_mips();
  ASSERT_EQ(tex.mips.size(), 3u);
  EXPECT_EQ(tex.mips[0].width, 4);
  float out[3];
  tex.sample_lod(0.3f, 0.6f, 1.0f, out);
  EXPECT_NEAR(out[0], 0.5f, 0.01f);
  tex.sample_lod(0.5f / 8, 0.5f / 8, 0.0f, out);
  EXPECT_NEAR(out[0], 0.0f, 1e-6f);
}

}  // namespace
}  // namespace facet::exporter::synth
