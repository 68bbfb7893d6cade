// Software rasterizer (rasterizer.h): edge functions over each triangle's bounding box, coverage
// and a z-buffer on 1/depth per sample of a 2x2 grid, attributes interpolated as attr/w and 1/w
// (linear in screen space) and divided per shaded pixel, which makes the texturing perspective
// correct.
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

void Texture::build_mips() {
  mips.clear();
  const Texture* src = this;
  std::vector<Texture> levels;
  while (src->width > 1 || src->height > 1) {
    Texture t;
    t.width = std::max(1, src->width / 2);
    t.height = std::max(1, src->height / 2);
    t.rgb.resize(static_cast<size_t>(t.width) * t.height * 3);
    for (int y = 0; y < t.height; ++y)
      for (int x = 0; x < t.width; ++x) {
        const int xa = std::min(2 * x, src->width - 1), xb = std::min(2 * x + 1, src->width - 1);
        const int ya = std::min(2 * y, src->height - 1), yb = std::min(2 * y + 1, src->height - 1);
        for (int ch = 0; ch < 3; ++ch) {
          const int sum = src->rgb[(static_cast<size_t>(ya) * src->width + xa) * 3 + ch] +
                          src->rgb[(static_cast<size_t>(ya) * src->width + xb) * 3 + ch] +
                          src->rgb[(static_cast<size_t>(yb) * src->width + xa) * 3 + ch] +
                          src->rgb[(static_cast<size_t>(yb) * src->width + xb) * 3 + ch];
          t.rgb[(static_cast<size_t>(y) * t.width + x) * 3 + ch] = static_cast<uint8_t>((sum + 2) / 4);
        }
      }
    levels.push_back(std::move(t));
    src = &levels.back();
    if (levels.size() >= 6) break;
  }
  mips = std::move(levels);
}

