// Step 5 — shape-normalized prototypes: per-view layout and piecewise-affine warp (paper
// section 4, eq. 15-16, operator Phi; DESIGN.md).
#include "facet/exporter/layout.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace facet::exporter {
namespace {

double cross2(const cv::Point2d& a, const cv::Point2d& b, const cv::Point2d& c) {
  return (b - a).cross(c - a);
}

// Barycentric coordinates of p in triangle (a, b, c).
cv::Vec3d barycentric(const cv::Point2d& p, const cv::Point2d& a, const cv::Point2d& b,
                      const cv::Point2d& c) {
  const double d = cross2(a, b, c);
  if (std::abs(d) < 1e-12) return {-1, -1, -1};
  const double wa = cross2(p, b, c) / d;
  const double wb = cross2(a, p, c) / d;
  return {wa, wb, 1.0 - wa - wb};
}

}  // namespace

std::vector<std::array<uint32_t, 3>> visible_triangles(
    const ModelCamera& cam, const std::vector<cv::Vec3d>& vertices,
    const std::vector<std::array<uint32_t, 3>>& triangles) {
  std::vector<cv::Point2d> px(vertices.size());
  std::vector<double> depth(vertices.size());
  for (size_t i = 0; i < vertices.size(); ++i) {
    px[i] = project(cam, vertices[i]);
    depth[i] = to_camera(cam, vertices[i])[2];
  }
  std::vector<uint8_t> front(triangles.size(), 0);
  for (size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    // CCW on screen (y down) = negative cross product.
    front[t] = cross2(px[tri[0]], px[tri[1]], px[tri[2]]) < -0.5 ? 1 : 0;
  }
  std::vector<std::array<uint32_t, 3>> out;
  for (size_t t = 0; t < triangles.size(); ++t) {
    if (!front[t]) continue;
    const auto& tri = triangles[t];
    const cv::Point2d c = (px[tri[0]] + px[tri[1]] + px[tri[2]]) / 3.0;
    const double zc = (depth[tri[0]] + depth[tri[1]] + depth[tri[2]]) / 3.0;
    bool hidden = false;
    for (size_t o = 0; o < triangles.size() && !hidden; ++o) {
      if (o == t || !front[o]) continue;
      const auto& ot = triangles[o];
      const cv::Vec3d w = barycentric(c, px[ot[0]], px[ot[1]], px[ot[2]]);
      if (w[0] < 1e-6 || w[1] < 1e-6 || w[2] < 1e-6) continue;
      const double zo = w[0] * depth[ot[0]] + w[1] * depth[ot[1]] + w[2] * depth[ot[2]];
      hidden = zo < zc - 1e-4;   // 0.1 mm in front
    }
    if (!hidden) out.push_back(tri);
  }
  return out;
}

LayoutGeometry make_layout(const std::vector<cv::Point2d>& mesh_px,
                           const std::vector<std::array<uint32_t, 3>>& triangles, cv::Size size,
                           double padding, int extrapolate_px, double feather_px) {
  LayoutGeometry L;
  L.size = size;
  L.triangles = triangles;
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const auto& p : mesh_px) {
    x0 = std::min(x0, p.x);
    y0 = std::min(y0, p.y);
    x1 = std::max(x1, p.x);
    y1 = std::max(y1, p.y);
  }
  const double w = (x1 - x0) * (1 + 2 * padding), h = (y1 - y0) * (1 + 2 * padding);
  L.scale = std::max(w / size.width, h / size.height);
  if (!(L.scale > 0)) L.scale = 1.0;
  const cv::Point2d centre((x0 + x1) / 2, (y0 + y1) / 2);
  L.origin_px = centre - L.scale * cv::Point2d(size.width / 2.0, size.height / 2.0);
  for (const auto& p : mesh_px) L.vertices_px.push_back((p - L.origin_px) / L.scale);

  L.triangle_id = cv::Mat(size, CV_32S, cv::Scalar(-1));
  L.barycentric = cv::Mat(size, CV_64FC3, cv::Scalar(0, 0, 0));
  L.coverage = cv::Mat::zeros(size, CV_8U);
  cv::Mat best_inside(size, CV_64F, cv::Scalar(-std::numeric_limits<double>::infinity()));
  const double reach = extrapolate_px;
  for (size_t t = 0; t < triangles.size(); ++t) {
    const cv::Point2d a = L.vertices_px[triangles[t][0]], b = L.vertices_px[triangles[t][1]],
                      c = L.vertices_px[triangles[t][2]];
    const int u0 = std::max(0, static_cast<int>(std::floor(std::min({a.x, b.x, c.x}) - reach)));
    const int u1 = std::min(size.width - 1, static_cast<int>(std::ceil(std::max({a.x, b.x, c.x}) + reach)));
    const int v0 = std::max(0, static_cast<int>(std::floor(std::min({a.y, b.y, c.y}) - reach)));
    const int v1 = std::min(size.height - 1, static_cast<int>(std::ceil(std::max({a.y, b.y, c.y}) + reach)));
    // Edge lengths convert barycentric margins into pixel distances (approximately).
    const double area2 = std::abs(cross2(a, b, c));
    if (area2 < 1e-9) continue;
    const double ha = area2 / std::max(1e-9, cv::norm(c - b));
    const double hb = area2 / std::max(1e-9, cv::norm(a - c));
    const double hc = area2 / std::max(1e-9, cv::norm(b - a));
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u) {
        const cv::Point2d p(u + 0.5, v + 0.5);
        const cv::Vec3d bc = barycentric(p, a, b, c);
        // Signed distance (pixels) inside the triangle: min over edges, negative outside.
        const double inside = std::min({bc[0] * ha, bc[1] * hb, bc[2] * hc});
        if (inside < -reach) continue;
        double& best = best_inside.at<double>(v, u);
        if (inside > best) {
          best = inside;
          L.triangle_id.at<int>(v, u) = static_cast<int>(t);
          L.barycentric.at<cv::Vec3d>(v, u) = bc;
          L.coverage.at<uint8_t>(v, u) = inside >= 0 ? 255 : 0;
        }
      }
  }
  cv::Mat dist;
  cv::distanceTransform(L.coverage, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  L.mask = cv::Mat::zeros(size, CV_8U);
  for (int v = 0; v < size.height; ++v)
    for (int u = 0; u < size.width; ++u) {
      const double r = std::min(1.0, dist.at<float>(v, u) / feather_px);
      L.mask.at<uint8_t>(v, u) = static_cast<uint8_t>(std::lround(255.0 * r));
    }
  return L;
}

