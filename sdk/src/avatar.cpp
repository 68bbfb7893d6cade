// facet::Avatar: validation of a format::Asset, decoding of its images and packing of everything
// the runtime needs into one immutable block (see avatar.hpp).
#include "facet/avatar.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <climits>
#include <cstring>
#include <iterator>
#include <atomic>
#include <new>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>

#include "avatar_data.h"
#include "frame_geometry.h"
#include "facet/format/asset.h"
#include "facet/format/gltf_io.h"
#include "facet/format/landmarks.h"
#include "facet/format/image_codec.h"
#include "facet/format/validate.h"
#include "facet/workspace.hpp"

namespace facet {
namespace {

// The x-range [*xmin, *xmax] of triangle a, b, c within the band of rows lo <= y <= hi; false if
// the triangle misses the band.
bool triangle_band_range(const float* a, const float* b, const float* c, float lo, float hi, float* xmin,
                         float* xmax) {
  *xmin = 1e30f, *xmax = -1e30f;
  const float* e[3][2] = {{a, b}, {b, c}, {c, a}};
  for (auto& edge : e) {
    const float* p = edge[0];
    const float* q = edge[1];
    const float dy = q[1] - p[1];
    float t0 = 0.0f, t1 = 1.0f;
    if (std::fabs(dy) < 1e-12f) {
      if (p[1] < lo || p[1] > hi) continue;
    } else {
      float ta = (lo - p[1]) / dy, tb = (hi - p[1]) / dy;
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) continue;
    }
    const float xa = p[0] + t0 * (q[0] - p[0]), xb = p[0] + t1 * (q[0] - p[0]);
    *xmin = std::min({*xmin, xa, xb});
    *xmax = std::max({*xmax, xa, xb});
  }
  return *xmin <= *xmax;
}

// Marks the layout texels a layout triangle's samples can touch: per texel row j, the x-range of
// the triangle within the band [j - 1, j + 2], dilated by 2 texels. Only rows first_row ..
// last_row are visited.
void mark_layout_spans(const float* a, const float* b, const float* c, int W, int H, int32_t* spans, int* first_row,
                       int* last_row) {
  const float ymin = std::min({a[1], b[1], c[1]}), ymax = std::max({a[1], b[1], c[1]});
  const int j0 = std::max(0, static_cast<int>(std::floor(std::max(ymin, -4.0f))) - 2);
  const int j1 = std::min(H - 1, static_cast<int>(std::ceil(std::min(ymax, static_cast<float>(H) + 4.0f))) + 2);
  *first_row = j0;
  *last_row = j1;
  for (int j = j0; j <= j1; ++j) {
    float xmin, xmax;
    if (!triangle_band_range(a, b, c, static_cast<float>(j) - 1.0f, static_cast<float>(j) + 2.0f, &xmin, &xmax))
      continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::max(xmin, -4.0f) - 0.5f)) - 2);
    const int x1 = std::min(W - 1, static_cast<int>(std::floor(std::min(xmax, static_cast<float>(W) + 4.0f) - 0.5f)) + 3);
    if (x0 > x1) continue;
    spans[2 * j] = std::min(spans[2 * j], x0);
    spans[2 * j + 1] = std::max(spans[2 * j + 1], x1);
  }
}

// Appends the texel spans of triangle a, b, c (mark_layout_spans) to `spans`, one [x0, x1] pair per
// row from the returned first row on. `rows` is 2H scratch, empty (INT_MAX, -1) on entry and on
// return.
int append_triangle_spans(const float* a, const float* b, const float* c, int W, int H, int32_t* rows,
                          std::vector<int32_t>* spans) {
  int first = 0, last = -1;
  mark_layout_spans(a, b, c, W, H, rows, &first, &last);
  for (int j = first; j <= last; ++j) {
    int32_t* r = rows + 2 * static_cast<size_t>(j);
    spans->push_back(r[0]);
    spans->push_back(r[1]);
    r[0] = INT_MAX, r[1] = -1;
  }
  return last >= first ? first : 0;
}

// Whether the mask (W x H) is 255 on every texel a bilinear sample inside layout triangle a, b, c
// reads: a sample at (u, v) reads texels floor(u - 0.5) and the next, likewise in v (clamped to the
// image), so texel row j serves samples with v in [j - 0.5, j + 1.5), each row's texels from
// floor(xmin - 0.5) to floor(xmax - 0.5) + 1 of the triangle in that band. A margin of 1/16 texel
// on every side covers pixels a frame draws on a triangle's very edge.
bool footprint_opaque(const float* a, const float* b, const float* c, int W, int H, const uint8_t* mask) {
  constexpr float kMargin = 1.0f / 16.0f;
  const float ymin = std::min({a[1], b[1], c[1]}), ymax = std::max({a[1], b[1], c[1]});
  if (!(ymin > -4.0f && ymax < static_cast<float>(H) + 4.0f)) return false;
  const int j0 = std::max(0, static_cast<int>(std::floor(ymin - 0.5f - kMargin)));
  const int j1 = std::min(H - 1, static_cast<int>(std::floor(ymax - 0.5f + kMargin)) + 1);
  for (int j = j0; j <= j1; ++j) {
    float xmin, xmax;
    if (!triangle_band_range(a, b, c, static_cast<float>(j) - 0.5f - kMargin, static_cast<float>(j) + 1.5f + kMargin,
                             &xmin, &xmax))
      continue;
    if (!(xmin > -4.0f && xmax < static_cast<float>(W) + 4.0f)) return false;
    const int x0 = std::max(0, static_cast<int>(std::floor(xmin - 0.5f - kMargin)));
    const int x1 = std::min(W - 1, static_cast<int>(std::floor(xmax - 0.5f + kMargin)) + 1);
    for (int x = x0; x <= x1; ++x)
      if (mask[static_cast<size_t>(j) * static_cast<size_t>(W) + static_cast<size_t>(x)] != 255) return false;
  }
  return true;
}

constexpr size_t kBlockAlignment = 64;

// A rigid triangle goes on view b's canvas only if its area in the other view's reference frame is
// at most this many times its area in view b's.
constexpr float kCanvasMaxAreaRatio = 2.0f;

// A reference texel shows the subject where some channel differs from the background frame by
// more than this (the set itself differs by its compression noise, a few levels).
constexpr int kSubjectLevels = 12;
// A rigid triangle whose texels in a view show the subject at this share or more takes that view
// at full weight; below it, at the share over this (Avatar::rigid_triangle_view_weight).
constexpr float kSubjectFullShare = 0.9f;

// A rigid canvas while the avatar is made (avatar_data.h, RigidCanvasData).
struct RigidCanvas {
  std::vector<uint8_t> on, other;
  std::vector<uint32_t> span_start;
  std::vector<int32_t> span_row0, spans;
};

size_t align_up(size_t v, size_t a) { return (v + a - 1) / a * a; }

// Two-pass packing: the first pass (base == nullptr) only measures, the second places.
class BlockPacker {
 public:
  explicit BlockPacker(std::byte* base) : base_(base) {}
  template <class T>
  T* place(size_t count) {
    offset_ = align_up(offset_, kBlockAlignment);
    T* p = base_ ? reinterpret_cast<T*>(base_ + offset_) : nullptr;
    offset_ += count * sizeof(T);
    return p;
  }
  template <class T>
  const T* copy(const T* src, size_t count) {
    T* p = place<T>(count);
    if (p && count) std::memcpy(p, src, count * sizeof(T));
    return p;
  }
  size_t size() const { return offset_; }

 private:
  std::byte* base_;
  size_t offset_ = 0;
};

// Distance between consecutive prototype images of a view in the block: the image bytes plus at
// least 32 bytes of padding, rounded to 64 bytes, and an odd number of 64-byte lines. The synthesizer
// reads the same texel of all prototypes together; with a stride that is a multiple of 4 KiB
// (as 256 x 192 x 3 is) all those reads would fall in one L1 cache set and alias each other.
size_t prototype_stride_bytes(uint32_t width_px, uint32_t height_px) {
  size_t s = align_up(size_t{width_px} * height_px * 3 + 32, 64);
  if ((s / 64) % 2 == 0) s += 64;
  return s;
}

