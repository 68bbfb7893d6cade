// EvaluateJob: frame geometry plus per-triangle visibility (paper eq. 12-13: back-facing and
// depth-occluded triangles are removed from the 2-D mesh).
#include "facet/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "avatar_data.h"
#include "frame_geometry.h"
#include "simd.h"

namespace facet {
namespace {

Status check_output(Span<float> s, size_t n, const char* msg, const char** error) {
  if (!s.empty() && (s.size != n || !s.data)) {
    *error = msg;
    return Status::kBufferSize;
  }
  return Status::kOk;
}

constexpr float kInsideEps = 1e-4f;            // barycentric margin: strictly inside
constexpr float kNearerFactor = 1.0f + 1e-5f;  // relative 1/z margin: strictly nearer
constexpr float kThird = 1.0f / 3.0f;
constexpr uint32_t kNoCells = ~0u;

// Occlusion by depth (paper eq. 12-13): a front-facing triangle is hidden when its screen
// centroid lies strictly inside a nearer front-facing triangle (depth interpolated as 1/z, which
// is affine in screen space). The centroids are binned into a uniform screen grid (counting
// sort), so each occluder is tested only against the centroids in the grid cells its bounding
// box overlaps: O(M) for a mesh, instead of all M^2 pairs. The predicate per pair is the same as
// the pairwise test, so the result depends neither on the grid nor on which kernel runs.
//
// Four stages, all in the workspace: (1) per triangle, centroid, box and 1 / area, and the
// centroids' bounds; (2) per triangle, the grid cells of its box and of its centroid; (3) the
// counting sort of the centroids by cell; (4) each occluder against the centroids its box
// overlaps. Stages 1, 2 and 4 also run 8 triangles or 8 centroids at a time on CPUs with AVX2,
// with the same arithmetic in the same order (so the same roundings); the portable stages are
// the reference.
struct Occlusion {
  const Avatar::Data* d;
  const FrameGeometry* g;
  const float* inv_z;            // per vertex
  float* table[kOcclusionArrayCount];  // per triangle (OcclusionArray)
  uint32_t* cell_start;          // side * side + 1: where each cell's centroids begin
  uint32_t* sorted;              // the front-facing triangles in cell order
  float* sorted_xyz[3];          // their centroids: screen x, y and 1/z
  uint32_t front_count;
  float xmin, xmax, ymin, ymax;  // the centroids' bounds
  float sx, sy;                  // grid cells per pixel
  uint32_t side;

