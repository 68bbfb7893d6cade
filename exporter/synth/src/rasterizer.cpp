// Software rasterizer (rasterizer.h): edge functions over each triangle's bounding box, coverage
// and a z-buffer on 1/depth per sample of a 2x2 grid, attributes interpolated as attr/w and 1/w
// (linear in screen space) and divided per shaded pixel, which makes the texturing perspective
// correct.
#include "rasterizer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace facet::exporter::synth {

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

const Texture& Texture::level(int level) const {
  level = std::min(level, static_cast<int>(mips.size()));
  return level <= 0 ? *this : mips[static_cast<size_t>(level - 1)];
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
  // Only the depth is cleared: resolve() takes the background for every sample no triangle wrote.
  inv_w_.assign(static_cast<size_t>(sw_) * sh_, 0.0f);
  rgb_.resize(static_cast<size_t>(sw_) * sh_ * 3);
  background_ = background;
  samples_written_ = 0;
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

namespace {

// Four 32-bit lanes (the 2x2 samples of a pixel, or four attributes); GCC/Clang vector extensions,
// SSE2 on x86-64, plain code elsewhere.
typedef float F4 __attribute__((vector_size(16)));

// Round to nearest (ties to even) without a library call; |v| is far below 2^62 here.
inline int64_t round_to_int64(double v) { return static_cast<int64_t>(std::nearbyint(v)); }

// Nearest mip level for a texel-to-pixel area ratio r: the level L with 0.5 log2 r in
// [L - 0.5, L + 0.5), i.e. r >= 2 * 4^(L - 1) for every level up to L, without a logarithm.
inline int mip_level(double r, int levels) {
  int level = 0;
  for (double threshold = 2.0; level < levels && r >= threshold; threshold *= 4.0) ++level;
  return level;
}

// Bilinear RGB lookup in integer arithmetic (8-bit weights) at texel coordinates already clamped
// to [0, w - 1] x [0, h - 1]; the result is 0..255 * 65536 per channel.
inline void bilinear_fixed(const Texture& t, float fx, float fy, int32_t out[3]) {
  const int ix = static_cast<int>(fx * 256.0f), iy = static_cast<int>(fy * 256.0f);
  const int x0 = ix >> 8, y0 = iy >> 8;
  const int tx = ix & 255, ty = iy & 255;
  const int dx = x0 + 1 < t.width ? 3 : 0;
  const size_t dy = y0 + 1 < t.height ? static_cast<size_t>(t.width) * 3 : 0;
  const uint8_t* p00 = &t.rgb[(static_cast<size_t>(y0) * t.width + x0) * 3];
  const uint8_t* p10 = p00 + dy;
  for (int c = 0; c < 3; ++c) {
    const int top = p00[c] * (256 - tx) + p00[c + dx] * tx;
    const int bottom = p10[c] * (256 - tx) + p10[c + dx] * tx;
    out[c] = top * (256 - ty) + bottom * ty;
  }
}

#if defined(__SSE2__)
// The same lookup as bilinear_fixed, the three channels in the lanes of one register, scaled to
// 0..1 (lanes r g b -). A texel is read as 4 bytes where the image has a byte after it.
inline __m128i load_texel(const uint8_t* p, const uint8_t* end) {
  uint32_t v;
  if (p + 4 <= end) std::memcpy(&v, p, 4);
  else v = static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) | (static_cast<uint32_t>(p[2]) << 16);
  return _mm_cvtsi32_si128(static_cast<int>(v));
}

inline __m128 bilinear_sse(const Texture& t, float fx, float fy) {
  const int ix = static_cast<int>(fx * 256.0f), iy = static_cast<int>(fy * 256.0f);
  const int x0 = ix >> 8, y0 = iy >> 8;
  const int tx = ix & 255, ty = iy & 255;
  const int dx = x0 + 1 < t.width ? 3 : 0;
  const size_t dy = y0 + 1 < t.height ? static_cast<size_t>(t.width) * 3 : 0;
  const uint8_t* end = t.rgb.data() + t.rgb.size();
  const uint8_t* p00 = &t.rgb[(static_cast<size_t>(y0) * t.width + x0) * 3];
  const uint8_t* p10 = p00 + dy;
  const __m128i zero = _mm_setzero_si128();
  // Bytes (left, right) per channel as 16-bit pairs, times (256 - tx, tx), summed: 32-bit lanes.
  const __m128i wx = _mm_set1_epi32((tx << 16) | (256 - tx));
  const __m128i top = _mm_madd_epi16(_mm_unpacklo_epi8(_mm_unpacklo_epi8(load_texel(p00, end), load_texel(p00 + dx, end)), zero), wx);
  const __m128i bottom = _mm_madd_epi16(_mm_unpacklo_epi8(_mm_unpacklo_epi8(load_texel(p10, end), load_texel(p10 + dx, end)), zero), wx);
  // top (256 - ty) + bottom ty < 2^24: exact in float.
  const __m128 mixed = _mm_add_ps(_mm_mul_ps(_mm_cvtepi32_ps(top), _mm_set1_ps(static_cast<float>(256 - ty))),
                                  _mm_mul_ps(_mm_cvtepi32_ps(bottom), _mm_set1_ps(static_cast<float>(ty))));
  return _mm_mul_ps(mixed, _mm_set1_ps(1.0f / (255.0f * 65536.0f)));
}
#endif

}  // namespace