// Yaw (atan2(x, z)) of the camera centre C = -R^T t in model space.
float camera_yaw(const Camera& c) {
  const double x = -(c.R[0] * c.t[0] + c.R[3] * c.t[1] + c.R[6] * c.t[2]);
  const double z = -(c.R[2] * c.t[0] + c.R[5] * c.t[1] + c.R[8] * c.t[2]);
  return static_cast<float>(std::atan2(x, z));
}

Error invalid(std::string msg) { return Error::make(Status::kInvalidAsset, std::move(msg)); }

// The head's plane of symmetry in model space (n . X = offset, |n| = 1), from the iBUG-68 mirror
// pairs (format::ibug_mirror_partner) among the landmarks of the rigid part and the mean shape:
// brows, nose wings, eyes and lips. The jaw outline (0-16) is left out: an occluding contour, its
// triangulated depth is the least certain. n is the mean of the pairs' differences, each turned
// the way of the first; the offset the mean of their midpoints along n. False with fewer than 4
// pairs.
bool mirror_plane_of(const format::Asset& a, double n[3], double* offset) {
  std::array<const float*, format::kIbugLandmarkCount> at{};
  auto mark = [&at](const std::vector<int32_t>& ids, const std::vector<float>& xyz) {
    for (size_t i = 0; i < ids.size() && 3 * i + 2 < xyz.size(); ++i)
      if (ids[i] >= 0 && ids[i] < format::kIbugLandmarkCount && !at[static_cast<size_t>(ids[i])])
        at[static_cast<size_t>(ids[i])] = &xyz[3 * i];
  };
  mark(a.rigid.landmark_ids, a.rigid.positions);
  mark(a.shape.landmark_ids, a.shape.mean);
  std::vector<std::array<const float*, 2>> pairs;
  for (int id = 17; id < format::kIbugLandmarkCount; ++id) {
    const int partner = format::ibug_mirror_partner(id);
    if (partner > id && at[static_cast<size_t>(id)] && at[static_cast<size_t>(partner)])
      pairs.push_back({at[static_cast<size_t>(id)], at[static_cast<size_t>(partner)]});
  }
  if (pairs.size() < 4) return false;
  double dir[3] = {0, 0, 0}, first[3];
  for (int k = 0; k < 3; ++k) first[k] = static_cast<double>(pairs[0][1][k]) - pairs[0][0][k];
  for (const auto& pr : pairs) {
    double d[3], dot = 0;
    for (int k = 0; k < 3; ++k) d[k] = static_cast<double>(pr[1][k]) - pr[0][k], dot += d[k] * first[k];
    for (int k = 0; k < 3; ++k) dir[k] += dot < 0 ? -d[k] : d[k];
  }
  const double len = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
  if (!(len > 0) || !std::isfinite(len)) return false;
  for (int k = 0; k < 3; ++k) n[k] = dir[k] / len;
  double sum = 0;
  for (const auto& pr : pairs)
    for (int k = 0; k < 3; ++k) sum += n[k] * 0.5 * (static_cast<double>(pr[0][k]) + pr[1][k]);
  *offset = sum / static_cast<double>(pairs.size());
  return std::isfinite(*offset);
}

// Structural checks the runtime relies on for memory safety, whatever the validator says.
Error check_structure(const format::Asset& a) {
  const auto& s = a.shape;
  const size_t L = s.vertex_count, K = s.mode_count, N = a.prototype_count;
  if (L == 0 || N == 0) return invalid("asset has no vertices or no prototypes");
  if (s.mean.size() != 3 * L) return invalid("shape.mean size != 3 * vertex_count");
  if (s.modes.size() != K * 3 * L) return invalid("shape.modes size != mode_count * 3 * vertex_count");
  if (s.eigenvalues.size() != K) return invalid("shape.eigenvalues size != mode_count");
  if (s.triangles.size() % 3 != 0 || s.triangles.empty()) return invalid("shape.triangles not a multiple of 3");
  for (uint32_t i : s.triangles)
    if (i >= L) return invalid("shape.triangles index out of range");
  for (float e : s.eigenvalues)
    if (!(e > 0) || !std::isfinite(e)) return invalid("shape.eigenvalues must be positive and finite");
  const auto& r = a.rigid;
  const size_t R = r.positions.size() / 3;
  if (r.positions.size() % 3 != 0 || r.triangles.size() % 3 != 0) return invalid("rigid arrays not multiples of 3");
  if (r.uv0.size() != 2 * R || r.uv1.size() != 2 * R) return invalid("rigid uv0/uv1 size != 2 * rigid vertex count");
  for (uint32_t i : r.triangles)
    if (i >= R) return invalid("rigid.triangles index out of range");
  if (a.prototype_shape_coefficients.size() != N * K) return invalid("prototype_shape_coefficients size != N * K");
  if (a.reference_prototype >= N) return invalid("reference_prototype out of range");
  for (size_t v = 0; v < kViewCount; ++v) {
    const auto& vl = a.views[v];
    if (vl.width_px < 2 || vl.height_px < 2 || vl.width_px > 16384 || vl.height_px > 16384)
      return invalid("view layout size must be 2..16384 pixels per side");
    if (vl.vertices_px.size() != 2 * L) return invalid("view layout vertices size != 2 * vertex_count");
    if (vl.triangles.size() % 3 != 0) return invalid("view layout triangles not a multiple of 3");
    for (uint32_t i : vl.triangles)
      if (i >= L) return invalid("view layout triangle index out of range");
    if (vl.prototypes.size() != N) return invalid("view prototype count != prototype_count");
    if (!(vl.scale > 0) || !std::isfinite(vl.scale)) return invalid("view layout scale must be positive");
    const auto& c = a.cameras[v];
    if (!(c.fx_px > 0) || !(c.fy_px > 0)) return invalid("camera focal lengths must be positive");
    if (c.image_width_px < 2 || c.image_height_px < 2 || c.image_width_px > 16384 || c.image_height_px > 16384)
      return invalid("camera image size must be 2..16384 pixels per side");
  }
  const auto& p = a.phonemes;
  const size_t C = p.class_names.size(), D = K + N;
  if (C == 0 || p.silence_class >= C) return invalid("phoneme classes empty or silence_class out of range");
  if (p.means.size() != C * D || p.variances.size() != C * D)
    return invalid("phoneme means/variances size != class_count * (K + N)");
  for (float v : p.variances)
    if (!(v > 0) || !std::isfinite(v)) return invalid("phoneme variances must be positive");
  for (const auto& e : p.inventory)
    if (e.second >= C) return invalid("phoneme inventory class out of range");
  if (p.smoothness_order != 1 && p.smoothness_order != 2) return invalid("smoothness_order must be 1 or 2");
  if (!(p.smoothness >= 0) || !std::isfinite(p.smoothness)) return invalid("smoothness must be >= 0");
  if (!p.smoothness_weights.empty() && p.smoothness_weights.size() != D)
    return invalid("phoneme smoothness_weights size != K + N");
  for (float w : p.smoothness_weights)
    if (!(w > 0) || !std::isfinite(w)) return invalid("phoneme smoothness weights must be positive");
  if (!p.shape_covariances.empty() && (K == 0 || p.shape_covariances.size() != C * K * K))
    return invalid("phoneme shape_covariances size != class_count * K * K");
  if (!p.dominance_targets.empty() || !p.dominance_weights.empty() || !p.dominance_timing.empty()) {
    if (p.dominance_targets.size() != C * D || p.dominance_weights.size() != C * D || p.dominance_timing.size() != C * 3)
      return invalid("phoneme dominance model sizes != class_count * (K + N), class_count * (K + N), class_count * 3");
    for (float v : p.dominance_targets)
      if (!std::isfinite(v)) return invalid("phoneme dominance targets must be finite");
    for (float v : p.dominance_weights)
      if (!(v > 0) || !std::isfinite(v)) return invalid("phoneme dominance weights must be finite and positive");
    for (size_t c = 0; c < C; ++c) {
      const float* g = p.dominance_timing.data() + 3 * c;
      if (!(g[0] >= 0 && g[0] <= 0.5f) || !(g[1] > 0) || !(g[2] > 0) || !std::isfinite(g[1]) || !std::isfinite(g[2]))
        return invalid("phoneme dominance timing: plateau fraction in [0, 0.5], rates finite and positive");
    }
  }
  if (!p.shape_texture_table.empty() || !p.shape_texture_scale.empty() || p.shape_texture_neighbours != 0) {
    if (K == 0 || D <= K || p.shape_texture_table.empty() || p.shape_texture_table.size() % D != 0 ||
        p.shape_texture_scale.size() != K)
      return invalid("phoneme texture by shape: the table must be whole rows of K + N values and the scale K values");
    const size_t R = p.shape_texture_table.size() / D;
    if (p.shape_texture_neighbours < 1 || p.shape_texture_neighbours > R)
      return invalid("phoneme texture by shape: neighbours must lie in [1, rows]");
    if (!(p.shape_texture_blend >= 0 && p.shape_texture_blend <= 1))
      return invalid("phoneme texture by shape: blend must lie in [0, 1]");
    for (float v : p.shape_texture_table)
      if (!std::isfinite(v)) return invalid("phoneme texture by shape: the table must be finite");
    for (float v : p.shape_texture_scale)
      if (!(v > 0) || !std::isfinite(v)) return invalid("phoneme texture by shape: the scale must be finite and positive");
  }
  if (!(a.frame_rate_hz > 0) || !std::isfinite(a.frame_rate_hz)) return invalid("frame_rate_hz must be positive");
  return {};
}