  uint32_t* cells() const { return reinterpret_cast<uint32_t*>(table[kCells]); }
  uint32_t* cell_of() const { return reinterpret_cast<uint32_t*>(table[kCellOf]); }
  uint32_t cell_x(float v) const {
    return static_cast<uint32_t>(std::clamp((v - xmin) * sx, 0.0f, static_cast<float>(side - 1)));
  }
  uint32_t cell_y(float v) const {
    return static_cast<uint32_t>(std::clamp((v - ymin) * sy, 0.0f, static_cast<float>(side - 1)));
  }
};

// Stage 1.
void triangle_table(Occlusion& o) {
  const Avatar::Data& d = *o.d;
  const FrameGeometry& g = *o.g;
  float* const* tb = o.table;
  for (uint32_t t = 0; t < d.triangle_count; ++t) {
    if (!g.front[t]) {
      tb[kInvArea][t] = 0.0f;
      continue;
    }
    const uint32_t* tri = d.triangles + 3 * t;
    const float ax = g.screen[2 * tri[0]], ay = g.screen[2 * tri[0] + 1];
    const float bx = g.screen[2 * tri[1]], by = g.screen[2 * tri[1] + 1];
    const float cx = g.screen[2 * tri[2]], cy = g.screen[2 * tri[2] + 1];
    const float px = (ax + bx + cx) * kThird, py = (ay + by + cy) * kThird;
    tb[kCentroidX][t] = px;
    tb[kCentroidY][t] = py;
    // The screen centroid has barycentric (1/3, 1/3, 1/3), so 1/z there is the corners' mean.
    tb[kCentroidInvZ][t] = (o.inv_z[tri[0]] + o.inv_z[tri[1]] + o.inv_z[tri[2]]) * kThird;
    tb[kBoxX0][t] = std::min(std::min(ax, bx), cx), tb[kBoxX1][t] = std::max(std::max(ax, bx), cx);
    tb[kBoxY0][t] = std::min(std::min(ay, by), cy), tb[kBoxY1][t] = std::max(std::max(ay, by), cy);
    const float area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
    tb[kInvArea][t] = std::fabs(area) < 1e-12f ? 0.0f : 1.0f / area;
    o.xmin = std::min(o.xmin, px), o.xmax = std::max(o.xmax, px);
    o.ymin = std::min(o.ymin, py), o.ymax = std::max(o.ymax, py);
    ++o.front_count;
  }
}

// Stage 2: the packed cells gx0 | gx1 << 8 | gy0 << 16 | gy1 << 24 of each occluder's box
// (kNoCells where it can hide nothing: not front-facing, no area, or its box misses every
// centroid), and the cell of each front-facing centroid.
void triangle_cells(Occlusion& o) {
  float* const* tb = o.table;
  uint32_t* cells = o.cells();
  uint32_t* cell_of = o.cell_of();
  for (uint32_t t = 0; t < o.d->triangle_count; ++t) {
    cells[t] = kNoCells;
    if (!o.g->front[t]) continue;
    cell_of[t] = o.cell_y(tb[kCentroidY][t]) * o.side + o.cell_x(tb[kCentroidX][t]);
    const float x0 = tb[kBoxX0][t], x1 = tb[kBoxX1][t], y0 = tb[kBoxY0][t], y1 = tb[kBoxY1][t];
    if (tb[kInvArea][t] == 0.0f || x1 < o.xmin || x0 > o.xmax || y1 < o.ymin || y0 > o.ymax) continue;
    cells[t] = o.cell_x(x0) | o.cell_x(x1) << 8 | o.cell_y(y0) << 16 | o.cell_y(y1) << 24;
  }
}

// Stage 3.
void sort_centroids(Occlusion& o) {
  const uint32_t cells = o.side * o.side;
  uint32_t* start = o.cell_start;
  const uint32_t* cell_of = o.cell_of();
  std::fill(start, start + cells + 1, 0u);
  for (uint32_t t = 0; t < o.d->triangle_count; ++t)
    if (o.g->front[t]) ++start[cell_of[t] + 1];
  for (uint32_t k = 0; k < cells; ++k) start[k + 1] += start[k];
  // start[k] serves as the fill cursor of cell k, then is shifted back to the cell's beginning.
  for (uint32_t t = 0; t < o.d->triangle_count; ++t) {
    if (!o.g->front[t]) continue;
    const uint32_t k = start[cell_of[t]]++;
    o.sorted[k] = t;
    for (int i = 0; i < 3; ++i) o.sorted_xyz[i][k] = o.table[kCentroidX + i][t];
  }
  for (uint32_t k = cells; k > 0; --k) start[k] = start[k - 1];
  start[0] = 0;
  // The padding after the last centroid holds defined values (the vector kernel masks them off).
  for (uint32_t k = o.front_count; k < o.front_count + kOcclusionPadding; ++k) {
    o.sorted[k] = 0;
    for (float* a : o.sorted_xyz) a[k] = 0.0f;
  }
}

// Stage 4.
void hide_occluded(const Occlusion& o, uint8_t* visible) {
  const float* const* tb = o.table;
  const float* sx = o.sorted_xyz[0];
  const float* sy = o.sorted_xyz[1];
  const float* siz = o.sorted_xyz[2];
  for (uint32_t u = 0; u < o.d->triangle_count; ++u) {
    const uint32_t packed = o.cells()[u];
    if (packed == kNoCells) continue;
    const uint32_t* tri = o.d->triangles + 3 * u;
    const float* scr = o.g->screen;
    const float ax = scr[2 * tri[0]], ay = scr[2 * tri[0] + 1];
    const float bx = scr[2 * tri[1]], by = scr[2 * tri[1] + 1];
    const float cx = scr[2 * tri[2]], cy = scr[2 * tri[2] + 1];
    const float iza = o.inv_z[tri[0]], izb = o.inv_z[tri[1]], izc = o.inv_z[tri[2]];
    const float x0 = tb[kBoxX0][u], x1 = tb[kBoxX1][u], y0 = tb[kBoxY0][u], y1 = tb[kBoxY1][u];
    const float inv_area = tb[kInvArea][u];
    const uint32_t gx0 = packed & 255, gx1 = packed >> 8 & 255, gy0 = packed >> 16 & 255, gy1 = packed >> 24;
    for (uint32_t gy = gy0; gy <= gy1; ++gy) {
      for (uint32_t k = o.cell_start[gy * o.side + gx0]; k < o.cell_start[gy * o.side + gx1 + 1]; ++k) {
        const uint32_t t = o.sorted[k];
        if (t == u || !visible[t]) continue;
        const float px = sx[k], py = sy[k];
        if (px < x0 || px > x1 || py < y0 || py > y1) continue;
        const float w0 = ((bx - px) * (cy - py) - (by - py) * (cx - px)) * inv_area;
        const float w1 = ((cx - px) * (ay - py) - (cy - py) * (ax - px)) * inv_area;
        const float w2 = 1.0f - w0 - w1;
        if (w0 < kInsideEps || w1 < kInsideEps || w2 < kInsideEps) continue;
        const float wu = w0 * iza + w1 * izb + w2 * izc;
        if (wu > siz[k] * kNearerFactor) visible[t] = 0;  // larger 1/z = nearer
      }
    }
  }
}

#if FACET_HAVE_AVX2
// Lanes t..t+7 that are triangles and face the camera, as 32-bit masks.
__attribute__((target("avx2"), always_inline)) inline __m256i front8(const Occlusion& o, uint32_t t) {
  const __m256i index = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(t)), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
  const __m256i in = _mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int>(o.d->triangle_count)), index);
  // triangle_front carries kOcclusionPadding bytes after the last triangle.
  const __m256i f = _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(o.g->front + t)));
  return _mm256_andnot_si256(_mm256_cmpeq_epi32(f, _mm256_setzero_si256()), in);
}