void Texture::sample(float u, float v, float out[3]) const {
  const float fx = std::min(std::max(u * static_cast<float>(width) - 0.5f, 0.0f), static_cast<float>(width - 1));
  const float fy = std::min(std::max(v * static_cast<float>(height) - 0.5f, 0.0f), static_cast<float>(height - 1));
  int32_t t[3];
  bilinear_fixed(*this, fx, fy, t);
  for (int c = 0; c < 3; ++c) out[c] = static_cast<float>(t[c]) * (1.0f / (255.0f * 65536.0f));
}

void Texture::sample_lod(float u, float v, float lod, float out[3]) const {
  // The nearest level (the level of detail is constant over a triangle, and triangles are a few
  // pixels large: one bilinear lookup per shaded pixel).
  level(static_cast<int>(lod + 0.5f)).sample(u, v, out);
}

void Rasterizer::draw_triangle(const RasterVertex& a, const RasterVertex& b, const RasterVertex& c,
                               const Texture* texture) {
  // Vertices in fixed point (1/256 pixel) relative to the target rectangle: the coverage tests
  // below are exact integer arithmetic, so a sample on an edge shared by two triangles belongs to
  // exactly one of them (top-left rule) and meshes are watertight.
  constexpr int64_t kSub = 256;
  const float ox = static_cast<float>(rect_.x0), oy = static_cast<float>(rect_.y0);
  auto fix = [](float v) { return round_to_int64(static_cast<double>(v) * kSub); };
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
  // Per edge: the sample offsets with the top-left bias (a sample exactly on an edge counts only
  // for top and left edges), their maximum, and the offset of the pixel centre (unbiased).
  int64_t off[3][4], off_max[3], off_centre[3];
  for (int i = 0; i < 3; ++i) {
    const int64_t ex = -DY[i], ey = DX[i];
    const int64_t bias = ((ey > 0) || (ey == 0 && ex < 0)) ? 0 : -1;
    off_max[i] = std::numeric_limits<int64_t>::min();
    for (int k = 0; k < 4; ++k) {
      off[i][k] = DX[i] * kSx[k] + DY[i] * kSy[k] + bias;
      off_max[i] = std::max(off_max[i], off[i][k]);
    }
    off_centre[i] = DX[i] * (kSub / 2) + DY[i] * (kSub / 2);
  }
  // The per-pixel loop runs on 32-bit edge values when every value it forms fits (they lie between
  // the edge function's extremes over the bounding box widened by one pixel), on 64-bit ones for
  // the rare triangle too large for that.
  // Each E_i vanishes at its edge's end points, which lie in the triangle's (unclipped) bounding
  // box, so over the box widened by a pixel |E_i| <= |DX_i| width + |DY_i| height.
  const int64_t box_w = std::max({X0, X1, X2}) - std::min({X0, X1, X2}) + 2 * kSub;
  const int64_t box_h = std::max({Y0, Y1, Y2}) - std::min({Y0, Y1, Y2}) + 2 * kSub;
  int64_t extreme = 0;
  for (int i = 0; i < 3; ++i) extreme = std::max(extreme, std::abs(DX[i]) * box_w + std::abs(DY[i]) * box_h + kSub * kSub);
  const double inv_total = -1.0 / static_cast<double>(area);   // barycentric l_i = E_i * inv_total
  // 1/w and the attributes premultiplied by 1/w as planes over pixel coordinates (relative to the
  // rectangle): value(x, y) = gx x + gy y + g0.
  const RasterVertex* vs[3] = {&a, &b, &c};
  double plane_x[9] = {}, plane_y[9] = {}, plane_0[9] = {};
  for (int i = 0; i < 3; ++i) {
    const RasterVertex& v = *vs[i];
    const double w = v.inv_w;
    const double attr[9] = {w, v.u * w, v.v * w, v.mul[0] * w, v.mul[1] * w, v.mul[2] * w, v.add[0] * w,
                            v.add[1] * w, v.add[2] * w};
    const double gx = static_cast<double>(DX[i] * kSub) * inv_total, gy = static_cast<double>(DY[i] * kSub) * inv_total;
    const double g0 = static_cast<double>(C[i]) * inv_total;
    for (int k = 0; k < 9; ++k) {
      plane_x[k] += gx * attr[k];
      plane_y[k] += gy * attr[k];
      plane_0[k] += g0 * attr[k];
    }
  }
  const float iw_dx = static_cast<float>(plane_x[0]), iw_dy = static_cast<float>(plane_y[0]);
  const float iw_c = static_cast<float>(plane_0[0]);
  F4 iw_off;
  for (int k = 0; k < 4; ++k)
    iw_off[k] = (iw_dx * static_cast<float>(kSx[k]) + iw_dy * static_cast<float>(kSy[k])) / static_cast<float>(kSub);
  // Attribute planes in two groups of four: (u, v, mul r, mul g) and (mul b, add r, add g, add b).
  F4 ax[2], ay[2], a0[2];
  for (int k = 0; k < 8; ++k) {
    ax[k / 4][k % 4] = static_cast<float>(plane_x[k + 1]);
    ay[k / 4][k % 4] = static_cast<float>(plane_y[k + 1]);
    a0[k / 4][k % 4] = static_cast<float>(plane_0[k + 1]);
  }
  // Level of detail for the whole triangle: texels per pixel from the areas in both spaces.
  const Texture* level = nullptr;
  [[maybe_unused]] float tex_w = 0, tex_h = 0, tex_max_x = 0, tex_max_y = 0;   // the SSE2 path clamps with these
  if (texture) {
    const double tw = texture->width, th = texture->height;
    const double uv_area = std::abs((b.u - a.u) * (c.v - a.v) - (b.v - a.v) * (c.u - a.u)) * tw * th;
    const double px_area = -static_cast<double>(area) / (kSub * kSub);
    level = &texture->level(mip_level(uv_area / px_area, static_cast<int>(texture->mips.size())));
    tex_w = static_cast<float>(level->width);
    tex_h = static_cast<float>(level->height);
    tex_max_x = static_cast<float>(level->width - 1);
    tex_max_y = static_cast<float>(level->height - 1);
  }
  static constexpr uint8_t kBits[16] = {0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4};
  static constexpr float kSampleX[5] = {0.25f, 0.75f, 0.25f, 0.75f, 0.5f};
  static constexpr float kSampleY[5] = {0.25f, 0.25f, 0.75f, 0.75f, 0.5f};
  auto scan = [&](auto lane_tag) {
    using T = decltype(lane_tag);
    const T step[3] = {static_cast<T>(DX[0] * kSub), static_cast<T>(DX[1] * kSub), static_cast<T>(DX[2] * kSub)};
    T off4[3][4];
    T omax[3], ocen[3];
    for (int i = 0; i < 3; ++i) {
      for (int k = 0; k < 4; ++k) off4[i][k] = static_cast<T>(off[i][k]);
      omax[i] = static_cast<T>(off_max[i]);
      ocen[i] = static_cast<T>(off_centre[i]);
    }
    // Bit k set when sample k is inside all three edges (the scalar form of the SSE2 test).
    auto covered = [&off4](const T* ev) {
      unsigned bits = 0;
      for (int k = 0; k < 4; ++k)
        if (ev[0] + off4[0][k] >= 0 && ev[1] + off4[1][k] >= 0 && ev[2] + off4[2][k] >= 0) bits |= 1u << k;
      return bits;
    };
#if defined(__SSE2__)
    alignas(16) int32_t off32[3][4];
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 4; ++k) off32[i][k] = static_cast<int32_t>(off[i][k]);
    const __m128i off_sse[3] = {_mm_load_si128(reinterpret_cast<const __m128i*>(off32[0])),
                                _mm_load_si128(reinterpret_cast<const __m128i*>(off32[1])),
                                _mm_load_si128(reinterpret_cast<const __m128i*>(off32[2]))};
    const __m128 iw_off_sse = iw_off;
#endif
    for (int py = miny; py <= maxy; ++py) {
      T e[3];
      for (int i = 0; i < 3; ++i) e[i] = static_cast<T>(DX[i] * (minx * kSub) + DY[i] * (py * kSub) + C[i]);
      const float fy = static_cast<float>(py);
      float* z0 = &inv_w_[static_cast<size_t>(2 * py) * sw_];
      float* z1 = z0 + sw_;
      uint8_t* c0 = &rgb_[static_cast<size_t>(2 * py) * sw_ * 3];
      uint8_t* c1 = c0 + static_cast<size_t>(sw_) * 3;
      bool entered = false;
      for (int px = minx; px <= maxx; ++px, e[0] += step[0], e[1] += step[1], e[2] += step[2]) {
        // No sample of this pixel can be inside: skip it; past the triangle (it is convex): next row.
        if (e[0] + omax[0] < 0 || e[1] + omax[1] < 0 || e[2] + omax[2] < 0) {
          if (entered) break;
          continue;
        }
        entered = true;
        // Coverage of the four samples (no edge value negative) and the depth test, four lanes.
        const float iw_pixel = iw_dx * static_cast<float>(px) + iw_dy * fy + iw_c;
#if defined(__SSE2__)
        __m128 iws, old, pass;
        unsigned mask;
        if constexpr (sizeof(T) == 4) {
          const __m128i any_negative =
              _mm_or_si128(_mm_or_si128(_mm_add_epi32(_mm_set1_epi32(e[0]), off_sse[0]), _mm_add_epi32(_mm_set1_epi32(e[1]), off_sse[1])),
                           _mm_add_epi32(_mm_set1_epi32(e[2]), off_sse[2]));
          iws = _mm_add_ps(_mm_set1_ps(iw_pixel), iw_off_sse);
          old = _mm_loadh_pi(_mm_castpd_ps(_mm_load_sd(reinterpret_cast<const double*>(z0 + 2 * px))),
                             reinterpret_cast<const __m64*>(z1 + 2 * px));
          pass = _mm_andnot_ps(_mm_castsi128_ps(_mm_srai_epi32(any_negative, 31)), _mm_cmpgt_ps(iws, old));
          mask = static_cast<unsigned>(_mm_movemask_ps(pass));
        } else {
          const unsigned inside = covered(e);
          iws = _mm_add_ps(_mm_set1_ps(iw_pixel), iw_off_sse);
          old = _mm_loadh_pi(_mm_castpd_ps(_mm_load_sd(reinterpret_cast<const double*>(z0 + 2 * px))),
                             reinterpret_cast<const __m64*>(z1 + 2 * px));
          const unsigned nearer = static_cast<unsigned>(_mm_movemask_ps(_mm_cmpgt_ps(iws, old)));
          mask = inside & nearer;
          pass = _mm_castsi128_ps(_mm_set_epi32(mask & 8 ? -1 : 0, mask & 4 ? -1 : 0, mask & 2 ? -1 : 0, mask & 1 ? -1 : 0));
        }
        if (!mask) continue;
#else
        const unsigned inside = covered(e);
        const F4 iws = iw_pixel + iw_off;
        const float old[4] = {z0[2 * px], z0[2 * px + 1], z1[2 * px], z1[2 * px + 1]};
        unsigned mask = 0;
        for (int k = 0; k < 4; ++k)
          if ((inside >> k & 1u) && iws[k] > old[k]) mask |= 1u << k;
        if (!mask) continue;
#endif
        // Shading point: the pixel centre when inside, else the first visible sample.
        int sp = 4;
        if (e[0] + ocen[0] < 0 || e[1] + ocen[1] < 0 || e[2] + ocen[2] < 0) sp = __builtin_ctz(mask);
        const float sx = static_cast<float>(px) + kSampleX[sp], sy = fy + kSampleY[sp];
        const float iw = iw_dx * sx + iw_dy * sy + iw_c;
        const float w = iw > 0 ? 1.0f / iw : 0.0f;
        const F4 g0 = (ax[0] * sx + ay[0] * sy + a0[0]) * w;   // u, v, mul r, mul g
        const F4 g1 = (ax[1] * sx + ay[1] * sy + a0[1]) * w;   // mul b, add r, add g, add b
#if defined(__SSE2__)
        // colour = texel * mul + add per channel, clamped to [0, 1], rounded to 8 bits (lanes r g b -).
        __m128 texel = _mm_set1_ps(1.0f);
        if (level) {
          const float tx = std::min(std::max(g0[0] * tex_w - 0.5f, 0.0f), tex_max_x);
          const float ty = std::min(std::max(g0[1] * tex_h - 0.5f, 0.0f), tex_max_y);
          texel = bilinear_sse(*level, tx, ty);
        }
        const __m128 mul = _mm_set_ps(0.0f, g1[0], g0[3], g0[2]);
        const __m128 add = _mm_set_ps(0.0f, g1[3], g1[2], g1[1]);
        const __m128 value = _mm_min_ps(_mm_max_ps(_mm_add_ps(_mm_mul_ps(texel, mul), add), _mm_setzero_ps()), _mm_set1_ps(1.0f));
        alignas(16) int32_t q[4];
        _mm_store_si128(reinterpret_cast<__m128i*>(q),
                        _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(value, _mm_set1_ps(255.0f)), _mm_set1_ps(0.5f))));
        const uint8_t rgb[3] = {static_cast<uint8_t>(q[0]), static_cast<uint8_t>(q[1]), static_cast<uint8_t>(q[2])};
#else
        float texel[3] = {1, 1, 1};
        if (level) level->sample(g0[0], g0[1], texel);
        const float mul[3] = {g0[2], g0[3], g1[0]};
        const float add[3] = {g1[1], g1[2], g1[3]};
        uint8_t rgb[3];
        for (int ch = 0; ch < 3; ++ch) {
          float value = texel[ch] * mul[ch] + add[ch];
          value = value < 0 ? 0 : (value > 1 ? 1 : value);
          rgb[ch] = static_cast<uint8_t>(value * 255.0f + 0.5f);
        }
#endif
        uint8_t* cs[4] = {c0 + 6 * px, c0 + 6 * px + 3, c1 + 6 * px, c1 + 6 * px + 3};
#if defined(__SSE2__)
        const __m128 z = _mm_or_ps(_mm_and_ps(pass, iws), _mm_andnot_ps(pass, old));
        _mm_storel_pi(reinterpret_cast<__m64*>(z0 + 2 * px), z);
        _mm_storeh_pi(reinterpret_cast<__m64*>(z1 + 2 * px), z);
#else
        float* zs[4] = {z0 + 2 * px, z0 + 2 * px + 1, z1 + 2 * px, z1 + 2 * px + 1};
#endif
        for (int k = 0; k < 4; ++k)
          if (mask & (1u << k)) {
#if !defined(__SSE2__)
            *zs[k] = iws[k];
#endif
            cs[k][0] = rgb[0];
            cs[k][1] = rgb[1];
            cs[k][2] = rgb[2];
          }
        samples_written_ += kBits[mask];
      }
    }
  };
  if (extreme < (int64_t{1} << 30)) scan(int32_t{});
  else scan(int64_t{});
}