// One image to decode at load time, with where it lives in the asset's JSON (for the report).
struct DecodeTask {
  const format::Image* image = nullptr;
  uint32_t width_px = 0, height_px = 0, channels = 0;
  std::string pointer;   // JSON pointer, as the validator names it
  std::string what;      // "prototype 3", "mask", "reference frame"
  std::vector<uint8_t> pixels;
  format::Error error;   // decode failure (code kImageSize: the file's size differs)
};

void decode_task(DecodeTask* t) {
  const format::Image& img = *t->image;
  if (img.width_px != t->width_px || img.height_px != t->height_px) {
    t->error = format::Error::make(format::ErrorCode::kImageSize, "declared size differs from the layout/camera size");
    return;
  }
  // decode_image converts to the declared channel count; ask for the count the runtime needs.
  if (img.channels == t->channels) {
    t->error = format::decode_image(img, &t->pixels);
  } else {
    format::Image decl;
    decl.mime_type = img.mime_type;
    decl.width_px = img.width_px;
    decl.height_px = img.height_px;
    decl.channels = t->channels;
    decl.encoded = img.encoded;
    t->error = format::decode_image(decl, &t->pixels);
  }
  if (t->error.ok() && t->pixels.size() != size_t{t->width_px} * t->height_px * t->channels)
    t->error = format::Error::make(format::ErrorCode::kImageSize, "decoded size mismatch");
}

// Decodes all tasks, spread over up to 8 threads (the images are independent; loading is the
// one place that may take time and threads). Falls back to the calling thread alone when no
// thread can be started.
void decode_all(std::vector<DecodeTask>* tasks) {
  std::atomic<size_t> next{0};
  auto work = [&next, tasks] {
    for (size_t i = next++; i < tasks->size(); i = next++) decode_task(&(*tasks)[i]);
  };
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const size_t helpers = std::min<size_t>({size_t{hw} - 1, 7, tasks->size() / 4});
  std::vector<std::thread> threads;
  threads.reserve(helpers);
  for (size_t i = 0; i < helpers; ++i) {
    try {
      threads.emplace_back(work);
    } catch (const std::system_error&) {
      break;   // no more threads: the others (and this one) do the rest
    }
  }
  work();
  for (std::thread& t : threads) t.join();
}

// format::validate without its image pass: the images are decoded (and so checked) by the
// loader itself, in parallel, and their failures are added to the report under the validator's
// codes and pointers. The validator sees a copy whose image bytes are dropped (declarations kept);
// its messages about those images (undecodable / size) are then dropped, since the loader's own
// decode reports both, at the same JSON pointers.
format::ValidationReport validate_without_image_pass(const format::Asset& a, const std::vector<DecodeTask>& tasks) {
  format::Asset copy = a;   // the encoded bytes are a few MB; copying them costs well under 1 ms
  for (auto& v : copy.views) {
    for (auto& im : v.prototypes) std::vector<uint8_t>().swap(im.encoded);
    std::vector<uint8_t>().swap(v.mask.encoded);
    std::vector<uint8_t>().swap(v.reference_frame.encoded);
    std::vector<uint8_t>().swap(v.background_frame.encoded);
  }
  format::ValidationReport r = format::validate(copy);
  format::ValidationReport out;
  for (auto& m : r.messages) {
    const bool image_code = m.code == "FACET_IMAGE_UNDECODABLE" || m.code == "FACET_IMAGE_SIZE_MISMATCH";
    bool ours = false;
    for (const DecodeTask& t : tasks) ours = ours || (image_code && m.pointer == t.pointer);
    if (!ours) out.messages.push_back(std::move(m));
  }
  return out;
}

}  // namespace

Camera to_camera(const format::Camera& c) {
  Camera out;
  out.width_px = c.image_width_px;
  out.height_px = c.image_height_px;
  out.fx_px = c.fx_px;
  out.fy_px = c.fy_px;
  out.cx_px = c.cx_px;
  out.cy_px = c.cy_px;
  out.R = c.R;
  out.t = c.t;
  return out;
}

bool normalize_phoneme_key(const char* symbol, char* out, size_t cap, bool fold_case) {
  size_t n = 0;
  const auto* s = reinterpret_cast<const unsigned char*>(symbol);
  while (*s) {
    unsigned char c = *s;
    // U+02C8 (ˈ) and U+02CC (ˌ) are CB 88 / CB 8C in UTF-8.
    if (c == 0xCB && (s[1] == 0x88 || s[1] == 0x8C)) {
      s += 2;
      continue;
    }
    if (c == '\'' || c == ',' || (c >= '0' && c <= '9')) {
      ++s;
      continue;
    }
    if (fold_case && c >= 'A' && c <= 'Z') c = static_cast<unsigned char>(c - 'A' + 'a');
    if (n + 1 >= cap) return false;
    out[n++] = static_cast<char>(c);
    ++s;
  }
  out[n] = '\0';
  return n > 0;
}

Avatar::Avatar() = default;
Avatar::~Avatar() {
  if (data_) {
    data_->~Data();
    ::operator delete(static_cast<void*>(data_), std::align_val_t(kBlockAlignment));
  }
}
Avatar::Avatar(Avatar&& o) noexcept : data_(o.data_) { o.data_ = nullptr; }
Avatar& Avatar::operator=(Avatar&& o) noexcept {
  if (this != &o) {
    Avatar tmp(std::move(*this));
    data_ = o.data_;
    o.data_ = nullptr;
  }
  return *this;
}