// Stage 1, 8 triangles at a time.
__attribute__((target("avx2"))) void triangle_table_avx2(Occlusion& o) {
  float* const* tb = o.table;
  const __m256 third = _mm256_set1_ps(kThird), one = _mm256_set1_ps(1.0f), tiny = _mm256_set1_ps(1e-12f);
  const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
  const __m256i corner = _mm256_setr_epi32(0, 3, 6, 9, 12, 15, 18, 21);
  __m256 xmin = _mm256_set1_ps(o.xmin), xmax = _mm256_set1_ps(o.xmax);
  __m256 ymin = _mm256_set1_ps(o.ymin), ymax = _mm256_set1_ps(o.ymax);
  const int* tris = reinterpret_cast<const int*>(o.d->triangles);
  for (uint32_t t = 0; t < o.d->triangle_count; t += 8) {
    const __m256i front = front8(o, t);
    const __m256i base = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(3 * t)), corner);
    const __m256i zero = _mm256_setzero_si256();
    __m256 x[3], y[3], iz[3];
    for (int c = 0; c < 3; ++c) {
      const __m256i v = _mm256_mask_i32gather_epi32(zero, tris, _mm256_add_epi32(base, _mm256_set1_epi32(c)), front, 4);
      const __m256i v2 = _mm256_add_epi32(v, v);
      x[c] = _mm256_i32gather_ps(o.g->screen, v2, 4);
      y[c] = _mm256_i32gather_ps(o.g->screen + 1, v2, 4);
      iz[c] = _mm256_i32gather_ps(o.inv_z, v, 4);
    }
    const __m256 px = _mm256_mul_ps(_mm256_add_ps(_mm256_add_ps(x[0], x[1]), x[2]), third);
    const __m256 py = _mm256_mul_ps(_mm256_add_ps(_mm256_add_ps(y[0], y[1]), y[2]), third);
    _mm256_storeu_ps(tb[kCentroidX] + t, px);
    _mm256_storeu_ps(tb[kCentroidY] + t, py);
    _mm256_storeu_ps(tb[kCentroidInvZ] + t, _mm256_mul_ps(_mm256_add_ps(_mm256_add_ps(iz[0], iz[1]), iz[2]), third));
    _mm256_storeu_ps(tb[kBoxX0] + t, _mm256_min_ps(_mm256_min_ps(x[0], x[1]), x[2]));
    _mm256_storeu_ps(tb[kBoxX1] + t, _mm256_max_ps(_mm256_max_ps(x[0], x[1]), x[2]));
    _mm256_storeu_ps(tb[kBoxY0] + t, _mm256_min_ps(_mm256_min_ps(y[0], y[1]), y[2]));
    _mm256_storeu_ps(tb[kBoxY1] + t, _mm256_max_ps(_mm256_max_ps(y[0], y[1]), y[2]));
    const __m256 area = _mm256_sub_ps(_mm256_mul_ps(_mm256_sub_ps(x[1], x[0]), _mm256_sub_ps(y[2], y[0])),
                                      _mm256_mul_ps(_mm256_sub_ps(y[1], y[0]), _mm256_sub_ps(x[2], x[0])));
    const __m256 degenerate = _mm256_cmp_ps(_mm256_and_ps(area, abs_mask), tiny, _CMP_LT_OQ);
    const __m256 keep = _mm256_andnot_ps(degenerate, _mm256_castsi256_ps(front));
    _mm256_storeu_ps(tb[kInvArea] + t, _mm256_and_ps(keep, _mm256_div_ps(one, area)));
    const __m256 f = _mm256_castsi256_ps(front);
    xmin = _mm256_blendv_ps(xmin, _mm256_min_ps(xmin, px), f), xmax = _mm256_blendv_ps(xmax, _mm256_max_ps(xmax, px), f);
    ymin = _mm256_blendv_ps(ymin, _mm256_min_ps(ymin, py), f), ymax = _mm256_blendv_ps(ymax, _mm256_max_ps(ymax, py), f);
    o.front_count += static_cast<uint32_t>(__builtin_popcount(static_cast<unsigned>(_mm256_movemask_ps(f))));
  }
  alignas(32) float lanes[4][8];
  _mm256_store_ps(lanes[0], xmin), _mm256_store_ps(lanes[1], xmax);
  _mm256_store_ps(lanes[2], ymin), _mm256_store_ps(lanes[3], ymax);
  for (int i = 0; i < 8; ++i) {
    o.xmin = std::min(o.xmin, lanes[0][i]), o.xmax = std::max(o.xmax, lanes[1][i]);
    o.ymin = std::min(o.ymin, lanes[2][i]), o.ymax = std::max(o.ymax, lanes[3][i]);
  }
}