void Rasterizer::resolve(uint8_t* bgr) const {
  static_assert(kSupersample == 2, "resolve() averages 2x2 samples");
  const uint8_t kBlack[3] = {0, 0, 0};
  for (int y = rect_.y0; y < rect_.y1; ++y) {
    const size_t sy = static_cast<size_t>(y - rect_.y0) * 2;
    const float* z0 = &inv_w_[sy * sw_];
    const float* z1 = z0 + sw_;
    const uint8_t* c0 = &rgb_[sy * sw_ * 3];
    const uint8_t* c1 = c0 + static_cast<size_t>(sw_) * 3;
    uint8_t* o = &bgr[(static_cast<size_t>(y) * width_ + rect_.x0) * 3];
    const uint8_t* back = background_ ? &(*background_)[(static_cast<size_t>(y) * width_ + rect_.x0) * 3] : nullptr;
    for (int x = 0; x < rw_; ++x, o += 3) {
      const uint8_t* bg = back ? back + 3 * x : kBlack;
      const uint8_t* s[4] = {c0 + 6 * x, c0 + 6 * x + 3, c1 + 6 * x, c1 + 6 * x + 3};
      const float z[4] = {z0[2 * x], z0[2 * x + 1], z1[2 * x], z1[2 * x + 1]};
      int sum[3] = {2, 2, 2};   // rounding of the division by 4
      for (int k = 0; k < 4; ++k) {
        const uint8_t* p = z[k] > 0 ? s[k] : bg;
        sum[0] += p[0];
        sum[1] += p[1];
        sum[2] += p[2];
      }
      o[0] = static_cast<uint8_t>(sum[2] >> 2);
      o[1] = static_cast<uint8_t>(sum[1] >> 2);
      o[2] = static_cast<uint8_t>(sum[0] >> 2);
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
