// Software rasterizer (rasterizer.h): edge functions over each triangle's bounding box in the
// supersampled target, a z-buffer on 1/depth, attributes interpolated as attr/w and 1/w (linear in
// screen space) and divided per sample, which is what makes the texturing perspective correct.
#include "rasterizer.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace facet::exporter::synth {

void Texture::sample(float u, float v, float out[3]) const {
  float fx = u * static_cast<float>(width) - 0.5f;
  float fy = v * static_cast<float>(height) - 0.5f;
  fx = std::min(std::max(fx, 0.0f), static_cast<float>(width - 1));
  fy = std::min(std::max(fy, 0.0f), static_cast<float>(height - 1));
  const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
  const int x1 = std::min(x0 + 1, width - 1), y1 = std::min(y0 + 1, height - 1);
  const float tx = fx - static_cast<float>(x0), ty = fy - static_cast<float>(y0);
  const uint8_t* p00 = &rgb[(static_cast<size_t>(y0) * width + x0) * 3];
  const uint8_t* p01 = &rgb[(static_cast<size_t>(y0) * width + x1) * 3];
  const uint8_t* p10 = &rgb[(static_cast<size_t>(y1) * width + x0) * 3];
  const uint8_t* p11 = &rgb[(static_cast<size_t>(y1) * width + x1) * 3];
  for (int c = 0; c < 3; ++c) {
    const float top = p00[c] + (p01[c] - p00[c]) * tx;
    const float bottom = p10[c] + (p11[c] - p10[c]) * tx;
    out[c] = (top + (bottom - top) * ty) * (1.0f / 255.0f);
  }
}

void Rasterizer::begin(int width, int height, const std::vector<uint8_t>* background, PixelRect rect) {
  width_ = width;
  height_ = height;
  rect.x0 = std::max(0, rect.x0);
  rect.y0 = std::max(0, rect.y0);
  rect.x1 = std::min(width, rect.x1);
  rect.y1 = std::min(height, rect.y1);
  if (rect.x1 < rect.x0) rect.x1 = rect.x0;
  if (rect.y1 < rect.y0) rect.y1 = rect.y0;
  rect_ = rect;
  sw_ = (rect.x1 - rect.x0) * kSupersample;
  sh_ = (rect.y1 - rect.y0) * kSupersample;
  inv_w_.assign(static_cast<size_t>(sw_) * sh_, 0.0f);
  rgb_.resize(static_cast<size_t>(sw_) * sh_ * 3);
  samples_written_ = 0;
  for (int sy = 0; sy < sh_; ++sy) {
    const int py = rect.y0 + sy / kSupersample;
    uint8_t* row = &rgb_[static_cast<size_t>(sy) * sw_ * 3];
    for (int sx = 0; sx < sw_; ++sx) {
      const int px = rect.x0 + sx / kSupersample;
      if (background) {
        const uint8_t* b = &(*background)[(static_cast<size_t>(py) * width + px) * 3];
        row[sx * 3] = b[0];
        row[sx * 3 + 1] = b[1];
        row[sx * 3 + 2] = b[2];
      } else {
        row[sx * 3] = row[sx * 3 + 1] = row[sx * 3 + 2] = 0;
      }
    }
  }
}

void Rasterizer::draw(const std::vector<RasterVertex>& v, const std::vector<uint32_t>& idx,
                      const Texture* texture, CullMode cull) {
  for (size_t i = 0; i + 2 < idx.size(); i += 3) {
    const RasterVertex& a = v[idx[i]];
    const RasterVertex& b = v[idx[i + 1]];
    const RasterVertex& c = v[idx[i + 2]];
    if (a.inv_w <= 0 || b.inv_w <= 0 || c.inv_w <= 0) continue;   // behind the camera
    // Signed area in y-down screen space: negative for counter-clockwise as seen on screen.
    const float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (area == 0) continue;
    if (area > 0) {
      if (cull == CullMode::kBack) continue;
      draw_triangle(a, c, b, texture);
    } else {
      draw_triangle(a, b, c, texture);
    }
  }
}

