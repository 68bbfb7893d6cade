// SynthesizeJob: CPU synthesis of one frame (paper eq. 14-17 and section 5).
//
// Order of work, all inside the caller's workspace:
//  1. frame geometry (eq. 8, 12, 13) and the view blend rho (eq. 14);
//  2. per view in use, the layout texels that the front-facing target triangles will sample are
//     found (row spans of each layout triangle, dilated for the bilinear footprint), and only those
//     are blended over the prototypes with non-zero weight (eq. 3 / 15-16 in the shared layout;
//     sRGB-encoded values, weights quantized to 1/256 with an exact sum of 256);
//  3. background (background frame, else reference frame, of the view nearer the camera itself,
//     ViewBlend::background_view) and the rigid part: its triangles warped from the reference
//     frames through their UVs, far to near. Where both views texture a triangle, the dominant
//     view's reference frame and the other view's warped into it at load (the canvas,
//     avatar_data.h) are blended once by rho over the texels the front-facing triangles touch,
//     and each pixel samples that blend once; pixels that opaque non-rigid triangles will replace
//     are not drawn;
//  4. the non-rigid triangles warped piecewise-affinely from the blended layouts, far to near
//     (painter's algorithm handles the occlusion of eq. 12-13), views mixed by rho, composited with
//     the feathered mask as alpha (triangles whose masks are 255 wherever they sample are stored
//     without it).
#include "facet/synthesize.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>

#include "avatar_data.h"
#include "frame_geometry.h"
#include "simd.h"

namespace facet {

namespace {

struct ActiveWeight {
  uint32_t index;
  uint32_t q;  // weight * 256
};

// Largest-remainder quantization of weights (sum 1) to integers summing to exactly 256; returns
// the number of non-zero ones written to out (index order).
uint32_t quantize_weights(const float* w, uint32_t n, ActiveWeight* out) {
  uint32_t total = 0, count = 0;
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t q = static_cast<uint32_t>(w[i] * 256.0f);
    out[i] = {i, q};
    total += q;
  }
  while (total < 256) {  // at most n rounds; give the unit to the largest remainder
    uint32_t best = 0;
    float best_r = -1.0f;
    for (uint32_t i = 0; i < n; ++i) {
      const float r = w[i] * 256.0f - static_cast<float>(out[i].q);
      if (r > best_r) best_r = r, best = i;
    }
    ++out[best].q;
    ++total;
  }
  while (total > 256) {  // float rounding can overshoot by a unit
    uint32_t best = 0;
    for (uint32_t i = 1; i < n; ++i)
      if (out[i].q > out[best].q) best = i;
    --out[best].q;
    --total;
  }
  for (uint32_t i = 0; i < n; ++i)
    if (out[i].q > 0) out[count++] = out[i];
  return count;
}

// Bilinear sampler over an 8-bit image with `C` channels, coordinates in 16.16 fixed point of
// texel space (pixel coordinate - 0.5), clamped to the image.
struct Sampler {
  const uint8_t* pixels;
  int width, height, stride;
  int32_t max_x, max_y;  // (W - 1) << 16 - 1
  Sampler(const uint8_t* p, int w, int h, int channels)
      : pixels(p), width(w), height(h), stride(w * channels), max_x(((w - 1) << 16) - 1), max_y(((h - 1) << 16) - 1) {}
};

// A per-pixel step of the affine map (texels per pixel) in 16.16 fixed point, clamped to the int32
// range so that the conversion is defined for a triangle seen nearly edge-on (the same value as a
// plain conversion wherever that is defined). Steps are added with step_fixed, which wraps.
inline int32_t to_step(float a) {
  const float s = a * 65536.0f;
  if (!(s > -2147483648.0f)) return INT32_MIN;
  if (!(s < 2147483648.0f)) return INT32_MAX;
  return static_cast<int32_t>(s);
}

inline int32_t to_fixed(float v) {
  // Texel space (v - 0.5), clamped far outside so the int conversion is defined.
  const float f = std::min(std::max(v - 0.5f, -4.0f), 20000.0f);
  return static_cast<int32_t>(f * 65536.0f);
}

template <int C>
inline void bilinear(const Sampler& s, int32_t fu, int32_t fv, uint32_t out[C]) {
  fu = std::min(std::max(fu, 0), s.max_x);
  fv = std::min(std::max(fv, 0), s.max_y);
  const int x0 = fu >> 16, y0 = fv >> 16;
  const uint32_t fx = static_cast<uint32_t>(fu >> 8) & 255u, fy = static_cast<uint32_t>(fv >> 8) & 255u;
  const uint8_t* r0 = s.pixels + static_cast<size_t>(y0) * s.stride + x0 * C;
  const uint8_t* r1 = r0 + s.stride;
  for (int c = 0; c < C; ++c) {
    const uint32_t top = r0[c] * (256u - fx) + r0[c + C] * fx;
    const uint32_t bot = r1[c] * (256u - fx) + r1[c + C] * fx;
    out[c] = (top * (256u - fy) + bot * fy + 32768u) >> 16;  // 0..255
  }
}

// sizeof(T) bytes from any address (texel fetches; plain loads measured faster than gathers).
template <class T>
inline T load_bytes(const uint8_t* p) {
  T w;
  std::memcpy(&w, p, sizeof(T));
  return w;
}

#if FACET_HAVE_AVX2
// Eight bilinear RGB samples of the 3-channel image of `s` at fixed-point texel coordinates
// (fu, fv) — bit for bit the scalar bilinear<3>: the same clamps, the same integer weights, the
// same rounding. Channel c of the result is in out[c] (32-bit lanes, 0..255). Reads 8 bytes at a
// texel (two past its right neighbour), which the images' padding allows.
__attribute__((target("avx2"))) inline void bilinear8_rgb(const Sampler& s, __m256i fu, __m256i fv, __m256i out[3]) {
  fu = _mm256_min_epi32(_mm256_max_epi32(fu, _mm256_setzero_si256()), _mm256_set1_epi32(s.max_x));
  fv = _mm256_min_epi32(_mm256_max_epi32(fv, _mm256_setzero_si256()), _mm256_set1_epi32(s.max_y));
  const __m256i x0 = _mm256_srai_epi32(fu, 16), y0 = _mm256_srai_epi32(fv, 16);
  const __m256i b255 = _mm256_set1_epi32(255);
  const __m256i fx = _mm256_and_si256(_mm256_srai_epi32(fu, 8), b255);
  const __m256i fy = _mm256_and_si256(_mm256_srai_epi32(fv, 8), b255);
  const __m256i k256 = _mm256_set1_epi32(256);
  // Horizontal weights as 16-bit pairs (256 - fx, fx) for madd.
  const __m256i wx = _mm256_or_si256(_mm256_sub_epi32(k256, fx), _mm256_slli_epi32(fx, 16));
  const __m256i wy0 = _mm256_sub_epi32(k256, fy);
  const __m256i idx = _mm256_add_epi32(_mm256_mullo_epi32(y0, _mm256_set1_epi32(s.stride)),
                                       _mm256_add_epi32(x0, _mm256_add_epi32(x0, x0)));
  // One 8-byte load holds a texel and its right neighbour (R G B R' G' B' . .); a row of eight
  // samples is two vectors of four loads, in the order (0 1 4 5 | 2 3 6 7) so that the per-lane
  // byte shuffles and 64-bit unpacks below come out in pixel order again. Plain loads measured
  // faster here than 64-bit gathers.
  alignas(32) int32_t ix[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(ix), idx);
  const uint8_t* p0 = s.pixels;
  const uint8_t* p1 = s.pixels + s.stride;
  const auto ld = [](const uint8_t* p) { return load_bytes<long long>(p); };
  const __m256i t0a = _mm256_setr_epi64x(ld(p0 + ix[0]), ld(p0 + ix[1]), ld(p0 + ix[4]), ld(p0 + ix[5]));
  const __m256i t0b = _mm256_setr_epi64x(ld(p0 + ix[2]), ld(p0 + ix[3]), ld(p0 + ix[6]), ld(p0 + ix[7]));
  const __m256i t1a = _mm256_setr_epi64x(ld(p1 + ix[0]), ld(p1 + ix[1]), ld(p1 + ix[4]), ld(p1 + ix[5]));
  const __m256i t1b = _mm256_setr_epi64x(ld(p1 + ix[2]), ld(p1 + ix[3]), ld(p1 + ix[6]), ld(p1 + ix[7]));
  // Per 128-bit lane (two texel pairs): dwords (left | right << 16) of channel 0 for both, then of
  // channel 1; a second shuffle gives channel 2.
  const __m256i sh01 = _mm256_setr_epi8(0, -1, 3, -1, 8, -1, 11, -1, 1, -1, 4, -1, 9, -1, 12, -1,
                                        0, -1, 3, -1, 8, -1, 11, -1, 1, -1, 4, -1, 9, -1, 12, -1);
  const __m256i sh2 = _mm256_setr_epi8(2, -1, 5, -1, 10, -1, 13, -1, -1, -1, -1, -1, -1, -1, -1, -1,
                                       2, -1, 5, -1, 10, -1, 13, -1, -1, -1, -1, -1, -1, -1, -1, -1);
  __m256i pairs[2][3];
  const __m256i* ta[2] = {&t0a, &t1a};
  const __m256i* tb[2] = {&t0b, &t1b};
  for (int r = 0; r < 2; ++r) {
    const __m256i a01 = _mm256_shuffle_epi8(*ta[r], sh01), b01 = _mm256_shuffle_epi8(*tb[r], sh01);
    const __m256i a2 = _mm256_shuffle_epi8(*ta[r], sh2), b2 = _mm256_shuffle_epi8(*tb[r], sh2);
    pairs[r][0] = _mm256_unpacklo_epi64(a01, b01);
    pairs[r][1] = _mm256_unpackhi_epi64(a01, b01);
    pairs[r][2] = _mm256_unpacklo_epi64(a2, b2);
  }
  const __m256i round = _mm256_set1_epi32(32768);
  for (int ch = 0; ch < 3; ++ch) {
    // madd with (256 - fx, fx): left (256 - fx) + right fx, per row; then the rows by fy.
    const __m256i top = _mm256_madd_epi16(pairs[0][ch], wx);
    const __m256i bot = _mm256_madd_epi16(pairs[1][ch], wx);
    const __m256i v = _mm256_add_epi32(_mm256_add_epi32(_mm256_mullo_epi32(top, wy0), _mm256_mullo_epi32(bot, fy)), round);
    out[ch] = _mm256_srli_epi32(v, 16);
  }
}

// Rigid-part pixels of one span, eight at a time (the last group partly): the views' samples mixed
// by q (of 256), written as RGB or RGBA, the same values as the scalar loop. The lanes start at
// fu + lane du (lane_du) and step by su; likewise v.
template <int C>
__attribute__((target("avx2"), always_inline)) inline void rigid_span_avx2(
    const Sampler* const samplers[2], int nv, const uint32_t q[2], const int32_t fu[2], const int32_t fv[2],
    const __m256i lane_du[2], const __m256i lane_dv[2], const __m256i su[2], const __m256i sv[2], int count,
    uint8_t* dst) {
  __m256i u[2], v[2];
  for (int i = 0; i < nv; ++i) {
    u[i] = _mm256_add_epi32(_mm256_set1_epi32(fu[i]), lane_du[i]);
    v[i] = _mm256_add_epi32(_mm256_set1_epi32(fv[i]), lane_dv[i]);
  }
  const __m256i q0 = _mm256_set1_epi32(static_cast<int>(q[0])), q1 = _mm256_set1_epi32(static_cast<int>(q[1]));
  const __m256i r128 = _mm256_set1_epi32(128);
  // Packs the low byte of lanes 0, 1, 2 of each pixel (after OR-ing channels) to 12 bytes per half.
  const __m256i pack3 = _mm256_setr_epi8(0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1,
                                         0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1);
  int done = 0;
  for (; done < count; done += 8) {
    const int n = std::min(8, count - done);   // lanes past the span sample clamped texels, unused
    __m256i c0[3];
    bilinear8_rgb(*samplers[0], u[0], v[0], c0);
    if (nv == 2) {
      __m256i c1[3];
      bilinear8_rgb(*samplers[1], u[1], v[1], c1);
      for (int ch = 0; ch < 3; ++ch)
        c0[ch] = _mm256_srli_epi32(
            _mm256_add_epi32(_mm256_add_epi32(_mm256_mullo_epi32(c0[ch], q0), _mm256_mullo_epi32(c1[ch], q1)), r128), 8);
    }
    __m256i px = _mm256_or_si256(c0[0], _mm256_or_si256(_mm256_slli_epi32(c0[1], 8), _mm256_slli_epi32(c0[2], 16)));
    alignas(32) uint8_t tmp[32];
    if (C == 4) {
      px = _mm256_or_si256(px, _mm256_set1_epi32(static_cast<int>(0xFF000000u)));
      if (n == 8) {
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + 4 * done), px);
      } else {
        _mm256_store_si256(reinterpret_cast<__m256i*>(tmp), px);
        std::memcpy(dst + 4 * done, tmp, static_cast<size_t>(4 * n));
      }
    } else {
      // 24 bytes in pixel order: a whole group stored straight from the register (16 + 8 bytes;
      // a round trip through memory would make the loads wait for the wide store), a partial
      // group as two overlapping fixed-size copies.
      const __m256i packed = _mm256_permutevar8x32_epi32(_mm256_shuffle_epi8(px, pack3),
                                                         _mm256_setr_epi32(0, 1, 2, 4, 5, 6, 3, 7));
      uint8_t* d = dst + 3 * done;
      if (n == 8) {
        _mm_storeu_si128(reinterpret_cast<__m128i*>(d), _mm256_castsi256_si128(packed));
        _mm_storel_epi64(reinterpret_cast<__m128i*>(d + 16), _mm256_extracti128_si256(packed, 1));
        for (int i = 0; i < nv; ++i) u[i] = _mm256_add_epi32(u[i], su[i]), v[i] = _mm256_add_epi32(v[i], sv[i]);
        continue;
      }
      _mm256_store_si256(reinterpret_cast<__m256i*>(tmp), packed);
      const int len = 3 * n;
      if (len >= 16) {
        std::memcpy(d, tmp, 16);
        std::memcpy(d + len - 16, tmp + len - 16, 16);
      } else if (len >= 8) {
        std::memcpy(d, tmp, 8);
        std::memcpy(d + len - 8, tmp + len - 8, 8);
      } else if (len >= 4) {
        std::memcpy(d, tmp, 4);
        std::memcpy(d + len - 4, tmp + len - 4, 4);
      } else {
        std::memcpy(d, tmp, 2);
        d[2] = tmp[2];
      }
    }
    for (int i = 0; i < nv; ++i) u[i] = _mm256_add_epi32(u[i], su[i]), v[i] = _mm256_add_epi32(v[i], sv[i]);
  }
}
#endif