Error Avatar::create(const format::Asset& a, Avatar* out) {
  if (!out) return Error::make(Status::kInvalidArgument, "out is null");
  *out = Avatar();
  Error err = check_structure(a);
  if (!err.ok()) return err;
  const uint32_t N = a.prototype_count;
  // Decode every image once (temporary buffers; the block gets the copies), in parallel.
  std::vector<DecodeTask> tasks;
  tasks.reserve(kViewCount * (N + 2));
  for (size_t v = 0; v < kViewCount; ++v) {
    const auto& vl = a.views[v];
    const std::string vp = "/extensions/FACET_talking_head/views/" + std::to_string(v);
    for (uint32_t i = 0; i < N; ++i)
      tasks.push_back({&vl.prototypes[i], vl.width_px, vl.height_px, 3, vp + "/prototypes/" + std::to_string(i),
                       "prototype " + std::to_string(i), {}, {}});
    tasks.push_back({&vl.mask, vl.width_px, vl.height_px, 1, vp + "/mask", "mask", {}, {}});
    tasks.push_back({&vl.reference_frame, a.cameras[v].image_width_px, a.cameras[v].image_height_px, 3,
                     vp + "/referenceFrame", "reference frame", {}, {}});
  }
  // The optional background frames after all of them.
  std::array<int, kViewCount> background_task;
  for (size_t v = 0; v < kViewCount; ++v) {
    background_task[v] = -1;
    if (a.views[v].background_frame.encoded.empty()) continue;
    background_task[v] = static_cast<int>(tasks.size());
    tasks.push_back({&a.views[v].background_frame, a.cameras[v].image_width_px, a.cameras[v].image_height_px, 3,
                     "/extensions/FACET_talking_head/views/" + std::to_string(v) + "/backgroundFrame", "background frame",
                     {}, {}});
  }
  decode_all(&tasks);
  format::ValidationReport report = validate_without_image_pass(a, tasks);
  for (const DecodeTask& t : tasks) {
    if (t.error.ok()) continue;
    const bool size = t.error.code == format::ErrorCode::kImageSize;
    report.add(size ? "FACET_IMAGE_SIZE_MISMATCH" : "FACET_IMAGE_UNDECODABLE", format::Severity::kError, t.pointer,
               t.what + ": " + t.error.message);
  }
  if (!report.valid()) return invalid("asset does not validate:\n" + report.to_text());

  const uint32_t L = a.shape.vertex_count, K = a.shape.mode_count;
  const uint32_t M = static_cast<uint32_t>(a.shape.triangles.size() / 3);
  const uint32_t R = static_cast<uint32_t>(a.rigid.positions.size() / 3);
  const uint32_t RT = static_cast<uint32_t>(a.rigid.triangles.size() / 3);
  const uint32_t C = static_cast<uint32_t>(a.phonemes.class_names.size());
  auto task_pixels = [&tasks, N](size_t view, size_t slot) -> const std::vector<uint8_t>& {
    return tasks[view * (N + 2) + slot].pixels;   // slot: 0..N-1 prototypes, N mask, N+1 reference
  };

  // Strings: class names, inventory symbols and their normalized keys.
  std::string strings;
  std::vector<uint32_t> class_names(C);
  for (uint32_t c = 0; c < C; ++c) {
    class_names[c] = static_cast<uint32_t>(strings.size());
    strings += a.phonemes.class_names[c];
    strings.push_back('\0');
  }
  struct Entry {
    uint32_t offset;
    uint32_t cls;
  };
  // The inventory by symbol, and by symbol without stress marks (case kept, then folded): sorted
  // stably, so that among equal keys the entry first in the inventory comes first.
  std::vector<Entry> inv, stripped, folded;
  for (const auto& e : a.phonemes.inventory) {
    inv.push_back({static_cast<uint32_t>(strings.size()), e.second});
    strings += e.first;
    strings.push_back('\0');
    char key[64];
    for (bool fold : {false, true})
      if (normalize_phoneme_key(e.first.c_str(), key, sizeof key, fold)) {
        (fold ? folded : stripped).push_back({static_cast<uint32_t>(strings.size()), e.second});
        strings += key;
        strings.push_back('\0');
      }
  }
  auto by_symbol = [&strings](const Entry& x, const Entry& y) {
    return std::strcmp(strings.c_str() + x.offset, strings.c_str() + y.offset) < 0;
  };
  std::stable_sort(inv.begin(), inv.end(), by_symbol);
  std::stable_sort(stripped.begin(), stripped.end(), by_symbol);
  std::stable_sort(folded.begin(), folded.end(), by_symbol);

  // Which 3-D triangles each view textures (same vertex set, any rotation of the indices).
  std::vector<uint8_t> in_view[kViewCount];
  for (size_t v = 0; v < kViewCount; ++v) {
    in_view[v].assign(M, 0);
    std::vector<std::array<uint32_t, 3>> keys;
    const auto& vt = a.views[v].triangles;
    for (size_t t = 0; t + 2 < vt.size(); t += 3) {
      std::array<uint32_t, 3> k = {vt[t], vt[t + 1], vt[t + 2]};
      std::sort(k.begin(), k.end());
      keys.push_back(k);
    }
    std::sort(keys.begin(), keys.end());
    for (uint32_t t = 0; t < M; ++t) {
      std::array<uint32_t, 3> k = {a.shape.triangles[3 * t], a.shape.triangles[3 * t + 1],
                                   a.shape.triangles[3 * t + 2]};
      std::sort(k.begin(), k.end());
      in_view[v][t] = std::binary_search(keys.begin(), keys.end(), k) ? 1 : 0;
    }
  }

  // Per view, the rigid triangles it textures: those that face its capture camera (the same test
  // as a frame's, on the capture camera; a turned-away triangle's UVs in that view land on
  // whatever lies in front of it in the reference frame) with all three texture coordinates in
  // [0, 1] (a vertex the view does not see has coordinates outside, extension README).
  std::vector<uint8_t> rigid_in_view[kViewCount];
  for (size_t v = 0; v < kViewCount; ++v) {
    const std::vector<float>& uv = v == 0 ? a.rigid.uv0 : a.rigid.uv1;
    const auto inside = [&uv](uint32_t i) {
      const float x = uv[2 * size_t{i}], y = uv[2 * size_t{i} + 1];
      return x >= 0.0f && x <= 1.0f && y >= 0.0f && y <= 1.0f;
    };
    const Camera cam = to_camera(a.cameras[v]);
    rigid_in_view[v].assign(RT, 0);
    const auto to_cam = [&](uint32_t i, double out[3]) {
      const float* x = a.rigid.positions.data() + 3 * size_t{i};
      for (int r = 0; r < 3; ++r)
        out[r] = cam.R[3 * r] * x[0] + cam.R[3 * r + 1] * x[1] + cam.R[3 * r + 2] * x[2] + cam.t[static_cast<size_t>(r)];
    };
    for (uint32_t t = 0; t < RT; ++t) {
      double p0[3], p1[3], p2[3];
      to_cam(a.rigid.triangles[3 * size_t{t}], p0);
      to_cam(a.rigid.triangles[3 * size_t{t} + 1], p1);
      to_cam(a.rigid.triangles[3 * size_t{t} + 2], p2);
      const uint32_t* tri = a.rigid.triangles.data() + 3 * size_t{t};
      const bool textured = inside(tri[0]) && inside(tri[1]) && inside(tri[2]);
      rigid_in_view[v][t] = textured && faces_camera(p0, p1, p2) ? 1 : 0;
    }
  }

  // Per view, the rigid triangles' weights: with background frames (the reference frame with the
  // set wherever the head is drawn, format 1.2), the share of each triangle's texels that show the
  // subject (differ from the background frame), so that a head-shell triangle one view shows
  // against the set is painted between the views by the view that shows the subject there, and
  // the set does not show through the head; by rho times weight, so both capture views stay as
  // they were and nothing jumps as the head turns.
  std::vector<uint8_t> rigid_weight[kViewCount];
  for (size_t v = 0; v < kViewCount; ++v) {
    rigid_weight[v].assign(RT, 255);
    if (background_task[0] < 0 || background_task[1] < 0) continue;
    const std::vector<float>& uv = v == 0 ? a.rigid.uv0 : a.rigid.uv1;
    const int W = static_cast<int>(a.cameras[v].image_width_px), H = static_cast<int>(a.cameras[v].image_height_px);
    const uint8_t* ref = task_pixels(v, N + 1).data();
    const uint8_t* bg = tasks[static_cast<size_t>(background_task[v])].pixels.data();
    for (uint32_t t = 0; t < RT; ++t) {
      if (!rigid_in_view[v][t]) continue;
      const uint32_t* tri = a.rigid.triangles.data() + 3 * size_t{t};
      float c[3][2];
      for (int k = 0; k < 3; ++k) {
        c[k][0] = uv[2 * size_t{tri[k]}] * static_cast<float>(W);
        c[k][1] = uv[2 * size_t{tri[k]} + 1] * static_cast<float>(H);
      }
      size_t texels = 0, shown = 0;
      scan_triangle(c[0], c[1], c[2], W, H, [&](int y, int xa, int xb) {
        for (int x = xa; x <= xb; ++x) {
          const size_t i = (static_cast<size_t>(y) * static_cast<size_t>(W) + static_cast<size_t>(x)) * 3;
          int diff = 0;
          for (int ch = 0; ch < 3; ++ch) diff = std::max(diff, std::abs(int{ref[i + ch]} - int{bg[i + ch]}));
          ++texels;
          shown += diff > kSubjectLevels ? 1 : 0;
        }
      });
      if (!texels) continue;   // no texel to tell by: full weight
      const float share = static_cast<float>(shown) / static_cast<float>(texels);
      rigid_weight[v][t] = static_cast<uint8_t>(std::lround(255.0f * std::min(1.0f, share / kSubjectFullShare)));
    }
  }

  // The canvases: for each view b, the rigid triangles both views texture get the other view's
  // texels warped into view b's reference frame, each through its affine map between its texture
  // coordinates in the two views (the other reference sampled bilinearly at the centre of each
  // texel of view b the triangle covers, then at the texels round it that its samples can touch).
  // A frame whose dominant view is b blends view b's reference with this image by rho over the
  // texels its front-facing triangles touch, and samples that once per pixel where it sampled both
  // views: only the lesser view's share is resampled twice. Triangles that overlap another in
  // view b (a fold of the mesh there: one texel, two places in the other view) stay off it, and so
  // do those the other view has many more texels of.
  RigidCanvas canvases[kViewCount];
  const auto build_canvas = [&](size_t b) {
    RigidCanvas& cv = canvases[b];
    const size_t o = 1 - b;
    const int Wb = static_cast<int>(a.cameras[b].image_width_px), Hb = static_cast<int>(a.cameras[b].image_height_px);
    const int Wo = static_cast<int>(a.cameras[o].image_width_px), Ho = static_cast<int>(a.cameras[o].image_height_px);
    const std::vector<float>& uvb = b == 0 ? a.rigid.uv0 : a.rigid.uv1;
    const std::vector<float>& uvo = b == 0 ? a.rigid.uv1 : a.rigid.uv0;
    cv.on.assign(RT, 0);
    cv.span_start.assign(RT + 1, 0);
    cv.span_row0.assign(RT, 0);
    std::vector<std::array<float, 6>> to_other(RT), corners(RT);
    uint32_t candidates = 0;
    for (uint32_t t = 0; t < RT; ++t) {
      if (!rigid_in_view[0][t] || !rigid_in_view[1][t]) continue;
      // The canvas mixes by rho alone: triangles whose views weigh unlike stay off it.
      if (rigid_weight[0][t] != rigid_weight[1][t]) continue;
      const uint32_t* tri = a.rigid.triangles.data() + 3 * size_t{t};
      float pb[3][2], po[3][2];
      for (int k = 0; k < 3; ++k) {
        pb[k][0] = uvb[2 * size_t{tri[k]}] * static_cast<float>(Wb);
        pb[k][1] = uvb[2 * size_t{tri[k]} + 1] * static_cast<float>(Hb);
        po[k][0] = uvo[2 * size_t{tri[k]}] * static_cast<float>(Wo);
        po[k][1] = uvo[2 * size_t{tri[k]} + 1] * static_cast<float>(Ho);
      }
      if (!affine_from(pb[0], pb[1], pb[2], po[0], po[1], po[2], to_other[t].data())) continue;
      const float* m = to_other[t].data();
      if (std::fabs(m[0] * m[4] - m[1] * m[3]) > kCanvasMaxAreaRatio) continue;
      corners[t] = {pb[0][0], pb[0][1], pb[1][0], pb[1][1], pb[2][0], pb[2][1]};
      cv.on[t] = 1;
      ++candidates;
    }
    if (!candidates) return;
    const size_t texels = static_cast<size_t>(Wb) * static_cast<size_t>(Hb);
    const auto scan = [&](uint32_t t, auto&& fn) {
      const float* c = corners[t].data();
      scan_triangle(c, c + 2, c + 4, Wb, Hb, fn);
    };
    {
      std::vector<int32_t> owner(texels, -1);
      for (uint32_t t = 0; t < RT; ++t) {
        if (!cv.on[t]) continue;
        scan(t, [&](int y, int xa, int xb) {
          for (int x = xa; x <= xb; ++x) {
            int32_t& w = owner[static_cast<size_t>(y) * static_cast<size_t>(Wb) + static_cast<size_t>(x)];
            if (w < 0) w = static_cast<int32_t>(t);
            else cv.on[t] = 2, cv.on[static_cast<size_t>(w)] = 2;
          }
        });
      }
    }
    for (uint8_t& c : cv.on) c = c == 1 ? 1 : 0;
    if (std::find(cv.on.begin(), cv.on.end(), 1) == cv.on.end()) return;
    cv.other.assign(texels * 3, 0);
    const uint8_t* ref_o = task_pixels(o, N + 1).data();
    std::vector<uint8_t> written(texels, 0);
    const auto fill = [&](uint32_t t, int x, int y) {
      const size_t i = static_cast<size_t>(y) * static_cast<size_t>(Wb) + static_cast<size_t>(x);
      if (written[i]) return;
      written[i] = 1;
      const float* m = to_other[t].data();
      const float cx = static_cast<float>(x) + 0.5f, cy = static_cast<float>(y) + 0.5f;
      const float u = std::clamp(m[0] * cx + m[1] * cy + m[2] - 0.5f, 0.0f, static_cast<float>(Wo - 1));
      const float v = std::clamp(m[3] * cx + m[4] * cy + m[5] - 0.5f, 0.0f, static_cast<float>(Ho - 1));
      const int x0 = std::min(static_cast<int>(u), Wo - 2), y0 = std::min(static_cast<int>(v), Ho - 2);
      const float fx = u - static_cast<float>(x0), fy = v - static_cast<float>(y0);
      const uint8_t* r0 = ref_o + (static_cast<size_t>(y0) * static_cast<size_t>(Wo) + static_cast<size_t>(x0)) * 3;
      const uint8_t* r1 = r0 + static_cast<size_t>(Wo) * 3;
      for (int c = 0; c < 3; ++c) {
        const float top = r0[c] + fx * (static_cast<float>(r0[c + 3]) - r0[c]);
        const float bot = r1[c] + fx * (static_cast<float>(r1[c + 3]) - r1[c]);
        cv.other[3 * i + static_cast<size_t>(c)] = static_cast<uint8_t>(std::lround(top + fy * (bot - top)));
      }
    };
    // Each texel from the triangle that covers it, then the texels round the triangles.
    for (uint32_t t = 0; t < RT; ++t) {
      if (!cv.on[t]) continue;
      scan(t, [&](int y, int xa, int xb) {
        for (int x = xa; x <= xb; ++x) fill(t, x, y);
      });
    }
    std::vector<int32_t> rows(2 * static_cast<size_t>(Hb));
    for (int j = 0; j < Hb; ++j) rows[2 * static_cast<size_t>(j)] = INT_MAX, rows[2 * static_cast<size_t>(j) + 1] = -1;
    for (uint32_t t = 0; t < RT; ++t) {
      cv.span_start[t + 1] = cv.span_start[t];
      if (!cv.on[t]) continue;
      const float* c = corners[t].data();
      const size_t from = cv.spans.size();
      cv.span_row0[t] = append_triangle_spans(c, c + 2, c + 4, Wb, Hb, rows.data(), &cv.spans);
      for (size_t k = from; k < cv.spans.size(); k += 2)
        for (int x = cv.spans[k]; x <= cv.spans[k + 1]; ++x) fill(t, x, cv.span_row0[t] + static_cast<int>((k - from) / 2));
      cv.span_start[t + 1] = static_cast<uint32_t>(cv.spans.size() / 2);
    }
  };
  {
    // The second canvas on a helper thread where there is one (each writes only its own).
    std::thread helper;
    if (std::thread::hardware_concurrency() > 1) {
      try {
        helper = std::thread(build_canvas, size_t{1});
      } catch (const std::system_error&) {
      }
    }
    build_canvas(0);
    if (helper.joinable()) helper.join();
    else build_canvas(1);
  }

  // Per view and 3-D triangle, the layout texel spans its samples can touch, so that a frame
  // merges them instead of finding them again.
  std::vector<uint32_t> span_start[kViewCount];
  std::vector<int32_t> span_row0[kViewCount], spans[kViewCount];
  for (size_t v = 0; v < kViewCount; ++v) {
    const int W = static_cast<int>(a.views[v].width_px), H = static_cast<int>(a.views[v].height_px);
    std::vector<int32_t> rows(2 * static_cast<size_t>(H));
    for (int j = 0; j < H; ++j) rows[2 * static_cast<size_t>(j)] = INT_MAX, rows[2 * static_cast<size_t>(j) + 1] = -1;
    span_start[v].assign(M + 1, 0);
    span_row0[v].assign(M, 0);
    const float* lv = a.views[v].vertices_px.data();
    for (uint32_t t = 0; t < M; ++t) {
      const uint32_t* tri = a.shape.triangles.data() + 3 * size_t{t};
      span_row0[v][t] = append_triangle_spans(lv + 2 * size_t{tri[0]}, lv + 2 * size_t{tri[1]},
                                              lv + 2 * size_t{tri[2]}, W, H, rows.data(), &spans[v]);
      span_start[v][t + 1] = static_cast<uint32_t>(spans[v].size() / 2);
    }
  }
  // Per view and 3-D triangle: is the mask 255 on every texel its samples read (its pixels then
  // replace what lies beneath, and the mask need not be sampled)?
  std::vector<uint8_t> opaque[kViewCount];
  for (size_t v = 0; v < kViewCount; ++v) {
    const int W = static_cast<int>(a.views[v].width_px), H = static_cast<int>(a.views[v].height_px);
    const float* lv = a.views[v].vertices_px.data();
    opaque[v].assign(M, 0);
    for (uint32_t t = 0; t < M; ++t) {
      const uint32_t* tri = a.shape.triangles.data() + 3 * size_t{t};
      opaque[v][t] = footprint_opaque(lv + 2 * size_t{tri[0]}, lv + 2 * size_t{tri[1]}, lv + 2 * size_t{tri[2]}, W, H,
                                      task_pixels(v, N).data()) ? 1 : 0;
    }
  }

  std::vector<float> scaled(size_t{K} * 3 * L);
  for (uint32_t k = 0; k < K; ++k) {
    const float sd = std::sqrt(a.shape.eigenvalues[k]);
    for (size_t j = 0; j < 3 * size_t{L}; ++j) scaled[k * 3 * size_t{L} + j] = a.shape.modes[k * 3 * size_t{L} + j] * sd;
  }

  // Class shape precisions (inverse covariances) for the joint shape solve.
  std::vector<float> precisions;
  if (!a.phonemes.shape_covariances.empty()) {
    const size_t C = a.phonemes.class_names.size();
    precisions.resize(C * K * K);
    Eigen::MatrixXd S(K, K);
    for (size_t c = 0; c < C; ++c) {
      for (uint32_t i = 0; i < K; ++i)
        for (uint32_t j = 0; j < K; ++j) S(i, j) = a.phonemes.shape_covariances[(c * K + i) * K + j];
      const Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (S + S.transpose()));
      if (llt.info() != Eigen::Success)
        return invalid("phoneme shape covariance of class " + std::to_string(c) + " is not positive definite");
      const Eigen::MatrixXd P = llt.solve(Eigen::MatrixXd::Identity(K, K));
      for (uint32_t i = 0; i < K; ++i)
        for (uint32_t j = 0; j < K; ++j) precisions[(c * K + i) * K + j] = static_cast<float>(P(i, j));
    }
  }

  // The texture by shape's k-d tree, built once here.
  std::vector<uint32_t> st_order;
  std::vector<RowTreeNode> st_nodes;
  if (!a.phonemes.shape_texture_table.empty()) {
    const size_t D = size_t{K} + N;
    build_row_tree(a.phonemes.shape_texture_table.data(), a.phonemes.shape_texture_table.size() / D, K, D,
                   a.phonemes.shape_texture_scale.data(), &st_order, &st_nodes);
  }

  // Two passes: measure, allocate once, place.
  auto pack = [&](std::byte* base, Data* d) -> size_t {
    BlockPacker p(base);
    p.place<Data>(1);
    const float* mean = p.copy(a.shape.mean.data(), a.shape.mean.size());
    const float* modes = p.copy(scaled.data(), scaled.size());
    const float* eig = p.copy(a.shape.eigenvalues.data(), K);
    const uint32_t* tris = p.copy(a.shape.triangles.data(), a.shape.triangles.size());
    const float* rpos = p.copy(a.rigid.positions.data(), a.rigid.positions.size());
    const uint32_t* rtri = p.copy(a.rigid.triangles.data(), a.rigid.triangles.size());
    const float* ruv0 = p.copy(a.rigid.uv0.data(), a.rigid.uv0.size());
    const float* ruv1 = p.copy(a.rigid.uv1.data(), a.rigid.uv1.size());
    const uint8_t* rin0 = p.copy(rigid_in_view[0].data(), RT);
    const uint8_t* rin1 = p.copy(rigid_in_view[1].data(), RT);
    const uint8_t* rw0 = p.copy(rigid_weight[0].data(), RT);
    const uint8_t* rw1 = p.copy(rigid_weight[1].data(), RT);
    RigidCanvasData canvas_data[kViewCount];
    for (size_t b = 0; b < kViewCount; ++b) {
      const RigidCanvas& cv = canvases[b];
      if (cv.other.empty()) continue;
      RigidCanvasData& cd = canvas_data[b];
      cd.on = p.copy(cv.on.data(), RT);
      cd.other = p.copy(cv.other.data(), cv.other.size());
      p.place<uint8_t>(8);   // the samplers read 8 bytes at a texel pair
      cd.span_start = p.copy(cv.span_start.data(), cv.span_start.size());
      cd.span_row0 = p.copy(cv.span_row0.data(), cv.span_row0.size());
      cd.spans = p.copy(cv.spans.data(), cv.spans.size());
    }
    const float* coeffs = p.copy(a.prototype_shape_coefficients.data(), a.prototype_shape_coefficients.size());
    const float* means = p.copy(a.phonemes.means.data(), a.phonemes.means.size());
    const float* vars = p.copy(a.phonemes.variances.data(), a.phonemes.variances.size());
    float* smooth_w = p.place<float>(size_t{K} + N);
    const float* shape_prec = precisions.empty() ? nullptr : p.copy(precisions.data(), precisions.size());
    const auto& ph = a.phonemes;
    const bool dominance = !ph.dominance_targets.empty();
    const float* dom_t = dominance ? p.copy(ph.dominance_targets.data(), ph.dominance_targets.size()) : nullptr;
    const float* dom_w = dominance ? p.copy(ph.dominance_weights.data(), ph.dominance_weights.size()) : nullptr;
    const float* dom_g = dominance ? p.copy(ph.dominance_timing.data(), ph.dominance_timing.size()) : nullptr;
    const bool by_shape = !ph.shape_texture_table.empty();
    const float* st_table = by_shape ? p.copy(ph.shape_texture_table.data(), ph.shape_texture_table.size()) : nullptr;
    const float* st_scale = by_shape ? p.copy(ph.shape_texture_scale.data(), ph.shape_texture_scale.size()) : nullptr;
    const uint32_t* st_ord = by_shape ? p.copy(st_order.data(), st_order.size()) : nullptr;
    const RowTreeNode* st_tree = by_shape ? p.copy(st_nodes.data(), st_nodes.size()) : nullptr;
    const char* str = p.copy(strings.data(), strings.size());
    const uint32_t* cn = p.copy(class_names.data(), C);
    uint32_t* inv_sym = p.place<uint32_t>(inv.size());
    uint32_t* inv_cls = p.place<uint32_t>(inv.size());
    uint32_t* strip_sym = p.place<uint32_t>(stripped.size());
    uint32_t* strip_cls = p.place<uint32_t>(stripped.size());
    uint32_t* fold_sym = p.place<uint32_t>(folded.size());
    uint32_t* fold_cls = p.place<uint32_t>(folded.size());
    ViewData views[kViewCount];
    for (size_t v = 0; v < kViewCount; ++v) {
      const auto& vl = a.views[v];
      ViewData& vd = views[v];
      vd.camera = to_camera(a.cameras[v]);
      vd.layout.width_px = vl.width_px;
      vd.layout.height_px = vl.height_px;
      vd.layout.origin_px = vl.origin_px;
      vd.layout.scale = vl.scale;
      vd.layout.triangle_count = static_cast<uint32_t>(vl.triangles.size() / 3);
      vd.capture_yaw_rad = camera_yaw(vd.camera);
      vd.layout_vertices = p.copy(vl.vertices_px.data(), vl.vertices_px.size());
      vd.layout_triangles = p.copy(vl.triangles.data(), vl.triangles.size());
      vd.triangle_in_view = p.copy(in_view[v].data(), M);
      vd.triangle_span_start = p.copy(span_start[v].data(), span_start[v].size());
      vd.triangle_span_row0 = p.copy(span_row0[v].data(), span_row0[v].size());
      vd.triangle_spans = p.copy(spans[v].data(), spans[v].size());
      vd.triangle_opaque = p.copy(opaque[v].data(), M);
      vd.mask = p.copy(task_pixels(v, N).data(), task_pixels(v, N).size());
      vd.prototype_stride = prototype_stride_bytes(vl.width_px, vl.height_px);
      uint8_t* pr = p.place<uint8_t>(vd.prototype_stride * N);
      if (pr)
        for (uint32_t i = 0; i < N; ++i) {
          const size_t image_bytes = size_t{vl.width_px} * vl.height_px * 3;
          std::memcpy(pr + i * vd.prototype_stride, task_pixels(v, i).data(), image_bytes);
          std::memset(pr + i * vd.prototype_stride + image_bytes, 0, vd.prototype_stride - image_bytes);
        }
      vd.prototypes = pr;
      vd.reference = p.copy(task_pixels(v, N + 1).data(), task_pixels(v, N + 1).size());
      p.place<uint8_t>(kSamplerPaddingBytes);
      if (background_task[v] >= 0) {
        const std::vector<uint8_t>& bg = tasks[static_cast<size_t>(background_task[v])].pixels;
        vd.background = p.copy(bg.data(), bg.size());
        p.place<uint8_t>(8);   // the background fill reads 4 bytes at a pixel
      }
      vd.reference_width_px = a.cameras[v].image_width_px;
      vd.reference_height_px = a.cameras[v].image_height_px;
    }
    if (d) {
      for (size_t i = 0; i < inv.size(); ++i) inv_sym[i] = inv[i].offset, inv_cls[i] = inv[i].cls;
      for (size_t i = 0; i < stripped.size(); ++i) strip_sym[i] = stripped[i].offset, strip_cls[i] = stripped[i].cls;
      for (size_t i = 0; i < folded.size(); ++i) fold_sym[i] = folded[i].offset, fold_cls[i] = folded[i].cls;
      d->mode_count = K;
      d->prototype_count = N;
      d->vertex_count = L;
      d->triangle_count = M;
      d->rigid_vertex_count = R;
      d->rigid_triangle_count = RT;
      d->reference_prototype = a.reference_prototype;
      d->class_count = C;
      d->silence_class = a.phonemes.silence_class;
      d->smoothness_order = a.phonemes.smoothness_order;
      d->inventory_count = static_cast<uint32_t>(inv.size());
      d->frame_rate_hz = a.frame_rate_hz;
      d->smoothness = a.phonemes.smoothness;
      d->mean = mean;
      d->scaled_modes = modes;
      d->eigenvalues = eig;
      d->triangles = tris;
      d->rigid_positions = rpos;
      d->rigid_triangles = rtri;
      d->rigid_uv[0] = ruv0;
      d->rigid_uv[1] = ruv1;
      d->rigid_in_view[0] = rin0;
      d->rigid_in_view[1] = rin1;
      d->rigid_view_weight[0] = rw0;
      d->rigid_view_weight[1] = rw1;
      for (size_t b = 0; b < kViewCount; ++b) d->rigid_canvas[b] = canvas_data[b];
      d->prototype_coefficients = coeffs;
      d->class_means = means;
      d->class_variances = vars;
      for (size_t j = 0; j < size_t{K} + N; ++j)
        smooth_w[j] = a.phonemes.smoothness_weights.empty() ? 1.0f : a.phonemes.smoothness_weights[j];
      d->smoothness_weights = smooth_w;
      d->shape_precisions = shape_prec;
      d->dominance_targets = dom_t;
      d->dominance_weights = dom_w;
      d->dominance_timing = dom_g;
      d->shape_texture_table = st_table;
      d->shape_texture_scale = st_scale;
      d->shape_texture_order = st_ord;
      d->shape_texture_nodes = st_tree;
      d->shape_texture_rows = by_shape ? static_cast<uint32_t>(ph.shape_texture_table.size() / (size_t{K} + N)) : 0;
      d->shape_texture_neighbours = by_shape ? ph.shape_texture_neighbours : 0;
      d->shape_texture_blend = by_shape ? ph.shape_texture_blend : 1.0f;
      d->strings = str;
      d->class_name_offsets = cn;
      d->inventory_symbol = inv_sym;
      d->inventory_class = inv_cls;
      d->stripped_symbol = strip_sym;
      d->stripped_class = strip_cls;
      d->stripped_count = static_cast<uint32_t>(stripped.size());
      d->folded_symbol = fold_sym;
      d->folded_class = fold_cls;
      d->folded_count = static_cast<uint32_t>(folded.size());
      for (size_t v = 0; v < kViewCount; ++v) d->views[v] = views[v];
      double n[3], off = 0;
      if (mirror_plane_of(a, n, &off)) {
        // View 1's camera centre -R^T t: which side of the plane the captured half-profile is.
        const Camera& c1 = views[1].camera;
        double side = -off;
        for (int k = 0; k < 3; ++k) side -= n[k] * (c1.R[k] * c1.t[0] + c1.R[3 + k] * c1.t[1] + c1.R[6 + k] * c1.t[2]);
        if (std::fabs(side) > kMirrorMinCameraOffsetM) {
          d->mirror_available = true;
          for (int k = 0; k < 3; ++k) d->mirror_normal[k] = n[k];
          d->mirror_offset = off;
          d->mirror_view1_side = side > 0 ? 1.0 : -1.0;
        }
      }
    }
    return p.size();
  };
  const size_t bytes = pack(nullptr, nullptr);
  void* mem = ::operator new(bytes, std::align_val_t(kBlockAlignment), std::nothrow);
  if (!mem) return Error::make(Status::kInternal, "out of memory");
  auto* base = static_cast<std::byte*>(mem);
  Data* d = new (base) Data();
  pack(base, d);
  d->block_bytes = bytes;
  d->workspace_bytes = workspace_layout(*d).total;
  out->data_ = d;
  return {};
}