// Stage 2, 8 triangles at a time.
__attribute__((target("avx2"))) void triangle_cells_avx2(Occlusion& o) {
  float* const* tb = o.table;
  const __m256 xmin = _mm256_set1_ps(o.xmin), xmax = _mm256_set1_ps(o.xmax);
  const __m256 ymin = _mm256_set1_ps(o.ymin), ymax = _mm256_set1_ps(o.ymax);
  const __m256 sx = _mm256_set1_ps(o.sx), sy = _mm256_set1_ps(o.sy);
  const __m256 zero = _mm256_setzero_ps(), last = _mm256_set1_ps(static_cast<float>(o.side - 1));
  const __m256i side = _mm256_set1_epi32(static_cast<int>(o.side));
  // std::clamp(v, 0, side - 1) for the values here (finite), then truncation as the cast does.
  auto cell = [&](__m256 v, __m256 lo, __m256 scale) __attribute__((target("avx2"), always_inline)) {
    return _mm256_cvttps_epi32(_mm256_min_ps(_mm256_max_ps(_mm256_mul_ps(_mm256_sub_ps(v, lo), scale), zero), last));
  };
  for (uint32_t t = 0; t < o.d->triangle_count; t += 8) {
    const __m256 front = _mm256_castsi256_ps(front8(o, t));
    const __m256 x0 = _mm256_loadu_ps(tb[kBoxX0] + t), x1 = _mm256_loadu_ps(tb[kBoxX1] + t);
    const __m256 y0 = _mm256_loadu_ps(tb[kBoxY0] + t), y1 = _mm256_loadu_ps(tb[kBoxY1] + t);
    const __m256i of = _mm256_add_epi32(_mm256_mullo_epi32(cell(_mm256_loadu_ps(tb[kCentroidY] + t), ymin, sy), side),
                                        cell(_mm256_loadu_ps(tb[kCentroidX] + t), xmin, sx));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(o.cell_of() + t), of);
    __m256 hides = _mm256_and_ps(front, _mm256_cmp_ps(_mm256_loadu_ps(tb[kInvArea] + t), zero, _CMP_NEQ_UQ));
    hides = _mm256_and_ps(hides, _mm256_cmp_ps(x1, xmin, _CMP_NLT_UQ));
    hides = _mm256_and_ps(hides, _mm256_cmp_ps(x0, xmax, _CMP_NGT_UQ));
    hides = _mm256_and_ps(hides, _mm256_cmp_ps(y1, ymin, _CMP_NLT_UQ));
    hides = _mm256_and_ps(hides, _mm256_cmp_ps(y0, ymax, _CMP_NGT_UQ));
    __m256i packed = cell(x0, xmin, sx);
    packed = _mm256_or_si256(packed, _mm256_slli_epi32(cell(x1, xmin, sx), 8));
    packed = _mm256_or_si256(packed, _mm256_slli_epi32(cell(y0, ymin, sy), 16));
    packed = _mm256_or_si256(packed, _mm256_slli_epi32(cell(y1, ymin, sy), 24));
    packed = _mm256_blendv_epi8(_mm256_set1_epi32(-1), packed, _mm256_castps_si256(hides));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(o.cells() + t), packed);
  }
}