#if FACET_HAVE_AVX2
// Eight bilinear samples of a 1-channel image (the mask), bit for bit bilinear<1>. Reads 4 bytes
// at a texel (the block has data after every mask).
__attribute__((target("avx2"))) inline __m256i bilinear8_grey(const Sampler& s, __m256i fu, __m256i fv) {
  fu = _mm256_min_epi32(_mm256_max_epi32(fu, _mm256_setzero_si256()), _mm256_set1_epi32(s.max_x));
  fv = _mm256_min_epi32(_mm256_max_epi32(fv, _mm256_setzero_si256()), _mm256_set1_epi32(s.max_y));
  const __m256i b255 = _mm256_set1_epi32(255);
  const __m256i fx = _mm256_and_si256(_mm256_srai_epi32(fu, 8), b255);
  const __m256i fy = _mm256_and_si256(_mm256_srai_epi32(fv, 8), b255);
  const __m256i k256 = _mm256_set1_epi32(256);
  const __m256i wx = _mm256_or_si256(_mm256_sub_epi32(k256, fx), _mm256_slli_epi32(fx, 16));
  const __m256i idx = _mm256_add_epi32(_mm256_mullo_epi32(_mm256_srai_epi32(fv, 16), _mm256_set1_epi32(s.stride)),
                                       _mm256_srai_epi32(fu, 16));
  alignas(32) int32_t ix[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(ix), idx);
  const uint8_t* p0 = s.pixels;
  const uint8_t* p1 = s.pixels + s.stride;
  const auto ld = [](const uint8_t* p) { return load_bytes<int>(p); };
  const __m256i r0 = _mm256_setr_epi32(ld(p0 + ix[0]), ld(p0 + ix[1]), ld(p0 + ix[2]), ld(p0 + ix[3]),
                                       ld(p0 + ix[4]), ld(p0 + ix[5]), ld(p0 + ix[6]), ld(p0 + ix[7]));
  const __m256i r1 = _mm256_setr_epi32(ld(p1 + ix[0]), ld(p1 + ix[1]), ld(p1 + ix[2]), ld(p1 + ix[3]),
                                       ld(p1 + ix[4]), ld(p1 + ix[5]), ld(p1 + ix[6]), ld(p1 + ix[7]));
  // Bytes 0 and 1 of each gathered word are the left and right texel: spread to 16-bit pairs.
  const __m256i spread = _mm256_setr_epi8(0, -1, 1, -1, 4, -1, 5, -1, 8, -1, 9, -1, 12, -1, 13, -1,
                                          0, -1, 1, -1, 4, -1, 5, -1, 8, -1, 9, -1, 12, -1, 13, -1);
  const __m256i top = _mm256_madd_epi16(_mm256_shuffle_epi8(r0, spread), wx);
  const __m256i bot = _mm256_madd_epi16(_mm256_shuffle_epi8(r1, spread), wx);
  const __m256i v = _mm256_add_epi32(_mm256_add_epi32(_mm256_mullo_epi32(top, _mm256_sub_epi32(k256, fy)),
                                                      _mm256_mullo_epi32(bot, fy)),
                                     _mm256_set1_epi32(32768));
  return _mm256_srli_epi32(v, 16);
}

// The n (<= 8) pixels at dst with colour col (channel c in col[c]) composited over them by alpha
// (0..255), as the scalar loop does: (col a + dst (255 - a) + 127) / 255, and for RGBA alpha 255
// where alpha > 0, the old alpha elsewhere. Returns the pixels as 32-bit lanes R | G << 8 | B << 16
// (| A << 24).
template <int C>
__attribute__((target("avx2"), always_inline)) inline __m256i composite8(const __m256i col[3], __m256i alpha,
                                                                        const uint8_t* dst, int n) {
  const __m256i b255 = _mm256_set1_epi32(255), r127 = _mm256_set1_epi32(127), one = _mm256_set1_epi32(1);
  const __m256i unpack3 = _mm256_setr_epi8(0, 1, 2, -1, 3, 4, 5, -1, 6, 7, 8, -1, 9, 10, 11, -1,
                                           0, 1, 2, -1, 3, 4, 5, -1, 6, 7, 8, -1, 9, 10, 11, -1);
  alignas(32) uint8_t tmp[32] = {};
  __m256i d;
  if (C == 3 && n == 8) {
    // A whole group read straight from dst: bytes 0-15 and 16-23, the second half (bytes 12-23)
    // put together in registers (a copy through memory would make the loads wait for it).
    const __m128i lo = _mm_loadu_si128(reinterpret_cast<const __m128i*>(dst));
    const __m128i hi = _mm_alignr_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(dst + 16)), lo, 12);
    d = _mm256_shuffle_epi8(_mm256_inserti128_si256(_mm256_castsi128_si256(lo), hi, 1), unpack3);
  } else if (C == 4) {
    std::memcpy(tmp, dst, static_cast<size_t>(C) * n);
    d = _mm256_load_si256(reinterpret_cast<const __m256i*>(tmp));
  } else {
    std::memcpy(tmp, dst, static_cast<size_t>(C) * n);
    const __m128i lo = _mm_loadu_si128(reinterpret_cast<const __m128i*>(tmp));
    const __m128i hi = _mm_loadu_si128(reinterpret_cast<const __m128i*>(tmp + 12));
    d = _mm256_shuffle_epi8(_mm256_inserti128_si256(_mm256_castsi128_si256(lo), hi, 1), unpack3);
  }
  const __m256i a = _mm256_min_epi32(alpha, b255), ia = _mm256_sub_epi32(b255, a);
  __m256i px = _mm256_setzero_si256();
  for (int ch = 0; ch < 3; ++ch) {
    const __m128i sh = _mm_cvtsi32_si128(8 * ch);
    const __m256i dc = _mm256_and_si256(_mm256_srl_epi32(d, sh), b255);
    // x / 255 for x < 65535 as (x + 1 + (x >> 8)) >> 8.
    const __m256i x = _mm256_add_epi32(_mm256_add_epi32(_mm256_mullo_epi32(col[ch], a), _mm256_mullo_epi32(dc, ia)), r127);
    const __m256i o = _mm256_srli_epi32(_mm256_add_epi32(_mm256_add_epi32(x, one), _mm256_srli_epi32(x, 8)), 8);
    px = _mm256_or_si256(px, _mm256_sll_epi32(o, sh));
  }
  if (C == 4) {
    // Alpha 255 where the face was drawn, the old value elsewhere.
    const __m256i drawn = _mm256_cmpgt_epi32(alpha, _mm256_setzero_si256());
    const __m256i old_a = _mm256_and_si256(d, _mm256_set1_epi32(static_cast<int>(0xFF000000u)));
    px = _mm256_or_si256(px, _mm256_blendv_epi8(old_a, _mm256_set1_epi32(static_cast<int>(0xFF000000u)), drawn));
  }
  return px;
}