Error Avatar::load_bytes(const uint8_t* data, size_t size, Avatar* out) {
  if (!out) return Error::make(Status::kInvalidArgument, "out is null");
  *out = Avatar();
  if (!data && size) return Error::make(Status::kInvalidArgument, "data is null");
  format::Asset asset;
  format::Error e = format::read_glb(data, size, &asset);
  if (!e.ok()) {
    const Status s = e.code == format::ErrorCode::kIoError ? Status::kIoError : Status::kParseError;
    return Error::make(s, e.to_string());
  }
  return create(asset, out);
}

Error Avatar::load_file(const std::string& path, Avatar* out) {
  if (!out) return Error::make(Status::kInvalidArgument, "out is null");
  *out = Avatar();
  // The format's file reader refuses what is not a regular file (a directory, a device such as
  // /dev/zero that never ends) and files over the container's 1 GiB limit before it reads a byte.
  format::Asset asset;
  const format::Error fe = format::read_glb_file(path, &asset);
  if (!fe.ok()) {
    const Status s = fe.code == format::ErrorCode::kIoError ? Status::kIoError : Status::kParseError;
    if (s == Status::kIoError) return Error::make(s, path + ": " + fe.message);
    // The reader names the path as the error's place for the file's own problems; say it once.
    format::Error shown = fe;
    if (shown.pointer == path) shown.pointer.clear();
    return Error::make(s, path + ": " + shown.to_string());
  }
  Error e = create(asset, out);
  if (!e.ok()) e.message = path + ": " + e.message;
  return e;
}

