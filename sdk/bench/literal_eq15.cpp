// Literal eq. 15-17 (see literal_eq15.h).
#include "literal_eq15.h"

#include <algorithm>
#include <cmath>

namespace facet_bench {
namespace {

float bilinear(const uint8_t* img, int w, int h, int channels, int c, float u, float v) {
  const float x = std::clamp(u - 0.5f, 0.0f, static_cast<float>(w - 1) - 1e-3f);
  const float y = std::clamp(v - 0.5f, 0.0f, static_cast<float>(h - 1) - 1e-3f);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float fx = x - x0, fy = y - y0;
  const uint8_t* p = img + (static_cast<size_t>(y0) * w + x0) * channels + c;
  const float top = p[0] * (1 - fx) + p[channels] * fx;
  const float bot = p[static_cast<size_t>(w) * channels] * (1 - fx) + p[static_cast<size_t>(w) * channels + channels] * fx;
  return top * (1 - fy) + bot * fy;
}

// Phi(S', S): warps a layout-space image (mesh `src`) onto the target mesh `dst` (pixels),
// triangle by triangle (far to near), barycentric per pixel of the triangle's bounding box.
void warp(const uint8_t* src, int sw, int sh, int channels, const float* src_vertices, const float* dst_vertices,
          const uint32_t* triangles, const uint32_t* order, size_t count, int W, int H, uint8_t* out) {
  for (size_t k = 0; k < count; ++k) {
    const uint32_t* t = triangles + 3 * order[k];
    const float* a = dst_vertices + 2 * t[0];
    const float* b = dst_vertices + 2 * t[1];
    const float* c = dst_vertices + 2 * t[2];
    const float area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    if (std::fabs(area) < 1e-8f) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a[0], b[0], c[0]}))));
    const int x1 = std::min(W - 1, static_cast<int>(std::ceil(std::max({a[0], b[0], c[0]}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a[1], b[1], c[1]}))));
    const int y1 = std::min(H - 1, static_cast<int>(std::ceil(std::max({a[1], b[1], c[1]}))));
    const float* sa = src_vertices + 2 * t[0];
    const float* sb = src_vertices + 2 * t[1];
    const float* sc = src_vertices + 2 * t[2];
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const float px = x + 0.5f, py = y + 0.5f;
        const float w0 = ((b[0] - px) * (c[1] - py) - (b[1] - py) * (c[0] - px)) / area;
        const float w1 = ((c[0] - px) * (a[1] - py) - (c[1] - py) * (a[0] - px)) / area;
        const float w2 = 1.0f - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const float u = w0 * sa[0] + w1 * sb[0] + w2 * sc[0];
        const float v = w0 * sa[1] + w1 * sb[1] + w2 * sc[1];
        uint8_t* o = out + (static_cast<size_t>(y) * W + x) * channels;
        for (int ch = 0; ch < channels; ++ch)
          o[ch] = static_cast<uint8_t>(bilinear(src, sw, sh, channels, ch, u, v) + 0.5f);
      }
    }
  }
}

}  // namespace

LiteralEq15::LiteralEq15(const facet::Avatar& avatar, const facet::Camera& camera)
    : avatar_(avatar), camera_(camera), workspace_(avatar) {
  screen_.resize(2 * avatar.vertex_count());
  camera_vertices_.resize(3 * avatar.vertex_count());
  visible_.resize(avatar.triangle_count());
  weights_.resize(avatar.prototype_count());
  const size_t pixels = size_t{camera.width_px} * camera.height_px;
  for (auto& v : warped_) v.assign(avatar.prototype_count(), std::vector<uint8_t>(pixels * 3, 0));
  warped_mask_.assign(2, std::vector<uint8_t>(pixels, 0));
  order_.resize(avatar.triangle_count());
}