// Non-rigid pixels of one span, eight at a time: colour from the blended layouts and alpha from
// the masks of the views in use, mixed by q, composited over dst exactly as the scalar loop does
// (alpha 0 keeps dst, 255 replaces it, else (col a + dst (255 - a) + 127) / 255). Opaque: the
// triangle's masks are 255 on every texel its samples touch, so alpha is 255 and the colour is
// stored as it is, without sampling the masks or reading dst. The lanes start at fu + lane du
// (lane_du) and step by su; likewise v.
template <int C, bool Opaque>
__attribute__((target("avx2"), always_inline)) inline void face_span_avx2(
    const Sampler* const colour[2], const Sampler* const mask[2], int nv, const uint32_t q[2], const int32_t fu[2],
    const int32_t fv[2], const __m256i lane_du[2], const __m256i lane_dv[2], const __m256i su[2], const __m256i sv[2],
    int count, uint8_t* dst) {
  __m256i u[2], v[2];
  for (int i = 0; i < nv; ++i) {
    u[i] = _mm256_add_epi32(_mm256_set1_epi32(fu[i]), lane_du[i]);
    v[i] = _mm256_add_epi32(_mm256_set1_epi32(fv[i]), lane_dv[i]);
  }
  const __m256i q0 = _mm256_set1_epi32(static_cast<int>(q[0])), q1 = _mm256_set1_epi32(static_cast<int>(q[1]));
  const __m256i r128 = _mm256_set1_epi32(128), b255 = _mm256_set1_epi32(255);
  const __m256i pack3 = _mm256_setr_epi8(0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1,
                                         0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1);
  for (int done = 0; done < count; done += 8) {
    const int n = std::min(8, count - done);
    uint8_t* out = dst + static_cast<size_t>(C) * done;
    __m256i col[3], alpha = Opaque ? b255 : bilinear8_grey(*mask[0], u[0], v[0]);
    bilinear8_rgb(*colour[0], u[0], v[0], col);
    if (nv == 2) {
      __m256i c1[3];
      bilinear8_rgb(*colour[1], u[1], v[1], c1);
      for (int ch = 0; ch < 3; ++ch)
        col[ch] = _mm256_srli_epi32(
            _mm256_add_epi32(_mm256_add_epi32(_mm256_mullo_epi32(col[ch], q0), _mm256_mullo_epi32(c1[ch], q1)), r128), 8);
      if (!Opaque) {
        const __m256i a1 = bilinear8_grey(*mask[1], u[1], v[1]);
        alpha = _mm256_srli_epi32(
            _mm256_add_epi32(_mm256_add_epi32(_mm256_mullo_epi32(alpha, q0), _mm256_mullo_epi32(a1, q1)), r128), 8);
      }
    }
    for (int i = 0; i < nv; ++i) u[i] = _mm256_add_epi32(u[i], su[i]), v[i] = _mm256_add_epi32(v[i], sv[i]);
    alignas(32) uint8_t tmp[32] = {};
    __m256i px;
    if (Opaque) {
      px = _mm256_or_si256(col[0], _mm256_or_si256(_mm256_slli_epi32(col[1], 8), _mm256_slli_epi32(col[2], 16)));
      if (C == 4) px = _mm256_or_si256(px, _mm256_set1_epi32(static_cast<int>(0xFF000000u)));
    } else {
      if (_mm256_testz_si256(alpha, alpha)) continue;   // nothing of the face on these pixels
      px = composite8<C>(col, alpha, out, n);
    }
    if (C == 4) {
      _mm256_store_si256(reinterpret_cast<__m256i*>(tmp), px);
      std::memcpy(out, tmp, static_cast<size_t>(4 * n));
    } else if (n == 8) {
      const __m256i packed = _mm256_permutevar8x32_epi32(_mm256_shuffle_epi8(px, pack3),
                                                         _mm256_setr_epi32(0, 1, 2, 4, 5, 6, 3, 7));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out), _mm256_castsi256_si128(packed));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(out + 16), _mm256_extracti128_si256(packed, 1));
    } else {
      _mm256_store_si256(reinterpret_cast<__m256i*>(tmp), _mm256_shuffle_epi8(px, pack3));
      std::memcpy(out, tmp, static_cast<size_t>(3 * std::min(n, 4)));
      if (n > 4) std::memcpy(out + 12, tmp + 16, static_cast<size_t>(3 * (n - 4)));
    }
  }
}
#endif

// Blends `active` prototypes (row pointers src[i], weights q[i] of 256, sum 256, each < 256) into
// n bytes of dst: dst[k] = (sum_i q_i src_i[k] + 128) >> 8. The sum fits 16 bits (<= 255 * 256),
// so the accumulation is exact in uint16 lanes; SSE2 keeps 32 bytes of accumulators in
// registers while it walks the prototypes, so each prototype byte is read once and nothing else
// touches memory.
constexpr size_t kPrefetchAheadBytes = 512;

#if FACET_HAVE_AVX2
// blend_row for rows of >= 32 bytes with AVX2: 64 bytes of accumulators per pass, same values.
// Two prototypes per multiply: pmaddubsw takes the weights as the unsigned operand (each 1..255
// once a weight of 256 has taken the copy path) and the texels shifted to signed (v - 128), so a
// pair gives q_i (v_i - 128) + q_j (v_j - 128) exactly. Every partial sum lies in
// [-128 * 256, 127 * 256] because the weights sum to 256, so 16-bit wrap-around additions give the
// exact sum, and adding 128 * 256 + 128 before the shift gives (sum q_i v_i + 128) >> 8, the
// same bytes as one 16-bit multiply per prototype.
__attribute__((target("avx2"))) void blend_row_avx2(const uint8_t* const* src, const uint16_t* q, uint32_t active,
                                                    size_t n, uint8_t* dst) {
  const __m256i bias = _mm256_set1_epi16(static_cast<int16_t>(128 * 256 + 128 - 65536));
  const __m256i flip = _mm256_set1_epi8(static_cast<char>(0x80));
  auto chunk = [&](size_t at, bool wide) __attribute__((target("avx2"))) {
    __m256i lo0 = bias, hi0 = bias, lo1 = bias, hi1 = bias;
    for (uint32_t i = 0; i < active; i += 2) {
      const bool pair = i + 1 < active;
      const uint8_t* a = src[i] + at;
      const uint8_t* b = pair ? src[i + 1] + at : a;
      const __m256i w = _mm256_set1_epi16(static_cast<int16_t>(q[i] | (pair ? q[i + 1] << 8 : 0)));
      _mm_prefetch(reinterpret_cast<const char*>(a + kPrefetchAheadBytes), _MM_HINT_T0);
      _mm_prefetch(reinterpret_cast<const char*>(b + kPrefetchAheadBytes), _MM_HINT_T0);
      const __m256i a0 = _mm256_xor_si256(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(a)), flip);
      const __m256i b0 = _mm256_xor_si256(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(b)), flip);
      lo0 = _mm256_add_epi16(lo0, _mm256_maddubs_epi16(w, _mm256_unpacklo_epi8(a0, b0)));
      hi0 = _mm256_add_epi16(hi0, _mm256_maddubs_epi16(w, _mm256_unpackhi_epi8(a0, b0)));
      if (wide) {
        const __m256i a1 = _mm256_xor_si256(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(a + 32)), flip);
        const __m256i b1 = _mm256_xor_si256(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + 32)), flip);
        lo1 = _mm256_add_epi16(lo1, _mm256_maddubs_epi16(w, _mm256_unpacklo_epi8(a1, b1)));
        hi1 = _mm256_add_epi16(hi1, _mm256_maddubs_epi16(w, _mm256_unpackhi_epi8(a1, b1)));
      }
    }
    // unpacklo/hi and packus all work per 128-bit lane, so the bytes come back in order.
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + at),
                        _mm256_packus_epi16(_mm256_srli_epi16(lo0, 8), _mm256_srli_epi16(hi0, 8)));
    if (wide)
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + at + 32),
                          _mm256_packus_epi16(_mm256_srli_epi16(lo1, 8), _mm256_srli_epi16(hi1, 8)));
  };
  size_t k = 0;
  for (; k + 64 <= n; k += 64) chunk(k, true);
  for (; k + 32 <= n; k += 32) chunk(k, false);
  if (k < n) chunk(n - 32, false);   // the tail: one more chunk ending at n (same values again)
}
#endif