#define FACET_Q(expr, fallback) (data_ ? (expr) : (fallback))
uint32_t Avatar::shape_mode_count() const { return FACET_Q(data_->mode_count, 0u); }
uint32_t Avatar::prototype_count() const { return FACET_Q(data_->prototype_count, 0u); }
uint32_t Avatar::parameter_count() const { return FACET_Q(data_->mode_count + data_->prototype_count, 0u); }
uint32_t Avatar::vertex_count() const { return FACET_Q(data_->vertex_count, 0u); }
uint32_t Avatar::triangle_count() const { return FACET_Q(data_->triangle_count, 0u); }
uint32_t Avatar::rigid_vertex_count() const { return FACET_Q(data_->rigid_vertex_count, 0u); }
uint32_t Avatar::rigid_triangle_count() const { return FACET_Q(data_->rigid_triangle_count, 0u); }
uint32_t Avatar::reference_prototype() const { return FACET_Q(data_->reference_prototype, 0u); }
uint32_t Avatar::phoneme_class_count() const { return FACET_Q(data_->class_count, 0u); }
uint32_t Avatar::silence_class() const { return FACET_Q(data_->silence_class, 0u); }
float Avatar::frame_rate_hz() const { return FACET_Q(data_->frame_rate_hz, 0.0f); }
float Avatar::smoothness() const { return FACET_Q(data_->smoothness, 0.0f); }
Span<const float> Avatar::smoothness_weights() const {
  if (!data_) return {};
  return Span<const float>(data_->smoothness_weights, size_t{data_->mode_count} + data_->prototype_count);
}
uint32_t Avatar::smoothness_order() const { return FACET_Q(data_->smoothness_order, 0u); }
size_t Avatar::workspace_bytes() const { return FACET_Q(data_->workspace_bytes, size_t{0}); }
size_t Avatar::memory_bytes() const { return FACET_Q(data_->block_bytes, size_t{0}); }

