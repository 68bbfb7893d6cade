// Reference layout -> image renderer of the stage analysis (docs/quality.md, "Where the quality goes").
#include "facet/eval/layout_render.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace facet::eval {
namespace {

// Bilinear sample at asset-convention coordinates (u, v) (pixel centres at i + 0.5).
template <int C>
void sample(const cv::Mat& img, double u, double v, double* out) {
  const double x = u - 0.5, y = v - 0.5;
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  for (int c = 0; c < C; ++c) out[c] = 0;
  for (int dy = 0; dy < 2; ++dy)
    for (int dx = 0; dx < 2; ++dx) {
      const int xx = std::clamp(x0 + dx, 0, img.cols - 1), yy = std::clamp(y0 + dy, 0, img.rows - 1);
      const double w = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy);
      const uint8_t* p = img.ptr<uint8_t>(yy) + static_cast<size_t>(xx) * C;
      for (int c = 0; c < C; ++c) out[c] += w * p[c];
    }
}

}  // namespace

void render_layout(const cv::Mat& layout_rgb, const cv::Mat& layout_mask, const float* lay,
                   const std::vector<std::array<uint32_t, 3>>& tris, const float* tgt, const float* depth,
                   double weight, cv::Mat* canvas, cv::Mat* coverage) {
  std::vector<size_t> order(tris.size());
  std::iota(order.begin(), order.end(), size_t{0});
  auto mean_depth = [&](size_t t) { return depth[tris[t][0]] + depth[tris[t][1]] + depth[tris[t][2]]; };
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return mean_depth(a) > mean_depth(b); });
  for (size_t t : order) {
    const auto& tr = tris[t];
    const cv::Point2d a(tgt[2 * tr[0]], tgt[2 * tr[0] + 1]), b(tgt[2 * tr[1]], tgt[2 * tr[1] + 1]),
        c(tgt[2 * tr[2]], tgt[2 * tr[2] + 1]);
    const double d = (b - a).cross(c - a);
    if (std::abs(d) < 1e-9) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x, b.x, c.x}))));
    const int x1 = std::min(canvas->cols - 1, static_cast<int>(std::ceil(std::max({a.x, b.x, c.x}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y, b.y, c.y}))));
    const int y1 = std::min(canvas->rows - 1, static_cast<int>(std::ceil(std::max({a.y, b.y, c.y}))));
    for (int y = y0; y <= y1; ++y) {
      cv::Vec3b* row = canvas->ptr<cv::Vec3b>(y);
      for (int x = x0; x <= x1; ++x) {
        const cv::Point2d p(x + 0.5, y + 0.5);
        const double wa = (b - p).cross(c - p) / d, wb = (c - p).cross(a - p) / d, wc = 1 - wa - wb;
        if (wa < 0 || wb < 0 || wc < 0) continue;
        if (coverage) coverage->at<uint8_t>(y, x) = 255;
        const double u = wa * lay[2 * tr[0]] + wb * lay[2 * tr[1]] + wc * lay[2 * tr[2]];
        const double v = wa * lay[2 * tr[0] + 1] + wb * lay[2 * tr[1] + 1] + wc * lay[2 * tr[2] + 1];
        double col[3], m;
        sample<3>(layout_rgb, u, v, col);
        sample<1>(layout_mask, u, v, &m);
        const double alpha = std::clamp(weight * m / 255.0, 0.0, 1.0);
        for (int k = 0; k < 3; ++k)
          row[x][k] = static_cast<uint8_t>(std::clamp(std::lround((1 - alpha) * row[x][k] + alpha * col[k]), 0L, 255L));
      }
    }
  }
}

cv::Mat blend_layouts(const std::vector<cv::Mat>& prototypes, const float* weights) {
  if (prototypes.empty()) return {};
  cv::Mat acc = cv::Mat::zeros(prototypes[0].size(), CV_32FC3);
  for (size_t i = 0; i < prototypes.size(); ++i) {
    if (weights[i] == 0.0f) continue;
    cv::Mat f;
    prototypes[i].convertTo(f, CV_32FC3);
    acc += weights[i] * f;
  }
  cv::Mat out;
  acc.convertTo(out, CV_8UC3);
  return out;
}

}  // namespace facet::eval