#if FACET_HAVE_AVX512
// blend_row_avx2 with 64-byte vectors: 128 bytes of accumulators per pass, same values.
__attribute__((target(FACET_AVX512_TARGET))) void blend_row_avx512(const uint8_t* const* src, const uint16_t* q,
                                                                  uint32_t active, size_t n, uint8_t* dst) {
  const __m512i bias = _mm512_set1_epi16(static_cast<int16_t>(128 * 256 + 128 - 65536));
  const __m512i flip = _mm512_set1_epi8(static_cast<char>(0x80));
  auto chunk = [&](size_t at, bool wide) __attribute__((target(FACET_AVX512_TARGET))) {
    __m512i lo0 = bias, hi0 = bias, lo1 = bias, hi1 = bias;
    for (uint32_t i = 0; i < active; i += 2) {
      const bool pair = i + 1 < active;
      const uint8_t* a = src[i] + at;
      const uint8_t* b = pair ? src[i + 1] + at : a;
      const __m512i w = _mm512_set1_epi16(static_cast<int16_t>(q[i] | (pair ? q[i + 1] << 8 : 0)));
      _mm_prefetch(reinterpret_cast<const char*>(a + kPrefetchAheadBytes), _MM_HINT_T0);
      _mm_prefetch(reinterpret_cast<const char*>(b + kPrefetchAheadBytes), _MM_HINT_T0);
      const __m512i a0 = _mm512_xor_si512(_mm512_loadu_si512(a), flip);
      const __m512i b0 = _mm512_xor_si512(_mm512_loadu_si512(b), flip);
      lo0 = _mm512_add_epi16(lo0, _mm512_maddubs_epi16(w, _mm512_unpacklo_epi8(a0, b0)));
      hi0 = _mm512_add_epi16(hi0, _mm512_maddubs_epi16(w, _mm512_unpackhi_epi8(a0, b0)));
      if (wide) {
        _mm_prefetch(reinterpret_cast<const char*>(a + 64 + kPrefetchAheadBytes), _MM_HINT_T0);
        _mm_prefetch(reinterpret_cast<const char*>(b + 64 + kPrefetchAheadBytes), _MM_HINT_T0);
        const __m512i a1 = _mm512_xor_si512(_mm512_loadu_si512(a + 64), flip);
        const __m512i b1 = _mm512_xor_si512(_mm512_loadu_si512(b + 64), flip);
        lo1 = _mm512_add_epi16(lo1, _mm512_maddubs_epi16(w, _mm512_unpacklo_epi8(a1, b1)));
        hi1 = _mm512_add_epi16(hi1, _mm512_maddubs_epi16(w, _mm512_unpackhi_epi8(a1, b1)));
      }
    }
    _mm512_storeu_si512(dst + at, _mm512_packus_epi16(_mm512_srli_epi16(lo0, 8), _mm512_srli_epi16(hi0, 8)));
    if (wide) _mm512_storeu_si512(dst + at + 64, _mm512_packus_epi16(_mm512_srli_epi16(lo1, 8), _mm512_srli_epi16(hi1, 8)));
  };
  size_t k = 0;
  for (; k + 128 <= n; k += 128) chunk(k, true);
  for (; k + 64 <= n; k += 64) chunk(k, false);
  if (k < n) chunk(n - 64, false);   // the tail: one more chunk ending at n (same values again)
}
#endif

void blend_row(const uint8_t* const* src, const uint16_t* q, uint32_t active, size_t n, uint8_t* dst) {
  size_t k = 0;
#if FACET_HAVE_AVX512
  if (g_cpu_avx512 && n >= 64) {
    blend_row_avx512(src, q, active, n, dst);
    return;
  }
#endif
#if FACET_HAVE_AVX2
  if (g_cpu_avx2 && n >= 32) {
    blend_row_avx2(src, q, active, n, dst);
    return;
  }
#endif
#if FACET_HAVE_SSE2
  if (n >= 16) {
    const __m128i zero = _mm_setzero_si128(), half = _mm_set1_epi16(128);
    auto chunk32 = [&](size_t at) {
      __m128i a0 = half, a1 = half, a2 = half, a3 = half;
      for (uint32_t i = 0; i < active; ++i) {
        const __m128i w = _mm_set1_epi16(static_cast<int16_t>(q[i]));
        // 32 interleaved streams are more than the hardware prefetchers follow; ask ahead.
        _mm_prefetch(reinterpret_cast<const char*>(src[i] + at + kPrefetchAheadBytes), _MM_HINT_T0);
        const __m128i v0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src[i] + at));
        const __m128i v1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src[i] + at + 16));
        a0 = _mm_add_epi16(a0, _mm_mullo_epi16(_mm_unpacklo_epi8(v0, zero), w));
        a1 = _mm_add_epi16(a1, _mm_mullo_epi16(_mm_unpackhi_epi8(v0, zero), w));
        a2 = _mm_add_epi16(a2, _mm_mullo_epi16(_mm_unpacklo_epi8(v1, zero), w));
        a3 = _mm_add_epi16(a3, _mm_mullo_epi16(_mm_unpackhi_epi8(v1, zero), w));
      }
      _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + at),
                       _mm_packus_epi16(_mm_srli_epi16(a0, 8), _mm_srli_epi16(a1, 8)));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + at + 16),
                       _mm_packus_epi16(_mm_srli_epi16(a2, 8), _mm_srli_epi16(a3, 8)));
    };
    auto chunk16 = [&](size_t at) {
      __m128i a0 = half, a1 = half;
      for (uint32_t i = 0; i < active; ++i) {
        const __m128i w = _mm_set1_epi16(static_cast<int16_t>(q[i]));
        const __m128i v0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src[i] + at));
        a0 = _mm_add_epi16(a0, _mm_mullo_epi16(_mm_unpacklo_epi8(v0, zero), w));
        a1 = _mm_add_epi16(a1, _mm_mullo_epi16(_mm_unpackhi_epi8(v0, zero), w));
      }
      _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + at),
                       _mm_packus_epi16(_mm_srli_epi16(a0, 8), _mm_srli_epi16(a1, 8)));
    };
    for (; k + 32 <= n; k += 32) chunk32(k);
    for (; k + 16 <= n; k += 16) chunk16(k);
    // The tail: one more 16-byte chunk ending at n (it recomputes a few bytes, same values).
    if (k < n) chunk16(n - 16);
    return;
  }
#endif
  for (; k < n; ++k) {
    uint32_t acc = 128;
    for (uint32_t i = 0; i < active; ++i) acc += q[i] * src[i][k];
    dst[k] = static_cast<uint8_t>(acc >> 8);
  }
}

// Blends the prototypes of a view over the marked spans into `blended` (layout-sized RGB).
// rows[] and q[] are scratch for `active` entries.
void blend_spans(const ViewData& v, const int32_t* spans, const ActiveWeight* w, uint32_t active,
                 const uint8_t** rows, uint16_t* q, uint8_t* blended) {
  const int W = static_cast<int>(v.layout.width_px), H = static_cast<int>(v.layout.height_px);
  for (uint32_t i = 0; i < active; ++i) q[i] = static_cast<uint16_t>(w[i].q);
  for (int j = 0; j < H; ++j) {
    const int x0 = spans[2 * j], x1 = spans[2 * j + 1];
    if (x0 > x1) continue;
    const size_t off = (static_cast<size_t>(j) * W + x0) * 3;
    const size_t n = static_cast<size_t>(x1 - x0 + 1) * 3;
    uint8_t* dst = blended + off;
    if (active == 1) {  // one prototype with weight 256: a copy
      std::memcpy(dst, v.prototypes + w[0].index * v.prototype_stride + off, n);
      continue;
    }
    for (uint32_t i = 0; i < active; ++i) rows[i] = v.prototypes + w[i].index * v.prototype_stride + off;
    blend_row(rows, q, active, n, dst);
  }
}

// Weight (of 256) of view 1 for non-rigid triangle t: rho restricted to the views that texture
// the triangle; if none of the views in use does, any view that textures it; else the dominant.
uint32_t triangle_view1_weight(const Avatar::Data& d, uint32_t t, const float rho[2]) {
  float r[2];
  for (int v = 0; v < 2; ++v) r[v] = d.views[v].triangle_in_view[t] ? rho[v] : 0.0f;
  if (r[0] + r[1] <= 0.0f)
    for (int v = 0; v < 2; ++v) r[v] = d.views[v].triangle_in_view[t] ? 1.0f : 0.0f;
  if (r[0] + r[1] <= 0.0f) r[0] = rho[0] >= rho[1] ? 1.0f : 0.0f, r[1] = 1.0f - r[0];
  return static_cast<uint32_t>(std::lround(r[1] / (r[0] + r[1]) * 256.0f));
}

// Merges triangle t's texel spans (found at load: rows row0[t] ... from pair start[t] of spans) into
// the per-row spans `rows` (min of the starts, max of the ends).
inline void merge_triangle_spans(const uint32_t* start, const int32_t* row0, const int32_t* spans, uint32_t t,
                                 int32_t* rows) {
  const int32_t* x = spans + 2 * size_t{start[t]};
  int32_t* row = rows + 2 * static_cast<ptrdiff_t>(row0[t]);
  for (uint32_t j = start[t]; j < start[t + 1]; ++j, x += 2, row += 2) {
    row[0] = std::min(row[0], x[0]);
    row[1] = std::max(row[1], x[1]);
  }
}

struct Output {
  uint8_t* pixels;
  size_t stride;
  int width, height;
};

// Per output row y, covered[2y] ... covered[2y + 1]: a run of pixels that opaque non-rigid
// triangles will draw over (empty when first > last). It is one run of all they cover in the row:
// where their pixels there are not contiguous it keeps the longest run found.
void find_opaque_cover(const Avatar::Data& d, const FrameGeometry& g, const float rho[2], const Output& o,
                       int16_t* covered) {
  for (int y = 0; y < o.height; ++y) covered[2 * y] = 1, covered[2 * y + 1] = 0;
  for (uint32_t t = 0; t < d.triangle_count; ++t) {
    if (!g.front[t]) continue;
    const uint32_t q1 = triangle_view1_weight(d, t, rho);
    if ((q1 < 256 && !d.views[0].triangle_opaque[t]) || (q1 > 0 && !d.views[1].triangle_opaque[t])) continue;
    const uint32_t* tri = d.triangles + 3 * t;
    // The same pixels draw_face draws for the triangle (a triangle too thin for its affine maps
    // has none).
    scan_triangle(g.screen + 2 * tri[0], g.screen + 2 * tri[1], g.screen + 2 * tri[2], o.width, o.height,
                  [covered](int y, int xa, int xb) {
                    int16_t* r = covered + 2 * y;
                    if (r[0] > r[1] || (xb - xa > r[1] - r[0] && (xa > r[1] + 1 || xb < r[0] - 1))) {
                      r[0] = static_cast<int16_t>(xa), r[1] = static_cast<int16_t>(xb);
                    } else if (xa <= r[1] + 1 && xb >= r[0] - 1) {
                      r[0] = static_cast<int16_t>(std::min<int>(r[0], xa));
                      r[1] = static_cast<int16_t>(std::max<int>(r[1], xb));
                    }
                  });
  }
}