namespace {

cv::Mat warp_impl(const LayoutGeometry& L, const cv::Mat& image,
                  const std::vector<cv::Point2d>& src, int step) {
  const cv::Size out_size((L.size.width + step - 1) / step, (L.size.height + step - 1) / step);
  cv::Mat mx(out_size, CV_32F, cv::Scalar(-1e6)), my(out_size, CV_32F, cv::Scalar(-1e6));
  for (int v = 0; v < out_size.height; ++v)
    for (int u = 0; u < out_size.width; ++u) {
      const int t = L.triangle_id.at<int>(v * step, u * step);
      if (t < 0) continue;
      const cv::Vec3d bc = L.barycentric.at<cv::Vec3d>(v * step, u * step);
      const auto& tri = L.triangles[static_cast<size_t>(t)];
      const cv::Point2d p = bc[0] * src[tri[0]] + bc[1] * src[tri[1]] + bc[2] * src[tri[2]];
      mx.at<float>(v, u) = static_cast<float>(p.x - kOpenCvPixelShift);
      my.at<float>(v, u) = static_cast<float>(p.y - kOpenCvPixelShift);
    }
  cv::Mat out;
  cv::remap(image, out, mx, my, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return out;
}

}  // namespace

cv::Mat warp_to_layout(const LayoutGeometry& L, const cv::Mat& image,
                       const std::vector<cv::Point2d>& source_px) {
  return warp_impl(L, image, source_px, 1);
}

cv::Mat warp_to_layout_subsampled(const LayoutGeometry& L, const cv::Mat& image,
                                  const std::vector<cv::Point2d>& source_px, int step) {
  return warp_impl(L, image, source_px, std::max(1, step));
}

void add_two_view_triangle_error(const cv::Mat& image_a, const std::array<cv::Point2d, 3>& a, const cv::Mat& image_b,
                                 const std::array<cv::Point2d, 3>& b, double* squared_error, double* samples) {
  if (std::abs(cross2(a[0], a[1], a[2])) < 1e-9) return;
  const int x_lo = std::max(0, static_cast<int>(std::floor(std::min({a[0].x, a[1].x, a[2].x}))));
  const int x_hi = std::min(image_a.cols - 1, static_cast<int>(std::ceil(std::max({a[0].x, a[1].x, a[2].x}))));
  const int y_lo = std::max(0, static_cast<int>(std::floor(std::min({a[0].y, a[1].y, a[2].y}))));
  const int y_hi = std::min(image_a.rows - 1, static_cast<int>(std::ceil(std::max({a[0].y, a[1].y, a[2].y}))));
  for (int y = y_lo; y <= y_hi; ++y)
    for (int x = x_lo; x <= x_hi; ++x) {
      const cv::Vec3d w = barycentric(cv::Point2d(x + kOpenCvPixelShift, y + kOpenCvPixelShift), a[0], a[1], a[2]);
      if (w[0] < 0 || w[1] < 0 || w[2] < 0) continue;
      // The same point in image_b, in OpenCV's pixel-index convention, bilinearly.
      const cv::Point2d q = w[0] * b[0] + w[1] * b[1] + w[2] * b[2] - cv::Point2d(kOpenCvPixelShift, kOpenCvPixelShift);
      const int x0 = static_cast<int>(std::floor(q.x)), y0 = static_cast<int>(std::floor(q.y));
      if (x0 < 0 || y0 < 0 || x0 + 1 >= image_b.cols || y0 + 1 >= image_b.rows) continue;
      const double fx = q.x - x0, fy = q.y - y0;
      const uint8_t* r0 = image_b.ptr<uint8_t>(y0) + 3 * x0;
      const uint8_t* r1 = image_b.ptr<uint8_t>(y0 + 1) + 3 * x0;
      const uint8_t* pa = image_a.ptr<uint8_t>(y) + 3 * x;
      for (int c = 0; c < 3; ++c) {
        const double vb = (1 - fy) * ((1 - fx) * r0[c] + fx * r0[c + 3]) + fy * ((1 - fx) * r1[c] + fx * r1[c + 3]);
        *squared_error += (pa[c] - vb) * (pa[c] - vb);
      }
      *samples += 3;
    }
}

}  // namespace facet::exporter