Span<const float> Avatar::mean_shape() const {
  return FACET_Q(Span<const float>(data_->mean, 3 * size_t{data_->vertex_count}), Span<const float>());
}
Span<const float> Avatar::scaled_modes() const {
  return FACET_Q(Span<const float>(data_->scaled_modes, size_t{data_->mode_count} * 3 * data_->vertex_count),
                 Span<const float>());
}
Span<const float> Avatar::eigenvalues() const {
  return FACET_Q(Span<const float>(data_->eigenvalues, data_->mode_count), Span<const float>());
}
Span<const uint32_t> Avatar::triangles() const {
  return FACET_Q(Span<const uint32_t>(data_->triangles, 3 * size_t{data_->triangle_count}), Span<const uint32_t>());
}
Span<const float> Avatar::rigid_positions() const {
  return FACET_Q(Span<const float>(data_->rigid_positions, 3 * size_t{data_->rigid_vertex_count}),
                 Span<const float>());
}
Span<const uint32_t> Avatar::rigid_triangles() const {
  return FACET_Q(Span<const uint32_t>(data_->rigid_triangles, 3 * size_t{data_->rigid_triangle_count}),
                 Span<const uint32_t>());
}
Span<const uint8_t> Avatar::rigid_triangle_in_view(uint32_t view) const {
  if (!data_ || view >= kViewCount || !data_->rigid_in_view[view]) return {};
  return Span<const uint8_t>(data_->rigid_in_view[view], data_->rigid_triangle_count);
}
Span<const uint8_t> Avatar::rigid_triangle_view_weight(uint32_t view) const {
  if (!data_ || view >= kViewCount || !data_->rigid_view_weight[view]) return {};
  return Span<const uint8_t>(data_->rigid_view_weight[view], data_->rigid_triangle_count);
}
Span<const float> Avatar::prototype_shape_coefficients(uint32_t prototype) const {
  if (!data_ || prototype >= data_->prototype_count) return {};
  return Span<const float>(data_->prototype_coefficients + size_t{prototype} * data_->mode_count, data_->mode_count);
}
Camera Avatar::capture_camera(uint32_t view) const {
  if (!data_ || view >= kViewCount) return {};
  return data_->views[view].camera;
}
LayoutInfo Avatar::layout(uint32_t view) const {
  if (!data_ || view >= kViewCount) return {};
  return data_->views[view].layout;
}
Span<const float> Avatar::layout_vertices(uint32_t view) const {
  if (!data_ || view >= kViewCount) return {};
  return Span<const float>(data_->views[view].layout_vertices, 2 * size_t{data_->vertex_count});
}
Span<const uint32_t> Avatar::layout_triangles(uint32_t view) const {
  if (!data_ || view >= kViewCount) return {};
  return Span<const uint32_t>(data_->views[view].layout_triangles, 3 * size_t{data_->views[view].layout.triangle_count});
}
ImageView Avatar::prototype_image(uint32_t view, uint32_t prototype) const {
  if (!data_ || view >= kViewCount || prototype >= data_->prototype_count) return {};
  const ViewData& v = data_->views[view];
  return {v.prototypes + prototype * v.prototype_stride, v.layout.width_px, v.layout.height_px, 3};
}
ImageView Avatar::mask_image(uint32_t view) const {
  if (!data_ || view >= kViewCount) return {};
  const ViewData& v = data_->views[view];
  return {v.mask, v.layout.width_px, v.layout.height_px, 1};
}
ImageView Avatar::reference_frame(uint32_t view) const {
  if (!data_ || view >= kViewCount) return {};
  const ViewData& v = data_->views[view];
  return {v.reference, v.reference_width_px, v.reference_height_px, 3};
}
ImageView Avatar::background_frame(uint32_t view) const {
  if (!data_ || view >= kViewCount) return {};
  const ViewData& v = data_->views[view];
  return {v.background ? v.background : v.reference, v.reference_width_px, v.reference_height_px, 3};
}
bool Avatar::mirror_plane(double normal[3], double* offset) const {
  if (!data_ || !data_->mirror_available) return false;
  if (normal)
    for (int k = 0; k < 3; ++k) normal[k] = data_->mirror_normal[k];
  if (offset) *offset = data_->mirror_offset;
  return true;
}