// Calls draw(x_begin, x_end_inclusive, k) for the parts of the span [xa, xb] of row y outside the
// row's covered run (k: offset of x_begin from xa), if any.
template <class Fn>
__attribute__((always_inline)) inline void uncovered_parts(const int16_t* covered, int y, int xa, int xb, Fn&& draw) {
  const int c0 = covered ? covered[2 * y] : 1, c1 = covered ? covered[2 * y + 1] : 0;
  if (c0 > c1 || c1 < xa || c0 > xb) {
    draw(xa, xb, 0);
    return;
  }
  if (c0 > xa) draw(xa, c0 - 1, 0);
  if (c1 < xb) draw(c1 + 1, xb, c1 + 1 - xa);
}

// fu + k du in the wrapping 32-bit arithmetic of the pixel loops (the k-th pixel's coordinate).
inline int32_t step_fixed(int32_t fu, int k, int32_t du) {
  return static_cast<int32_t>(static_cast<uint32_t>(fu) + static_cast<uint32_t>(k) * static_cast<uint32_t>(du));
}

#if FACET_HAVE_AVX2
// Four background pixels per step: 16 source bytes from base[g], rearranged by mask[g] into four
// output pixels (RGB: 12 bytes and 4 that the next step overwrites; RGBA: alpha ORed in).
template <int C>
__attribute__((target("avx2"))) void background_groups_ssse3(const uint8_t* src_row, const uint32_t* base,
                                                             const uint8_t (*mask)[16], int groups, uint8_t* dst) {
  const __m128i alpha = _mm_set1_epi32(static_cast<int>(0xFF000000u));
  for (int g = 0; g < groups; ++g) {
    const __m128i s = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src_row + base[g]));
    __m128i p = _mm_shuffle_epi8(s, _mm_load_si128(reinterpret_cast<const __m128i*>(mask[g])));
    if (C == 4) p = _mm_or_si128(p, alpha);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + 4 * C * g), p);
  }
}
#endif

// Background: the background frame of a view (the reference frame where the asset has none)
// resampled (nearest) to the output. Source column
// sx = floor((2x + 1) rw / (2 W)) and row sy likewise; the column offsets are found once per chunk
// of output columns and reused on every row, and a row whose source row repeats the previous one
// is a copy of it. With AVX2 (for its byte shuffle) four pixels are one 16-byte load, shuffle and
// store, wherever their source bytes fit in 16 and lie inside the source row (downscales up to
// about 1.3x); elsewhere a pixel is one 4-byte load and one 4-byte store (the next pixel's store
// overwrites the extra byte; the reference frame has padding after it, the last pixel of an output
// row is written bytewise).
template <int C>
void fill_background(const ViewData& v, const Output& o) {
  const int rw = static_cast<int>(v.reference_width_px), rh = static_cast<int>(v.reference_height_px);
  constexpr int kChunk = 1024;
  uint32_t offset[kChunk];
  const int64_t den = 2 * static_cast<int64_t>(o.width), step = 2 * static_cast<int64_t>(rw);
  for (int x0 = 0; x0 < o.width; x0 += kChunk) {
    const int n = std::min(kChunk, o.width - x0);
    const bool identity = rw == o.width && C == 3;   // n == W: one chunk
    if (!identity) {
      // Stepped without a division per pixel.
      const int64_t start = (2 * static_cast<int64_t>(x0) + 1) * rw;
      int64_t sx = start / den, rem = start % den;
      const int64_t step_q = step / den, step_r = step % den;
      for (int i = 0; i < n; ++i) {
        offset[i] = static_cast<uint32_t>(sx * 3);
        sx += step_q;
        rem += step_r;
        if (rem >= den) rem -= den, ++sx;
      }
    }
    int groups = 0;   // leading four-pixel groups done by shuffles
#if FACET_HAVE_AVX2
    alignas(16) uint8_t mask[kChunk / 4][16];
    uint32_t base[kChunk / 4];
    if (g_cpu_avx2 && !identity) {
      // The last store of 16 bytes must end inside this chunk's pixels.
      const int max_groups = n * C >= 16 ? (n * C - 16) / (4 * C) + 1 : 0;
      const uint32_t row_bytes = static_cast<uint32_t>(rw) * 3;
      for (; groups < max_groups; ++groups) {
        const uint32_t b = offset[4 * groups];
        if (offset[4 * groups + 3] + 2 - b > 15 || b + 16 > row_bytes) break;
        base[groups] = b;
        std::memset(mask[groups], 0x80, 16);
        for (int k = 0; k < 4; ++k)
          for (int c = 0; c < 3; ++c) mask[groups][C * k + c] = static_cast<uint8_t>(offset[4 * groups + k] - b + c);
      }
    }
#endif
    int prev_sy = -1;
    const uint8_t* prev_dst = nullptr;
    for (int y = 0; y < o.height; ++y) {
      uint8_t* dst = o.pixels + static_cast<size_t>(y) * o.stride + static_cast<size_t>(x0) * C;
      const int sy = static_cast<int>((static_cast<int64_t>(2 * y + 1) * rh) / (2 * o.height));
      if (sy == prev_sy) {
        std::memcpy(dst, prev_dst, static_cast<size_t>(n) * C);
        prev_dst = dst;
        continue;
      }
      prev_sy = sy;
      prev_dst = dst;
      const uint8_t* src_row = (v.background ? v.background : v.reference) + static_cast<size_t>(sy) * rw * 3;
      if (identity) {
        std::memcpy(dst, src_row, static_cast<size_t>(rw) * 3);
        continue;
      }
#if FACET_HAVE_AVX2
      if (groups) background_groups_ssse3<C>(src_row, base, mask, groups, dst);
#endif
      for (int i = 4 * groups; i + 1 < n; ++i) {
        uint8_t px[4];
        std::memcpy(px, src_row + offset[i], 4);
        if (C == 4) px[3] = 255;
        std::memcpy(dst + C * i, px, 4);
      }
      const uint8_t* s = src_row + offset[n - 1];
      uint8_t* d = dst + C * (n - 1);
      d[0] = s[0], d[1] = s[1], d[2] = s[2];
      if (C == 4) d[3] = 255;
    }
  }
}

#if FACET_HAVE_AVX2
// One non-rigid triangle with AVX2: the lane offsets once per triangle, the row scan and the span
// kernel inlined.
template <int C, bool Opaque>
__attribute__((target("avx2"))) void face_triangle_avx2(const Sampler* const colour[2], const Sampler* const mask[2],
                                                        int nv, const uint32_t q[2], const float aff[2][6],
                                                        const float* s0, const float* s1, const float* s2,
                                                        const Output& o) {
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  __m256i lane_du[2], lane_dv[2], su[2], sv[2];
  for (int i = 0; i < nv; ++i) {
    const int32_t du = to_step(aff[i][0]), dv = to_step(aff[i][3]);
    lane_du[i] = _mm256_mullo_epi32(lane, _mm256_set1_epi32(du));
    lane_dv[i] = _mm256_mullo_epi32(lane, _mm256_set1_epi32(dv));
    su[i] = _mm256_set1_epi32(step_fixed(0, 8, du));
    sv[i] = _mm256_set1_epi32(step_fixed(0, 8, dv));
  }
  scan_triangle(s0, s1, s2, o.width, o.height, [&](int y, int xa, int xb) __attribute__((target("avx2"))) {
    const float yc = static_cast<float>(y) + 0.5f, xc = static_cast<float>(xa) + 0.5f;
    int32_t fu[2], fv[2];
    for (int i = 0; i < nv; ++i) {
      fu[i] = to_fixed(aff[i][0] * xc + aff[i][1] * yc + aff[i][2]);
      fv[i] = to_fixed(aff[i][3] * xc + aff[i][4] * yc + aff[i][5]);
    }
    uint8_t* dst = o.pixels + static_cast<size_t>(y) * o.stride + static_cast<size_t>(xa) * C;
    face_span_avx2<C, Opaque>(colour, mask, nv, q, fu, fv, lane_du, lane_dv, su, sv, xb - xa + 1, dst);
  });
}
#endif

#if FACET_HAVE_AVX2
// One rigid triangle with AVX2: the per-row work of the scalar path (start texel of each span) and
// the per-triangle lane offsets computed once, the spans drawn by rigid_span_avx2 inline.
template <int C>
__attribute__((target("avx2"))) void rigid_triangle_avx2(const Sampler* const vs[2], int nv, const uint32_t q[2],
                                                         const float aff[2][6], const float* s0, const float* s1,
                                                         const float* s2, const int16_t* covered, const Output& o) {
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  __m256i lane_du[2], lane_dv[2], su[2], sv[2];
  int32_t du[2], dv[2];
  for (int i = 0; i < nv; ++i) {
    du[i] = to_step(aff[i][0]), dv[i] = to_step(aff[i][3]);
    lane_du[i] = _mm256_mullo_epi32(lane, _mm256_set1_epi32(du[i]));
    lane_dv[i] = _mm256_mullo_epi32(lane, _mm256_set1_epi32(dv[i]));
    su[i] = _mm256_set1_epi32(step_fixed(0, 8, du[i]));
    sv[i] = _mm256_set1_epi32(step_fixed(0, 8, dv[i]));
  }
  scan_triangle(s0, s1, s2, o.width, o.height, [&](int y, int xa, int xb) __attribute__((target("avx2"))) {
    const float yc = static_cast<float>(y) + 0.5f, xc = static_cast<float>(xa) + 0.5f;
    int32_t fu[2], fv[2];
    for (int i = 0; i < nv; ++i) {
      fu[i] = to_fixed(aff[i][0] * xc + aff[i][1] * yc + aff[i][2]);
      fv[i] = to_fixed(aff[i][3] * xc + aff[i][4] * yc + aff[i][5]);
    }
    uncovered_parts(covered, y, xa, xb, [&](int x0, int x1, int k) __attribute__((target("avx2"))) {
      int32_t pu[2], pv[2];
      for (int i = 0; i < nv; ++i) pu[i] = step_fixed(fu[i], k, du[i]), pv[i] = step_fixed(fv[i], k, dv[i]);
      uint8_t* dst = o.pixels + static_cast<size_t>(y) * o.stride + static_cast<size_t>(x0) * C;
      rigid_span_avx2<C>(vs, nv, q, pu, pv, lane_du, lane_dv, su, sv, x1 - x0 + 1, dst);
    });
  });
}
#endif