void Rasterizer::draw_triangle(const RasterVertex& a, const RasterVertex& b, const RasterVertex& c,
                               const Texture* texture) {
  // Supersampled coordinates relative to the target rectangle.
  const float s = static_cast<float>(kSupersample);
  const float ox = static_cast<float>(rect_.x0) * s, oy = static_cast<float>(rect_.y0) * s;
  const float x0 = a.x * s - ox, y0 = a.y * s - oy;
  const float x1 = b.x * s - ox, y1 = b.y * s - oy;
  const float x2 = c.x * s - ox, y2 = c.y * s - oy;
  int minx = static_cast<int>(std::floor(std::min({x0, x1, x2})));
  int maxx = static_cast<int>(std::ceil(std::max({x0, x1, x2})));
  int miny = static_cast<int>(std::floor(std::min({y0, y1, y2})));
  int maxy = static_cast<int>(std::ceil(std::max({y0, y1, y2})));
  minx = std::max(minx, 0);
  miny = std::max(miny, 0);
  maxx = std::min(maxx, sw_ - 1);
  maxy = std::min(maxy, sh_ - 1);
  if (minx > maxx || miny > maxy) return;
  // Edge functions E_i(p) >= 0 inside (orientation fixed by draw()): area = (x1-x0)(y2-y0)-(y1-y0)(x2-x0) < 0.
  const float area = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0);
  if (area >= 0) return;
  const float inv_area = 1.0f / area;
  // E0 is opposite vertex a (edge b->c), E1 opposite b (c->a), E2 opposite c (a->b).
  auto edge = [](float ax, float ay, float bx, float by, float px, float py) {
    return (bx - ax) * (py - ay) - (by - ay) * (px - ax);
  };
  // Top-left rule via a tie-break bias: samples exactly on an edge belong to one triangle only.
  auto bias = [](float ax, float ay, float bx, float by) {
    const float dx = bx - ax, dy = by - ay;
    const bool top_left = (dy > 0) || (dy == 0 && dx < 0);
    return top_left ? 0.0f : -1e-7f;
  };
  const float b0 = bias(x1, y1, x2, y2), b1 = bias(x2, y2, x0, y0), b2 = bias(x0, y0, x1, y1);
  const float e0dx = -(y2 - y1), e1dx = -(y0 - y2), e2dx = -(y1 - y0);
  // Attributes premultiplied by inv_w.
  constexpr int kAttr = 8;
  float A[3][kAttr];
  const RasterVertex* vs[3] = {&a, &b, &c};
  for (int k = 0; k < 3; ++k) {
    const RasterVertex& v = *vs[k];
    const float w = v.inv_w;
    A[k][0] = v.u * w;
    A[k][1] = v.v * w;
    for (int ch = 0; ch < 3; ++ch) {
      A[k][2 + ch] = v.mul[ch] * w;
      A[k][5 + ch] = v.add[ch] * w;
    }
  }
  for (int py = miny; py <= maxy; ++py) {
    const float sy = static_cast<float>(py) + 0.5f;
    const float sx0 = static_cast<float>(minx) + 0.5f;
    // Negated edge functions so that inside is >= 0 for area < 0.
    float e0 = -edge(x1, y1, x2, y2, sx0, sy);
    float e1 = -edge(x2, y2, x0, y0, sx0, sy);
    float e2 = -edge(x0, y0, x1, y1, sx0, sy);
    float* zrow = &inv_w_[static_cast<size_t>(py) * sw_];
    uint8_t* crow = &rgb_[static_cast<size_t>(py) * sw_ * 3];
    for (int px = minx; px <= maxx; ++px, e0 -= e0dx, e1 -= e1dx, e2 -= e2dx) {
      if (e0 + b0 < 0 || e1 + b1 < 0 || e2 + b2 < 0) continue;
      // Barycentric weights (e_i / -area).
      const float l0 = e0 * -inv_area, l1 = e1 * -inv_area, l2 = e2 * -inv_area;
      const float iw = l0 * a.inv_w + l1 * b.inv_w + l2 * c.inv_w;
      if (iw <= zrow[px]) continue;
      zrow[px] = iw;
      const float w = 1.0f / iw;
      float attr[kAttr];
      for (int k = 0; k < kAttr; ++k) attr[k] = (l0 * A[0][k] + l1 * A[1][k] + l2 * A[2][k]) * w;
      float texel[3] = {1, 1, 1};
      if (texture) texture->sample(attr[0], attr[1], texel);
      uint8_t* out = &crow[px * 3];
      for (int ch = 0; ch < 3; ++ch) {
        float value = texel[ch] * attr[2 + ch] + attr[5 + ch];
        value = value < 0 ? 0 : (value > 1 ? 1 : value);
        out[ch] = static_cast<uint8_t>(value * 255.0f + 0.5f);
      }
      ++samples_written_;
    }
  }
}

void Rasterizer::resolve(uint8_t* bgr) const {
  for (int y = rect_.y0; y < rect_.y1; ++y) {
    const int sy = (y - rect_.y0) * kSupersample;
    for (int x = rect_.x0; x < rect_.x1; ++x) {
      const int sx = (x - rect_.x0) * kSupersample;
      int sum[3] = {0, 0, 0};
      for (int dy = 0; dy < kSupersample; ++dy) {
        const uint8_t* p = &rgb_[(static_cast<size_t>(sy + dy) * sw_ + sx) * 3];
        for (int dx = 0; dx < kSupersample; ++dx)
          for (int ch = 0; ch < 3; ++ch) sum[ch] += p[dx * 3 + ch];
      }
      constexpr int n = kSupersample * kSupersample;
      uint8_t* o = &bgr[(static_cast<size_t>(y) * width_ + x) * 3];
      o[0] = static_cast<uint8_t>((sum[2] + n / 2) / n);
      o[1] = static_cast<uint8_t>((sum[1] + n / 2) / n);
      o[2] = static_cast<uint8_t>((sum[0] + n / 2) / n);
    }
  }
}

float Rasterizer::depth_at(float x_px, float y_px) const {
  const int x = static_cast<int>(std::floor(x_px)), y = static_cast<int>(std::floor(y_px));
  if (x < rect_.x0 || x >= rect_.x1 || y < rect_.y0 || y >= rect_.y1) return std::numeric_limits<float>::infinity();
  float best = 0;
  for (int dy = 0; dy < kSupersample; ++dy)
    for (int dx = 0; dx < kSupersample; ++dx)
      best = std::max(best, inv_w_[static_cast<size_t>((y - rect_.y0) * kSupersample + dy) * sw_ +
                                   (x - rect_.x0) * kSupersample + dx]);
  return best > 0 ? 1.0f / best : std::numeric_limits<float>::infinity();
}

}  // namespace facet::exporter::synth