void Texture::sample_lod(float u, float v, float lod, float out[3]) const {
  // The nearest level (the level of detail is constant over a triangle, and triangles are a few
  // pixels large: one bilinear lookup per shaded pixel).
  const int level = std::min(static_cast<int>(lod + 0.5f), static_cast<int>(mips.size()));
  if (level <= 0) sample(u, v, out);
  else mips[static_cast<size_t>(level - 1)].sample(u, v, out);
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
  rw_ = rect.x1 - rect.x0;
  rh_ = rect.y1 - rect.y0;
  sw_ = rw_ * kSupersample;
  sh_ = rh_ * kSupersample;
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
  // Vertices in fixed point (1/256 pixel) relative to the target rectangle: the coverage tests
  // below are exact integer arithmetic, so a sample on an edge shared by two triangles belongs to
  // exactly one of them (top-left rule) and meshes are watertight.
  constexpr int64_t kSub = 256;
  const float ox = static_cast<float>(rect_.x0), oy = static_cast<float>(rect_.y0);
  auto fix = [](float v) { return static_cast<int64_t>(std::llround(static_cast<double>(v) * kSub)); };
  const int64_t X0 = fix(a.x - ox), Y0 = fix(a.y - oy);
  const int64_t X1 = fix(b.x - ox), Y1 = fix(b.y - oy);
  const int64_t X2 = fix(c.x - ox), Y2 = fix(c.y - oy);
  // draw() orders the vertices so that the area is negative (counter-clockwise on a y-down screen);
  // a sliver that snapping turned over or flattened covers no sample.
  const int64_t area = (X1 - X0) * (Y2 - Y0) - (Y1 - Y0) * (X2 - X0);
  if (area >= 0) return;
  auto floor_div = [](int64_t v) { return static_cast<int>(v >= 0 ? v / kSub : -((-v + kSub - 1) / kSub)); };
  int minx = floor_div(std::min({X0, X1, X2})), maxx = floor_div(std::max({X0, X1, X2}));
  int miny = floor_div(std::min({Y0, Y1, Y2})), maxy = floor_div(std::max({Y0, Y1, Y2}));
  minx = std::max(minx, 0);
  miny = std::max(miny, 0);
  maxx = std::min(maxx, rw_ - 1);
  maxy = std::min(maxy, rh_ - 1);
  if (minx > maxx || miny > maxy) return;
  // Inside-positive edge functions E_i(X, Y) = DX_i X + DY_i Y + C_i; E0 is opposite vertex a (edge
  // b->c), E1 opposite b (c->a), E2 opposite c (a->b); E0 + E1 + E2 = -area everywhere.
  const int64_t DX[3] = {Y2 - Y1, Y0 - Y2, Y1 - Y0};
  const int64_t DY[3] = {-(X2 - X1), -(X0 - X2), -(X1 - X0)};
  const int64_t C[3] = {-(DX[0] * X1 + DY[0] * Y1), -(DX[1] * X2 + DY[1] * Y2), -(DX[2] * X0 + DY[2] * Y0)};
  // Samples of the 2x2 grid at (1/4, 1/4), (3/4, 1/4), (1/4, 3/4), (3/4, 3/4) of the pixel.
  static constexpr int64_t kSx[4] = {kSub / 4, 3 * kSub / 4, kSub / 4, 3 * kSub / 4};
  static constexpr int64_t kSy[4] = {kSub / 4, kSub / 4, 3 * kSub / 4, 3 * kSub / 4};
  int64_t off[3][4], off_max[3];
  for (int i = 0; i < 3; ++i) {
    // Top-left rule: samples exactly on an edge count only for top and left edges.
    const int64_t ex = -DY[i], ey = DX[i];
    const int64_t bias = ((ey > 0) || (ey == 0 && ex < 0)) ? 0 : -1;
    off_max[i] = std::numeric_limits<int64_t>::min();
    for (int k = 0; k < 4; ++k) {
      off[i][k] = DX[i] * kSx[k] + DY[i] * kSy[k] + bias;
      off_max[i] = std::max(off_max[i], off[i][k]);
    }
  }
  const double inv_total = -1.0 / static_cast<double>(area);   // barycentric l_i = E_i * inv_total
  // 1/w as a plane in pixel units (relative to the rectangle): iw = iw_dx x + iw_dy y + iw_c.
  const double wa = a.inv_w, wb = b.inv_w, wc = c.inv_w;
  const float iw_dx = static_cast<float>((DX[0] * wa + DX[1] * wb + DX[2] * wc) * kSub * inv_total);
  const float iw_dy = static_cast<float>((DY[0] * wa + DY[1] * wb + DY[2] * wc) * kSub * inv_total);
  const float iw_c = static_cast<float>((C[0] * wa + C[1] * wb + C[2] * wc) * inv_total);
  float iw_off[4];
  for (int k = 0; k < 4; ++k)
    iw_off[k] = (iw_dx * static_cast<float>(kSx[k]) + iw_dy * static_cast<float>(kSy[k])) / static_cast<float>(kSub);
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
  // Level of detail for the whole triangle: texels per pixel from the areas in both spaces.
  float lod = 0;
  if (texture) {
    const float tw = static_cast<float>(texture->width), th = static_cast<float>(texture->height);
    const float uv_area = std::abs((b.u - a.u) * (c.v - a.v) - (b.v - a.v) * (c.u - a.u)) * tw * th;
    const float px_area = static_cast<float>(-static_cast<double>(area) / (kSub * kSub));
    if (uv_area > 0 && px_area > 0) lod = std::max(0.0f, 0.5f * std::log2(uv_area / px_area));
  }
  for (int py = miny; py <= maxy; ++py) {
    int64_t e[3];
    for (int i = 0; i < 3; ++i) e[i] = DX[i] * (minx * kSub) + DY[i] * (py * kSub) + C[i];
    const int64_t step[3] = {DX[0] * kSub, DX[1] * kSub, DX[2] * kSub};
    const float fy = static_cast<float>(py);
    float* z0 = &inv_w_[static_cast<size_t>(2 * py) * sw_];
    float* z1 = z0 + sw_;
    uint8_t* c0 = &rgb_[static_cast<size_t>(2 * py) * sw_ * 3];
    uint8_t* c1 = c0 + static_cast<size_t>(sw_) * 3;
    bool entered = false;
    for (int px = minx; px <= maxx; ++px, e[0] += step[0], e[1] += step[1], e[2] += step[2]) {
      // No sample of this pixel can be inside: skip it; past the triangle (it is convex): next row.
      if (e[0] + off_max[0] < 0 || e[1] + off_max[1] < 0 || e[2] + off_max[2] < 0) {
        if (entered) break;
        continue;
      }
      entered = true;
      const float iw_pixel = iw_dx * static_cast<float>(px) + iw_dy * fy + iw_c;
      float* zs[4] = {z0 + 2 * px, z0 + 2 * px + 1, z1 + 2 * px, z1 + 2 * px + 1};
      unsigned mask = 0;
      float iws[4] = {0, 0, 0, 0};
      for (int k = 0; k < 4; ++k) {
        if (e[0] + off[0][k] < 0 || e[1] + off[1][k] < 0 || e[2] + off[2][k] < 0) continue;
        iws[k] = iw_pixel + iw_off[k];
        if (iws[k] > *zs[k]) mask |= 1u << k;
      }
      if (!mask) continue;
      // Shading point: the pixel centre when inside, else the first visible sample.
      int64_t sx = kSub / 2, sy = kSub / 2;
      for (int i = 0; i < 3; ++i)
        if (e[i] + DX[i] * sx + DY[i] * sy < 0) {
          int k = 0;
          while (!(mask & (1u << k))) ++k;
          sx = kSx[k];
          sy = kSy[k];
          break;
        }
      float l[3];
      for (int i = 0; i < 3; ++i)
        l[i] = static_cast<float>(std::max<int64_t>(0, e[i] + DX[i] * sx + DY[i] * sy) * inv_total);
      const float iw = l[0] * a.inv_w + l[1] * b.inv_w + l[2] * c.inv_w;
      const float w = iw > 0 ? 1.0f / iw : 0.0f;
      float attr[kAttr];
      for (int k = 0; k < kAttr; ++k) attr[k] = (l[0] * A[0][k] + l[1] * A[1][k] + l[2] * A[2][k]) * w;
      float texel[3] = {1, 1, 1};
      if (texture) texture->sample_lod(attr[0], attr[1], lod, texel);
      uint8_t rgb[3];
      for (int ch = 0; ch < 3; ++ch) {
        float value = texel[ch] * attr[2 + ch] + attr[5 + ch];
        value = value < 0 ? 0 : (value > 1 ? 1 : value);
        rgb[ch] = static_cast<uint8_t>(value * 255.0f + 0.5f);
      }
      uint8_t* cs[4] = {c0 + 6 * px, c0 + 6 * px + 3, c1 + 6 * px, c1 + 6 * px + 3};
      for (int k = 0; k < 4; ++k)
        if (mask & (1u << k)) {
          *zs[k] = iws[k];
          cs[k][0] = rgb[0];
          cs[k][1] = rgb[1];
          cs[k][2] = rgb[2];
          ++samples_written_;
        }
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


namespace facet::exporter::synth {

float Rasterizer::sample_depth_at(float x_px, float y_px) const {
  const int sx = static_cast<int>(std::floor((x_px - static_cast<float>(rect_.x0)) * kSupersample));
  const int sy = static_cast<int>(std::floor((y_px - static_cast<float>(rect_.y0)) * kSupersample));
  if (sx < 0 || sy < 0 || sx >= sw_ || sy >= sh_) return std::numeric_limits<float>::infinity();
  const float iw = inv_w_[static_cast<size_t>(sy) * sw_ + sx];
  return iw > 0 ? 1.0f / iw : std::numeric_limits<float>::infinity();
}

}  // namespace facet::exporter::synth