#if FACET_HAVE_AVX512

// Sixteen bilinear RGB samples, bit for bit bilinear8_rgb (and the scalar bilinear<3>). The lanes
// are affine in the lane index (a span's pixels), so lanes 0 and 15 hold the extremes of x0 and
// y0. Where all sixteen read from at most three rows (y0 within 1) and texel columns at most 40
// apart, each row's texel pairs lie in 128 bytes from the smallest x0: two 64-byte loads per row
// and one two-source byte permute per channel give the (left | right << 16) pairs, and lanes one
// row lower take the next row's. Else two AVX2 halves. Reads up to 128 bytes from a texel of the
// last row: kSamplerPaddingBytes.
__attribute__((target(FACET_AVX512_TARGET))) inline void bilinear16_rgb(const Sampler& s, __m512i fu, __m512i fv,
                                                                       __m512i out[3]) {
  fu = _mm512_min_epi32(_mm512_max_epi32(fu, _mm512_setzero_si512()), _mm512_set1_epi32(s.max_x));
  fv = _mm512_min_epi32(_mm512_max_epi32(fv, _mm512_setzero_si512()), _mm512_set1_epi32(s.max_y));
  const __m512i x0 = _mm512_srai_epi32(fu, 16), y0 = _mm512_srai_epi32(fv, 16);
  const __m512i first = _mm512_setzero_si512(), last = _mm512_set1_epi32(15);
  const __m512i xa = _mm512_permutexvar_epi32(first, x0), xz = _mm512_permutexvar_epi32(last, x0);
  const __m512i ya = _mm512_permutexvar_epi32(first, y0), yz = _mm512_permutexvar_epi32(last, y0);
  const __m512i xb = _mm512_min_epi32(xa, xz), yb = _mm512_min_epi32(ya, yz);
  const int spread = _mm_cvtsi128_si32(_mm512_castsi512_si128(_mm512_sub_epi32(_mm512_max_epi32(xa, xz), xb)));
  const int rows = _mm_cvtsi128_si32(_mm512_castsi512_si128(_mm512_sub_epi32(_mm512_max_epi32(ya, yz), yb)));
  if (spread > 40 || rows > 1) {
    __m256i lo[3], hi[3];
    bilinear8_rgb(s, _mm512_castsi512_si256(fu), _mm512_castsi512_si256(fv), lo);
    bilinear8_rgb(s, _mm512_extracti64x4_epi64(fu, 1), _mm512_extracti64x4_epi64(fv, 1), hi);
    for (int ch = 0; ch < 3; ++ch) out[ch] = _mm512_inserti64x4(_mm512_castsi256_si512(lo[ch]), hi[ch], 1);
    return;
  }
  const __m512i b255 = _mm512_set1_epi32(255), k256 = _mm512_set1_epi32(256);
  const __m512i fx = _mm512_and_si512(_mm512_srai_epi32(fu, 8), b255);
  const __m512i fy = _mm512_and_si512(_mm512_srai_epi32(fv, 8), b255);
  const __m512i wx = _mm512_or_si512(_mm512_sub_epi32(k256, fx), _mm512_slli_epi32(fx, 16));
  const __m512i wy0 = _mm512_sub_epi32(k256, fy);
  const int x_base = _mm_cvtsi128_si32(_mm512_castsi512_si128(xb));
  const int y_base = _mm_cvtsi128_si32(_mm512_castsi512_si128(yb));
  const uint8_t* r0 = s.pixels + static_cast<ptrdiff_t>(y_base) * s.stride + 3 * x_base;
  // Each row's 128-byte window, the third only where the lanes reach a row lower.
  const uint8_t* r1 = r0 + s.stride;
  const __m512i w00 = _mm512_loadu_si512(r0), w01 = _mm512_loadu_si512(r0 + 64);
  const __m512i w10 = _mm512_loadu_si512(r1), w11 = _mm512_loadu_si512(r1 + 64);
  __m512i w20 = w10, w21 = w11;
  if (rows) w20 = _mm512_loadu_si512(r1 + s.stride), w21 = _mm512_loadu_si512(r1 + s.stride + 64);
  const __m512i rel = _mm512_sub_epi32(x0, xb);
  const __m512i off = _mm512_add_epi32(rel, _mm512_add_epi32(rel, rel));   // 0..120
  const __m512i off2 = _mm512_or_si512(off, _mm512_slli_epi32(off, 16));
  const __mmask64 pair_bytes = 0x5555555555555555ull;   // bytes 0 and 2 of each lane: left, right
  const __mmask16 lower = _mm512_cmpneq_epi32_mask(y0, yb);
  const __m512i round = _mm512_set1_epi32(32768);
  for (int ch = 0; ch < 3; ++ch) {
    const __m512i idx = _mm512_add_epi32(off2, _mm512_set1_epi32(ch | (ch + 3) << 16));
    __m512i top = _mm512_maskz_permutex2var_epi8(pair_bytes, w00, idx, w01);
    __m512i bot = _mm512_maskz_permutex2var_epi8(pair_bytes, w10, idx, w11);
    if (rows) {
      top = _mm512_mask_blend_epi32(lower, top, bot);
      bot = _mm512_mask_blend_epi32(lower, bot, _mm512_maskz_permutex2var_epi8(pair_bytes, w20, idx, w21));
    }
    const __m512i t = _mm512_madd_epi16(top, wx), b = _mm512_madd_epi16(bot, wx);
    out[ch] = _mm512_srli_epi32(
        _mm512_add_epi32(_mm512_add_epi32(_mm512_mullo_epi32(t, wy0), _mm512_mullo_epi32(b, fy)), round), 16);
  }
}

// Stores n (<= 16) pixels of 32-bit lanes R | G << 8 | B << 16 (| A << 24) as RGB or RGBA.
template <int C>
__attribute__((target(FACET_AVX512_TARGET), always_inline)) inline void store16(__m512i px, int n, uint8_t* dst) {
  if (C == 4) {
    _mm512_mask_storeu_epi32(dst, static_cast<__mmask16>((1u << n) - 1), px);
  } else {
    alignas(64) static constexpr uint8_t kPack3[64] = {
        0,  1,  2,  4,  5,  6,  8,  9,  10, 12, 13, 14, 16, 17, 18, 20, 21, 22, 24, 25, 26, 28,
        29, 30, 32, 33, 34, 36, 37, 38, 40, 41, 42, 44, 45, 46, 48, 49, 50, 52, 53, 54, 56, 57,
        58, 60, 61, 62, 0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0};
    _mm512_mask_storeu_epi8(dst, (1ull << (3 * n)) - 1, _mm512_permutexvar_epi8(_mm512_load_si512(kPack3), px));
  }
}

// Rigid-part pixels of one span, sixteen at a time: rigid_span_avx2's values.
template <int C>
__attribute__((target(FACET_AVX512_TARGET), always_inline)) inline void rigid_span_avx512(
    const Sampler* const samplers[2], int nv, const uint32_t q[2], const int32_t fu[2], const int32_t fv[2],
    const __m512i lane_du[2], const __m512i lane_dv[2], const __m512i su[2], const __m512i sv[2], int count,
    uint8_t* dst) {
  __m512i u[2], v[2];
  for (int i = 0; i < nv; ++i) {
    u[i] = _mm512_add_epi32(_mm512_set1_epi32(fu[i]), lane_du[i]);
    v[i] = _mm512_add_epi32(_mm512_set1_epi32(fv[i]), lane_dv[i]);
  }
  const __m512i q0 = _mm512_set1_epi32(static_cast<int>(q[0])), q1 = _mm512_set1_epi32(static_cast<int>(q[1]));
  const __m512i r128 = _mm512_set1_epi32(128);
  for (int done = 0; done < count; done += 16) {
    const int n = std::min(16, count - done);   // lanes past the span sample clamped texels, unused
    __m512i c0[3];
    bilinear16_rgb(*samplers[0], u[0], v[0], c0);
    if (nv == 2) {
      __m512i c1[3];
      bilinear16_rgb(*samplers[1], u[1], v[1], c1);
      for (int ch = 0; ch < 3; ++ch)
        c0[ch] = _mm512_srli_epi32(
            _mm512_add_epi32(_mm512_add_epi32(_mm512_mullo_epi32(c0[ch], q0), _mm512_mullo_epi32(c1[ch], q1)), r128), 8);
    }
    __m512i px = _mm512_or_si512(c0[0], _mm512_or_si512(_mm512_slli_epi32(c0[1], 8), _mm512_slli_epi32(c0[2], 16)));
    if (C == 4) px = _mm512_or_si512(px, _mm512_set1_epi32(static_cast<int>(0xFF000000u)));
    store16<C>(px, n, dst + C * done);
    for (int i = 0; i < nv; ++i) u[i] = _mm512_add_epi32(u[i], su[i]), v[i] = _mm512_add_epi32(v[i], sv[i]);
  }
}