bool Avatar::has_background_frames() const { return data_ && data_->views[0].background && data_->views[1].background; }

int32_t Avatar::phoneme_class(const char* symbol) const {
  if (!data_ || !symbol) return -1;
  const Data& d = *data_;
  // The first of the equal keys (lower bound): the entry first in the inventory.
  auto find = [&](const uint32_t* syms, const uint32_t* cls, uint32_t n, const char* key) -> int32_t {
    uint32_t lo = 0, hi = n;
    while (lo < hi) {
      const uint32_t mid = lo + (hi - lo) / 2;
      if (std::strcmp(d.strings + syms[mid], key) < 0) lo = mid + 1;
      else hi = mid;
    }
    return lo < n && std::strcmp(d.strings + syms[lo], key) == 0 ? static_cast<int32_t>(cls[lo]) : -1;
  };
  int32_t c = find(d.inventory_symbol, d.inventory_class, d.inventory_count, symbol);
  if (c >= 0) return c;
  char key[64];
  if (!normalize_phoneme_key(symbol, key, sizeof key, false)) return -1;
  c = find(d.stripped_symbol, d.stripped_class, d.stripped_count, key);
  if (c >= 0) return c;
  normalize_phoneme_key(symbol, key, sizeof key, true);
  return find(d.folded_symbol, d.folded_class, d.folded_count, key);
}
const char* Avatar::phoneme_class_name(uint32_t cls) const {
  if (!data_ || cls >= data_->class_count) return "";
  return data_->strings + data_->class_name_offsets[cls];
}
Span<const float> Avatar::class_mean(uint32_t cls) const {
  if (!data_ || cls >= data_->class_count) return {};
  const size_t D = data_->mode_count + data_->prototype_count;
  return Span<const float>(data_->class_means + cls * D, D);
}
Span<const float> Avatar::class_variance(uint32_t cls) const {
  if (!data_ || cls >= data_->class_count) return {};
  const size_t D = data_->mode_count + data_->prototype_count;
  return Span<const float>(data_->class_variances + cls * D, D);
}
bool Avatar::has_dominance_model() const { return data_ && data_->dominance_targets; }
bool Avatar::has_shape_texture() const { return data_ && data_->shape_texture_table; }
Span<const float> Avatar::dominance_target(uint32_t cls) const {
  if (!has_dominance_model() || cls >= data_->class_count) return {};
  const size_t D = data_->mode_count + data_->prototype_count;
  return Span<const float>(data_->dominance_targets + cls * D, D);
}
Span<const float> Avatar::dominance_weight(uint32_t cls) const {
  if (!has_dominance_model() || cls >= data_->class_count) return {};
  const size_t D = data_->mode_count + data_->prototype_count;
  return Span<const float>(data_->dominance_weights + cls * D, D);
}
Span<const float> Avatar::dominance_timing(uint32_t cls) const {
  if (!has_dominance_model() || cls >= data_->class_count) return {};
  return Span<const float>(data_->dominance_timing + cls * 3, 3);
}
#undef FACET_Q

}  // namespace facet