void LiteralEq15::run(const float* shape, const float* texture, const facet::Pose& pose, uint8_t* rgb) {
  facet::EvaluateJob ev;
  ev.avatar = &avatar_;
  ev.shape = facet::Span<const float>(shape, avatar_.shape_mode_count());
  ev.texture = facet::Span<const float>(texture, avatar_.prototype_count());
  ev.pose = pose;
  ev.camera = camera_;
  ev.workspace = workspace_.bytes();
  ev.screen_vertices = screen_;
  ev.camera_vertices = camera_vertices_;
  ev.texture_weights = weights_;
  ev.triangle_visible = visible_;
  facet::ViewBlend blend;
  ev.view_blend = &blend;
  if (ev.Run() != facet::Status::kOk) return;
  // Front-facing triangles far to near (the occlusion handling of eq. 12-13).
  const auto tris = avatar_.triangles();
  size_t count = 0;
  std::vector<float> depth(avatar_.triangle_count());
  for (uint32_t t = 0; t < avatar_.triangle_count(); ++t) {
    const uint32_t* v = tris.data + 3 * t;
    const float* A = &camera_vertices_[3 * v[0]];
    const float* B = &camera_vertices_[3 * v[1]];
    const float* C = &camera_vertices_[3 * v[2]];
    const float e1[3] = {B[0] - A[0], B[1] - A[1], B[2] - A[2]}, e2[3] = {C[0] - A[0], C[1] - A[1], C[2] - A[2]};
    const float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    if (n[0] * A[0] + n[1] * A[1] + n[2] * A[2] >= 0) continue;
    depth[t] = A[2] + B[2] + C[2];
    order_[count++] = t;
  }
  std::sort(order_.begin(), order_.begin() + static_cast<long>(count),
            [&](uint32_t a, uint32_t b) { return depth[a] > depth[b]; });
  const int W = static_cast<int>(camera_.width_px), H = static_cast<int>(camera_.height_px);
  // Eq. 15 / 16: warp every prototype with a non-zero weight, in every view in use.
  for (uint32_t v = 0; v < 2; ++v) {
    if (blend.rho[v] <= 0.0f) continue;
    const facet::LayoutInfo l = avatar_.layout(v);
    const float* lv = avatar_.layout_vertices(v).data;
    for (uint32_t i = 0; i < avatar_.prototype_count(); ++i) {
      if (weights_[i] <= 0.0f) continue;
      warp(avatar_.prototype_image(v, i).pixels, static_cast<int>(l.width_px), static_cast<int>(l.height_px), 3, lv,
           screen_.data(), tris.data, order_.data(), count, W, H, warped_[v][i].data());
    }
    warp(avatar_.mask_image(v).pixels, static_cast<int>(l.width_px), static_cast<int>(l.height_px), 1, lv,
         screen_.data(), tris.data, order_.data(), count, W, H, warped_mask_[v].data());
  }
  // Eq. 17: the weighted sum of the warped images, over the target mesh's bounding box.
  float xmin = 1e30f, xmax = -1e30f, ymin = 1e30f, ymax = -1e30f;
  for (uint32_t i = 0; i < avatar_.vertex_count(); ++i) {
    xmin = std::min(xmin, screen_[2 * i]), xmax = std::max(xmax, screen_[2 * i]);
    ymin = std::min(ymin, screen_[2 * i + 1]), ymax = std::max(ymax, screen_[2 * i + 1]);
  }
  const int x0 = std::max(0, static_cast<int>(xmin)), x1 = std::min(W - 1, static_cast<int>(xmax) + 1);
  const int y0 = std::max(0, static_cast<int>(ymin)), y1 = std::min(H - 1, static_cast<int>(ymax) + 1);
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const size_t p = static_cast<size_t>(y) * W + x;
      float acc[3] = {0, 0, 0}, alpha = 0;
      for (uint32_t v = 0; v < 2; ++v) {
        if (blend.rho[v] <= 0.0f) continue;
        for (uint32_t i = 0; i < avatar_.prototype_count(); ++i) {
          const float w = blend.rho[v] * weights_[i];
          if (w <= 0.0f) continue;
          const uint8_t* s = &warped_[v][i][3 * p];
          acc[0] += w * s[0], acc[1] += w * s[1], acc[2] += w * s[2];
        }
        alpha += blend.rho[v] * warped_mask_[v][p];
      }
      const float a = alpha / 255.0f;
      uint8_t* o = rgb + 3 * p;
      for (int c = 0; c < 3; ++c) o[c] = static_cast<uint8_t>(std::clamp(acc[c] * a + o[c] * (1 - a) + 0.5f, 0.0f, 255.0f));
    }
  }
}

}  // namespace facet_bench