// Stage 4, each occluder against 8 centroids at a time, each comparison the negation of the
// portable loop's `continue`, NaN included. Reads up to 7 centroids past a cell row's end (the
// arrays' padding) and masks them off.
__attribute__((target("avx2"))) void hide_occluded_avx2(const Occlusion& o, uint8_t* visible) {
  const float* const* tb = o.table;
  const __m256 one = _mm256_set1_ps(1.0f), eps = _mm256_set1_ps(kInsideEps), nearer = _mm256_set1_ps(kNearerFactor);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const float* scr = o.g->screen;
  for (uint32_t u = 0; u < o.d->triangle_count; ++u) {
    const uint32_t packed = o.cells()[u];
    if (packed == kNoCells) continue;
    const uint32_t* tri = o.d->triangles + 3 * u;
    const __m256 ax = _mm256_broadcast_ss(scr + 2 * tri[0]), ay = _mm256_broadcast_ss(scr + 2 * tri[0] + 1);
    const __m256 bx = _mm256_broadcast_ss(scr + 2 * tri[1]), by = _mm256_broadcast_ss(scr + 2 * tri[1] + 1);
    const __m256 cx = _mm256_broadcast_ss(scr + 2 * tri[2]), cy = _mm256_broadcast_ss(scr + 2 * tri[2] + 1);
    const __m256 iza = _mm256_broadcast_ss(o.inv_z + tri[0]), izb = _mm256_broadcast_ss(o.inv_z + tri[1]);
    const __m256 izc = _mm256_broadcast_ss(o.inv_z + tri[2]);
    const __m256 x0 = _mm256_broadcast_ss(tb[kBoxX0] + u), x1 = _mm256_broadcast_ss(tb[kBoxX1] + u);
    const __m256 y0 = _mm256_broadcast_ss(tb[kBoxY0] + u), y1 = _mm256_broadcast_ss(tb[kBoxY1] + u);
    const __m256 inv_area = _mm256_broadcast_ss(tb[kInvArea] + u);
    const __m256i self = _mm256_set1_epi32(static_cast<int>(u));
    const uint32_t gx0 = packed & 255, gx1 = packed >> 8 & 255, gy0 = packed >> 16 & 255, gy1 = packed >> 24;
    for (uint32_t gy = gy0; gy <= gy1; ++gy) {
      const uint32_t k0 = o.cell_start[gy * o.side + gx0], k1 = o.cell_start[gy * o.side + gx1 + 1];
      const __m256i end = _mm256_set1_epi32(static_cast<int>(k1));
      for (uint32_t k = k0; k < k1; k += 8) {
        const __m256 px = _mm256_loadu_ps(o.sorted_xyz[0] + k), py = _mm256_loadu_ps(o.sorted_xyz[1] + k);
        const __m256i t = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(o.sorted + k));
        const __m256i index = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(k)), lane);
        const __m256i live = _mm256_andnot_si256(_mm256_cmpeq_epi32(t, self), _mm256_cmpgt_epi32(end, index));
        __m256 m = _mm256_and_ps(_mm256_castsi256_ps(live), _mm256_cmp_ps(px, x0, _CMP_NLT_UQ));
        m = _mm256_and_ps(m, _mm256_cmp_ps(px, x1, _CMP_NGT_UQ));
        m = _mm256_and_ps(m, _mm256_cmp_ps(py, y0, _CMP_NLT_UQ));
        m = _mm256_and_ps(m, _mm256_cmp_ps(py, y1, _CMP_NGT_UQ));
        const __m256 w0 = _mm256_mul_ps(_mm256_sub_ps(_mm256_mul_ps(_mm256_sub_ps(bx, px), _mm256_sub_ps(cy, py)),
                                                      _mm256_mul_ps(_mm256_sub_ps(by, py), _mm256_sub_ps(cx, px))),
                                        inv_area);
        const __m256 w1 = _mm256_mul_ps(_mm256_sub_ps(_mm256_mul_ps(_mm256_sub_ps(cx, px), _mm256_sub_ps(ay, py)),
                                                      _mm256_mul_ps(_mm256_sub_ps(cy, py), _mm256_sub_ps(ax, px))),
                                        inv_area);
        const __m256 w2 = _mm256_sub_ps(_mm256_sub_ps(one, w0), w1);
        m = _mm256_and_ps(m, _mm256_cmp_ps(w0, eps, _CMP_NLT_UQ));
        m = _mm256_and_ps(m, _mm256_cmp_ps(w1, eps, _CMP_NLT_UQ));
        m = _mm256_and_ps(m, _mm256_cmp_ps(w2, eps, _CMP_NLT_UQ));
        const __m256 wu =
            _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(w0, iza), _mm256_mul_ps(w1, izb)), _mm256_mul_ps(w2, izc));
        m = _mm256_and_ps(m, _mm256_cmp_ps(wu, _mm256_mul_ps(_mm256_loadu_ps(o.sorted_xyz[2] + k), nearer), _CMP_GT_OQ));
        for (unsigned bits = static_cast<unsigned>(_mm256_movemask_ps(m)); bits; bits &= bits - 1)
          visible[o.sorted[k + static_cast<uint32_t>(__builtin_ctz(bits))]] = 0;
      }
    }
  }
}
#endif