// One rigid triangle with AVX-512: rigid_triangle_avx2 with sixteen lanes.
template <int C>
__attribute__((target(FACET_AVX512_TARGET))) void rigid_triangle_avx512(const Sampler* const vs[2], int nv,
                                                                       const uint32_t q[2], const float aff[2][6],
                                                                       const float* s0, const float* s1,
                                                                       const float* s2, const int16_t* covered,
                                                                       const Output& o) {
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  __m512i lane_du[2], lane_dv[2], su[2], sv[2];
  int32_t du[2], dv[2];
  for (int i = 0; i < nv; ++i) {
    du[i] = to_step(aff[i][0]), dv[i] = to_step(aff[i][3]);
    lane_du[i] = _mm512_mullo_epi32(lane, _mm512_set1_epi32(du[i]));
    lane_dv[i] = _mm512_mullo_epi32(lane, _mm512_set1_epi32(dv[i]));
    su[i] = _mm512_set1_epi32(static_cast<int32_t>(16u * static_cast<uint32_t>(du[i])));
    sv[i] = _mm512_set1_epi32(static_cast<int32_t>(16u * static_cast<uint32_t>(dv[i])));
  }
  scan_triangle(s0, s1, s2, o.width, o.height, [&](int y, int xa, int xb) __attribute__((target(FACET_AVX512_TARGET))) {
    const float yc = static_cast<float>(y) + 0.5f, xc = static_cast<float>(xa) + 0.5f;
    int32_t fu[2], fv[2];
    for (int i = 0; i < nv; ++i) {
      fu[i] = to_fixed(aff[i][0] * xc + aff[i][1] * yc + aff[i][2]);
      fv[i] = to_fixed(aff[i][3] * xc + aff[i][4] * yc + aff[i][5]);
    }
    uncovered_parts(covered, y, xa, xb, [&](int x0, int x1, int k) __attribute__((target(FACET_AVX512_TARGET))) {
      int32_t pu[2], pv[2];
      for (int i = 0; i < nv; ++i) pu[i] = step_fixed(fu[i], k, du[i]), pv[i] = step_fixed(fv[i], k, dv[i]);
      uint8_t* dst = o.pixels + static_cast<size_t>(y) * o.stride + static_cast<size_t>(x0) * C;
      rigid_span_avx512<C>(vs, nv, q, pu, pv, lane_du, lane_dv, su, sv, x1 - x0 + 1, dst);
    });
  });
}
#endif

// Rigid part: triangles from the reference frames (through the UVs), far to near, views by rho.
template <int C>
void draw_rigid(const Avatar::Data& d, const FrameGeometry& g, const float rho[2], uint32_t* order, float* depth,
                const int16_t* covered, uint8_t* canvas, int32_t* canvas_rows, const Output& o) {
  uint32_t count = 0;
  for (uint32_t t = 0; t < d.rigid_triangle_count; ++t) {
    const uint32_t* tri = d.rigid_triangles + 3 * t;
    const float* a = g.rigid_camera + 3 * tri[0];
    const float* b = g.rigid_camera + 3 * tri[1];
    const float* c = g.rigid_camera + 3 * tri[2];
    if (!faces_camera(a, b, c, g.mirrored)) continue;
    depth[t] = a[2] + b[2] + c[2];
    order[count++] = t;
  }
  std::sort(order, order + count, [depth](uint32_t x, uint32_t y) { return depth[x] > depth[y]; });
  // The canvas of the dominant view (avatar_data.h), where a triangle both views texture mixes
  // them: by rho, the q of every such triangle.
  const RigidCanvasData* cv = nullptr;
  int base = 0;
  if (rho[0] + rho[1] > 0.0f) {
    const uint32_t q1 = static_cast<uint32_t>(std::lround(rho[1] / (rho[0] + rho[1]) * 256.0f));
    base = q1 > 128 ? 1 : 0;
    if (q1 > 0 && q1 < 256 && d.rigid_canvas[base].other && canvas) {
      cv = &d.rigid_canvas[base];
      const ViewData& vb = d.views[base];
      const int W = static_cast<int>(vb.reference_width_px), H = static_cast<int>(vb.reference_height_px);
      for (int j = 0; j < H; ++j) canvas_rows[2 * j] = INT_MAX, canvas_rows[2 * j + 1] = -1;
      for (uint32_t k = 0; k < count; ++k) {
        const uint32_t t = order[k];
        if (cv->on[t]) merge_triangle_spans(cv->span_start, cv->span_row0, cv->spans, t, canvas_rows);
      }
      const uint16_t q[2] = {static_cast<uint16_t>(base ? q1 : 256u - q1), static_cast<uint16_t>(base ? 256u - q1 : q1)};
      for (int j = 0; j < H; ++j) {
        const int32_t x0 = canvas_rows[2 * j], x1 = canvas_rows[2 * j + 1];
        if (x0 > x1) continue;
        const size_t off = (static_cast<size_t>(j) * static_cast<size_t>(W) + static_cast<size_t>(x0)) * 3;
        const uint8_t* src[2] = {vb.reference + off, cv->other + off};
        blend_row(src, q, 2, static_cast<size_t>(x1 - x0 + 1) * 3, canvas + off);
      }
    }
  }
  Sampler samplers[3] = {
      Sampler(d.views[0].reference, static_cast<int>(d.views[0].reference_width_px),
              static_cast<int>(d.views[0].reference_height_px), 3),
      Sampler(d.views[1].reference, static_cast<int>(d.views[1].reference_width_px),
              static_cast<int>(d.views[1].reference_height_px), 3),
      Sampler(canvas, static_cast<int>(d.views[base].reference_width_px),
              static_cast<int>(d.views[base].reference_height_px), 3)};
  for (uint32_t k = 0; k < count; ++k) {
    const uint32_t t = order[k];
    const uint32_t* tri = d.rigid_triangles + 3 * t;
    // The views by rho times their weights, restricted to those whose capture camera the
    // triangle faces (if neither does, or neither weighs anything, both by rho).
    float r[2] = {rho[0], rho[1]};
    if (d.rigid_in_view[0] && d.rigid_in_view[1]) {
      const float r0 = d.rigid_in_view[0][t] ? rho[0] * (d.rigid_view_weight[0][t] * (1.0f / 255.0f)) : 0.0f;
      const float r1 = d.rigid_in_view[1][t] ? rho[1] * (d.rigid_view_weight[1][t] * (1.0f / 255.0f)) : 0.0f;
      if (r0 + r1 > 0.0f) r[0] = r0 / (r0 + r1), r[1] = r1 / (r0 + r1);
    }
    int views[2] = {0, 0}, nv = 0;
    uint32_t q[2] = {0, 0};
    for (int v = 0; v < 2; ++v)
      if (r[v] > 0.0f) views[nv++] = v;
    if (nv == 2) {
      q[1] = static_cast<uint32_t>(std::lround(r[1] * 256.0f));
      q[0] = 256u - q[1];
      if (q[1] == 0 || q[0] == 0) nv = 1, views[0] = q[1] ? 1 : 0;
    }
    // Both views of a triangle on the canvas: one sample of the canvas through the base view's map.
    const bool from_canvas = nv == 2 && cv && cv->on[t];
    if (from_canvas) nv = 1, views[0] = base;
    const Sampler* sp[2] = {&samplers[from_canvas ? 2 : views[0]], &samplers[views[nv - 1]]};
    const float* s0 = g.rigid_screen + 2 * tri[0];
    const float* s1 = g.rigid_screen + 2 * tri[1];
    const float* s2 = g.rigid_screen + 2 * tri[2];
    float aff[2][6];
    bool ok = true;
    for (int i = 0; i < nv; ++i) {
      const int v = views[i];
      const float sw = static_cast<float>(d.views[v].reference_width_px);
      const float sh = static_cast<float>(d.views[v].reference_height_px);
      const float* uv = d.rigid_uv[v];
      const float t0[2] = {uv[2 * tri[0]] * sw, uv[2 * tri[0] + 1] * sh};
      const float t1[2] = {uv[2 * tri[1]] * sw, uv[2 * tri[1] + 1] * sh};
      const float t2[2] = {uv[2 * tri[2]] * sw, uv[2 * tri[2] + 1] * sh};
      ok = ok && affine_from(s0, s1, s2, t0, t1, t2, aff[i]);
    }
    if (!ok) continue;
#if FACET_HAVE_AVX512
    if (g_cpu_avx512) {
      rigid_triangle_avx512<C>(sp, nv, q, aff, s0, s1, s2, covered, o);
      continue;
    }
#endif
#if FACET_HAVE_AVX2
    if (g_cpu_avx2) {
      rigid_triangle_avx2<C>(sp, nv, q, aff, s0, s1, s2, covered, o);
      continue;
    }
#endif
    scan_triangle(s0, s1, s2, o.width, o.height, [&](int y, int xa, int xb) {
      const float yc = static_cast<float>(y) + 0.5f, xc = static_cast<float>(xa) + 0.5f;
      int32_t fu0[2], fv0[2], du[2], dv[2];
      for (int i = 0; i < nv; ++i) {
        fu0[i] = to_fixed(aff[i][0] * xc + aff[i][1] * yc + aff[i][2]);
        fv0[i] = to_fixed(aff[i][3] * xc + aff[i][4] * yc + aff[i][5]);
        du[i] = to_step(aff[i][0]);
        dv[i] = to_step(aff[i][3]);
      }
      uncovered_parts(covered, y, xa, xb, [&](int x0, int x1, int k) {
        uint8_t* dst = o.pixels + static_cast<size_t>(y) * o.stride + static_cast<size_t>(x0) * C;
        int32_t fu[2], fv[2];
        for (int i = 0; i < nv; ++i) fu[i] = step_fixed(fu0[i], k, du[i]), fv[i] = step_fixed(fv0[i], k, dv[i]);
        for (int x = x0; x <= x1; ++x, dst += C) {
          uint32_t c0[3];
          bilinear<3>(*sp[0], fu[0], fv[0], c0);
          if (nv == 2) {
            uint32_t c1[3];
            bilinear<3>(*sp[1], fu[1], fv[1], c1);
            for (int ch = 0; ch < 3; ++ch) c0[ch] = (c0[ch] * q[0] + c1[ch] * q[1] + 128u) >> 8;
          }
          dst[0] = static_cast<uint8_t>(c0[0]);
          dst[1] = static_cast<uint8_t>(c0[1]);
          dst[2] = static_cast<uint8_t>(c0[2]);
          if (C == 4) dst[3] = 255;
          for (int i = 0; i < nv; ++i) fu[i] = step_fixed(fu[i], 1, du[i]), fv[i] = step_fixed(fv[i], 1, dv[i]);
        }
      });
    });
  }
}