// Stages 1, 2 and 4 of one kind.
struct OcclusionKernels {
  void (*table)(Occlusion&);
  void (*cells)(Occlusion&);
  void (*hide)(const Occlusion&, uint8_t*);
};

const OcclusionKernels& occlusion_kernels() {
  static constexpr OcclusionKernels kPortable{triangle_table, triangle_cells, hide_occluded};
#if FACET_HAVE_AVX2
  static constexpr OcclusionKernels kAvx2{triangle_table_avx2, triangle_cells_avx2, hide_occluded_avx2};
  if (g_cpu_avx2) return kAvx2;
#endif
  return kPortable;
}

void occlusion_test(const Avatar::Data& d, const FrameGeometry& g, Span<std::byte> ws, const WorkspaceLayout& wl,
                    uint8_t* visible) {
  Occlusion o;
  o.d = &d;
  o.g = &g;
  for (uint32_t i = 0; i < kOcclusionArrayCount; ++i) o.table[i] = carve<float>(ws, wl.occlusion_table[i]);
  o.cell_start = carve<uint32_t>(ws, wl.occlusion_cell_start);
  o.sorted = carve<uint32_t>(ws, wl.occlusion_sorted);
  for (int i = 0; i < 3; ++i) o.sorted_xyz[i] = carve<float>(ws, wl.occlusion_sorted_xyz[i]);
  float* inv_z = carve<float>(ws, wl.occlusion_inv_z);   // per vertex: 1/z, affine in screen space
  for (uint32_t i = 0; i < d.vertex_count; ++i) inv_z[i] = 1.0f / g.camera[3 * i + 2];
  o.inv_z = inv_z;
  o.front_count = 0;
  o.xmin = 1e30f, o.xmax = -1e30f, o.ymin = 1e30f, o.ymax = -1e30f;
  std::memcpy(visible, g.front, d.triangle_count);
  const OcclusionKernels& k = occlusion_kernels();
  k.table(o);
  if (o.front_count < 2) return;
  // About two centroids per cell, at most kOcclusionGridSide^2 cells.
  o.side = std::clamp<uint32_t>(static_cast<uint32_t>(std::sqrt(o.front_count * 0.5f)), 1, kOcclusionGridSide);
  o.sx = static_cast<float>(o.side) / std::max(o.xmax - o.xmin, 1e-6f);
  o.sy = static_cast<float>(o.side) / std::max(o.ymax - o.ymin, 1e-6f);
  k.cells(o);
  sort_centroids(o);
  k.hide(o, visible);
}

}  // namespace

Status EvaluateJob::Validate() {
  Status s = validate_frame_inputs(avatar, shape, texture, pose, camera, workspace, &error);
  if (s != Status::kOk) return s;
  if ((s = validate_mirroring(mirror_far_side, mirror_beyond_rad, &error)) != Status::kOk) return s;
  const Avatar::Data& d = *avatar->data();
  const size_t L = d.vertex_count;
  if ((s = check_output(model_vertices, 3 * L, "model_vertices: size != 3 * vertex_count()", &error)) != Status::kOk) return s;
  if ((s = check_output(camera_vertices, 3 * L, "camera_vertices: size != 3 * vertex_count()", &error)) != Status::kOk) return s;
  if ((s = check_output(screen_vertices, 2 * L, "screen_vertices: size != 2 * vertex_count()", &error)) != Status::kOk) return s;
  if ((s = check_output(morph_weights, d.mode_count, "morph_weights: size != shape_mode_count()", &error)) != Status::kOk) return s;
  if ((s = check_output(texture_weights, d.prototype_count, "texture_weights: size != prototype_count()", &error)) != Status::kOk) return s;
  if ((s = check_output(rigid_screen_vertices, 2 * size_t{d.rigid_vertex_count},
                        "rigid_screen_vertices: size != 2 * rigid_vertex_count()", &error)) != Status::kOk)
    return s;
  if (!triangle_visible.empty() && (triangle_visible.size != d.triangle_count || !triangle_visible.data)) {
    error = "triangle_visible: size != triangle_count()";
    return Status::kBufferSize;
  }
  return Status::kOk;
}

Status EvaluateJob::Run() {
  const Status s = Validate();
  if (s != Status::kOk) return s;
  const Avatar::Data& d = *avatar->data();
  const FrameGeometry g = compute_frame_geometry(d, shape.data, texture.data, pose, camera, workspace,
                                                 !rigid_screen_vertices.empty(), mirror_far_side, mirror_beyond_rad);
  const size_t L = d.vertex_count;
  if (!model_vertices.empty()) std::memcpy(model_vertices.data, g.model, 3 * L * sizeof(float));
  if (!camera_vertices.empty()) std::memcpy(camera_vertices.data, g.camera, 3 * L * sizeof(float));
  if (!screen_vertices.empty()) std::memcpy(screen_vertices.data, g.screen, 2 * L * sizeof(float));
  // The glTF morph targets are the modes scaled by sqrt(eigenvalue): weight k = s_k.
  if (!morph_weights.empty()) std::memcpy(morph_weights.data, shape.data, d.mode_count * sizeof(float));
  if (!texture_weights.empty()) std::memcpy(texture_weights.data, g.texture_weights, d.prototype_count * sizeof(float));
  if (!rigid_screen_vertices.empty())
    std::memcpy(rigid_screen_vertices.data, g.rigid_screen, 2 * size_t{d.rigid_vertex_count} * sizeof(float));
  if (!triangle_visible.empty()) occlusion_test(d, g, workspace, workspace_layout(d), triangle_visible.data);
  if (view_blend) *view_blend = g.blend;
  error = "";
  return Status::kOk;
}

}  // namespace facet