// Non-rigid part: per front-facing triangle (far to near) the views it is textured in, mixed by
// rho; colour from the blended layout, alpha from the mask.
template <int C>
void draw_face(const Avatar::Data& d, const FrameGeometry& g, const float rho[2], const uint32_t* order,
               uint32_t count, uint8_t* const blended[2], const Output& o) {
  Sampler colour[2] = {
      Sampler(blended[0], static_cast<int>(d.views[0].layout.width_px), static_cast<int>(d.views[0].layout.height_px), 3),
      Sampler(blended[1], static_cast<int>(d.views[1].layout.width_px), static_cast<int>(d.views[1].layout.height_px), 3)};
  Sampler mask[2] = {
      Sampler(d.views[0].mask, static_cast<int>(d.views[0].layout.width_px), static_cast<int>(d.views[0].layout.height_px), 1),
      Sampler(d.views[1].mask, static_cast<int>(d.views[1].layout.width_px), static_cast<int>(d.views[1].layout.height_px), 1)};
  for (uint32_t k = 0; k < count; ++k) {
    const uint32_t t = order[k];
    const uint32_t* tri = d.triangles + 3 * t;
    uint32_t q[2];
    int views[2], nv = 0;
    const uint32_t q1 = triangle_view1_weight(d, t, rho);
    if (q1 < 256) views[nv] = 0, q[nv++] = 256u - q1;
    if (q1 > 0) views[nv] = 1, q[nv++] = q1;
    bool opaque = true;
    for (int i = 0; i < nv; ++i) opaque = opaque && d.views[views[i]].triangle_opaque[t];
    const float* s0 = g.screen + 2 * tri[0];
    const float* s1 = g.screen + 2 * tri[1];
    const float* s2 = g.screen + 2 * tri[2];
    float aff[2][6];
    bool ok = true;
    for (int i = 0; i < nv; ++i) {
      const float* lv = d.views[views[i]].layout_vertices;
      ok = ok && affine_from(s0, s1, s2, lv + 2 * tri[0], lv + 2 * tri[1], lv + 2 * tri[2], aff[i]);
    }
    if (!ok) continue;
#if FACET_HAVE_AVX2
    if (g_cpu_avx2) {
      const Sampler* const cs[2] = {&colour[views[0]], &colour[views[nv - 1]]};
      const Sampler* const ms[2] = {&mask[views[0]], &mask[views[nv - 1]]};
      if (opaque) face_triangle_avx2<C, true>(cs, ms, nv, q, aff, s0, s1, s2, o);
      else face_triangle_avx2<C, false>(cs, ms, nv, q, aff, s0, s1, s2, o);
      continue;
    }
#endif
    scan_triangle(s0, s1, s2, o.width, o.height, [&](int y, int xa, int xb) {
      uint8_t* dst = o.pixels + static_cast<size_t>(y) * o.stride + static_cast<size_t>(xa) * C;
      const float yc = static_cast<float>(y) + 0.5f, xc = static_cast<float>(xa) + 0.5f;
      int32_t fu[2], fv[2], du[2], dv[2];
      for (int i = 0; i < nv; ++i) {
        fu[i] = to_fixed(aff[i][0] * xc + aff[i][1] * yc + aff[i][2]);
        fv[i] = to_fixed(aff[i][3] * xc + aff[i][4] * yc + aff[i][5]);
        du[i] = to_step(aff[i][0]);
        dv[i] = to_step(aff[i][3]);
      }
      for (int x = xa; x <= xb; ++x, dst += C) {
        uint32_t col[3], alpha = 255;
        bilinear<3>(colour[views[0]], fu[0], fv[0], col);
        if (!opaque) bilinear<1>(mask[views[0]], fu[0], fv[0], &alpha);
        if (nv == 2) {
          uint32_t c1[3], a1 = 255;
          bilinear<3>(colour[views[1]], fu[1], fv[1], c1);
          if (!opaque) bilinear<1>(mask[views[1]], fu[1], fv[1], &a1);
          for (int ch = 0; ch < 3; ++ch) col[ch] = (col[ch] * q[0] + c1[ch] * q[1] + 128u) >> 8;
          alpha = (alpha * q[0] + a1 * q[1] + 128u) >> 8;
        }
        for (int i = 0; i < nv; ++i) fu[i] = step_fixed(fu[i], 1, du[i]), fv[i] = step_fixed(fv[i], 1, dv[i]);
        if (alpha == 0) continue;
        if (alpha >= 255) {
          dst[0] = static_cast<uint8_t>(col[0]);
          dst[1] = static_cast<uint8_t>(col[1]);
          dst[2] = static_cast<uint8_t>(col[2]);
        } else {
          const uint32_t ia = 255u - alpha;
          for (int ch = 0; ch < 3; ++ch) dst[ch] = static_cast<uint8_t>((col[ch] * alpha + dst[ch] * ia + 127u) / 255u);
        }
        if (C == 4) dst[3] = 255;
      }
    });
  }
}

template <int C>
void render(const Avatar::Data& d, const SynthesizeJob& job, const FrameGeometry& g, Span<std::byte> ws,
            const WorkspaceLayout& wl, size_t stride) {
  const Output o{job.pixels.data, stride, static_cast<int>(job.camera.width_px), static_cast<int>(job.camera.height_px)};
  const float* rho = g.blend.rho;
  if (job.draw_background) fill_background<C>(d.views[g.blend.background_view], o);
  if (job.draw_rigid && d.rigid_triangle_count) {
    // The rigid part is not drawn where opaque non-rigid pixels will replace it.
    int16_t* covered = carve<int16_t>(ws, wl.opaque_rows);
    find_opaque_cover(d, g, rho, o, covered);
    draw_rigid<C>(d, g, rho, carve<uint32_t>(ws, wl.rigid_order), carve<float>(ws, wl.rigid_depth), covered,
                  wl.canvas ? carve<uint8_t>(ws, wl.canvas) : nullptr,
                  wl.canvas ? carve<int32_t>(ws, wl.canvas_rows) : nullptr, o);
  }

  // Front-facing non-rigid triangles, far to near.
  uint32_t* order = carve<uint32_t>(ws, wl.triangle_order);
  uint32_t count = 0;
  for (uint32_t t = 0; t < d.triangle_count; ++t)
    if (g.front[t]) order[count++] = t;
  const float* depth = g.triangle_depth;
  std::sort(order, order + count, [depth](uint32_t a, uint32_t b) { return depth[a] > depth[b]; });

  // Mark the layout texels each view's triangles sample; blend only those.
  int32_t* spans[2] = {carve<int32_t>(ws, wl.row_spans[0]), carve<int32_t>(ws, wl.row_spans[1])};
  for (int v = 0; v < 2; ++v)
    for (uint32_t j = 0; j < d.views[v].layout.height_px; ++j) spans[v][2 * j] = INT_MAX, spans[v][2 * j + 1] = -1;
  bool used[2] = {false, false};
  for (uint32_t k = 0; k < count; ++k) {
    const uint32_t t = order[k];
    const uint32_t q1 = triangle_view1_weight(d, t, rho);
    for (int v = 0; v < 2; ++v) {
      if ((v == 0 && q1 >= 256) || (v == 1 && q1 == 0)) continue;
      // The triangle's texel spans, found at load (avatar.cpp): merged row by row.
      const ViewData& vd = d.views[v];
      merge_triangle_spans(vd.triangle_span_start, vd.triangle_span_row0, vd.triangle_spans, t, spans[v]);
      used[v] = true;
    }
  }
  auto* weights = carve<ActiveWeight>(ws, wl.active_weights);
  const uint32_t active = quantize_weights(g.texture_weights, d.prototype_count, weights);
  uint8_t* blended[2] = {carve<uint8_t>(ws, wl.blended[0]), carve<uint8_t>(ws, wl.blended[1])};
  for (int v = 0; v < 2; ++v)
    if (used[v])
      blend_spans(d.views[v], spans[v], weights, active, carve<const uint8_t*>(ws, wl.blend_rows),
                  carve<uint16_t>(ws, wl.accumulator), blended[v]);
  draw_face<C>(d, g, rho, order, count, blended, o);
}

}  // namespace

Status SynthesizeJob::Validate() {
  Status s = validate_frame_inputs(avatar, shape, texture, pose, camera, workspace, &error);
  if (s != Status::kOk) return s;
  if ((s = validate_mirroring(mirror_far_side, mirror_beyond_rad, &error)) != Status::kOk) return s;
  if (channels != 3 && channels != 4) {
    error = "channels must be 3 or 4";
    return Status::kInvalidArgument;
  }
  const size_t row = size_t{camera.width_px} * channels;
  const size_t stride = row_stride_bytes ? row_stride_bytes : row;
  if (stride < row) {
    error = "row_stride_bytes < width_px * channels";
    return Status::kInvalidArgument;
  }
  if (!pixels.data || pixels.size != (size_t{camera.height_px} - 1) * stride + row) {
    error = "pixels: size != (height_px - 1) * stride + width_px * channels";
    return Status::kBufferSize;
  }
  return Status::kOk;
}

Status SynthesizeJob::Run() {
  const Status s = Validate();
  if (s != Status::kOk) return s;
  const Avatar::Data& d = *avatar->data();
  const FrameGeometry g = compute_frame_geometry(d, shape.data, texture.data, pose, camera, workspace, draw_rigid,
                                                 mirror_far_side, mirror_beyond_rad);
  const WorkspaceLayout wl = workspace_layout(d);
  const size_t stride = row_stride_bytes ? row_stride_bytes : size_t{camera.width_px} * channels;
  if (channels == 3) render<3>(d, *this, g, workspace, wl, stride);
  else render<4>(d, *this, g, workspace, wl, stride);
  if (view_blend) *view_blend = g.blend;
  error = "";
  return Status::kOk;
}

}  // namespace facet
