// PSNR, SSIM, landmark regions and strips of facet-eval (docs/quality.md).
#include "facet/eval/image_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace facet::eval {
namespace {

bool comparable(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  return !a.empty() && a.size() == b.size() && a.type() == CV_8UC3 && b.type() == CV_8UC3 &&
         mask.size() == a.size() && mask.type() == CV_8UC1;
}

// Asset pixel convention -> OpenCV drawing coordinates (integer = pixel centre), fixed point.
constexpr int kShiftBits = 4;
cv::Point to_drawing(const cv::Point2d& p) {
  const double s = static_cast<double>(1 << kShiftBits);
  return {static_cast<int>(std::lround((p.x - 0.5) * s)), static_cast<int>(std::lround((p.y - 0.5) * s))};
}

cv::Mat luma(const cv::Mat& rgb) {
  cv::Mat f;
  rgb.convertTo(f, CV_64FC3);
  cv::Mat y(rgb.size(), CV_64F);
  for (int r = 0; r < rgb.rows; ++r) {
    const cv::Vec3d* src = f.ptr<cv::Vec3d>(r);
    double* dst = y.ptr<double>(r);
    for (int c = 0; c < rgb.cols; ++c) dst[c] = 0.299 * src[c][0] + 0.587 * src[c][1] + 0.114 * src[c][2];
  }
  return y;
}

}  // namespace

double masked_mse(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  if (!comparable(a, b, mask)) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0;
  long n = 0;
  for (int r = 0; r < a.rows; ++r) {
    const cv::Vec3b* pa = a.ptr<cv::Vec3b>(r);
    const cv::Vec3b* pb = b.ptr<cv::Vec3b>(r);
    const uint8_t* pm = mask.ptr<uint8_t>(r);
    for (int c = 0; c < a.cols; ++c) {
      if (!pm[c]) continue;
      for (int k = 0; k < 3; ++k) {
        const double d = static_cast<double>(pa[c][k]) - static_cast<double>(pb[c][k]);
        sum += d * d;
      }
      n += 3;
    }
  }
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  return sum / static_cast<double>(n);
}

double masked_psnr(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  const double mse = masked_mse(a, b, mask);
  if (std::isnan(mse)) return mse;
  if (mse <= 0) return kMaxPsnrDb;
  return std::min(kMaxPsnrDb, 10.0 * std::log10(255.0 * 255.0 / mse));
}

double masked_ssim(const cv::Mat& a_rgb, const cv::Mat& b_rgb, const cv::Mat& mask) {
  if (!comparable(a_rgb, b_rgb, mask) || cv::countNonZero(mask) == 0)
    return std::numeric_limits<double>::quiet_NaN();
  // Only the window around the mask matters: crop to its bounds plus the window radius.
  cv::Rect box = cv::boundingRect(mask);
  box.x -= 6;
  box.y -= 6;
  box.width += 12;
  box.height += 12;
  box &= cv::Rect(0, 0, mask.cols, mask.rows);
  const cv::Mat x = luma(a_rgb(box)), y = luma(b_rgb(box));
  const cv::Size window(11, 11);
  const double sigma = 1.5;
  auto blur = [&](const cv::Mat& m) {
    cv::Mat out;
    cv::GaussianBlur(m, out, window, sigma, sigma, cv::BORDER_REFLECT);
    return out;
  };
  const cv::Mat mx = blur(x), my = blur(y);
  const cv::Mat sxx = blur(x.mul(x)) - mx.mul(mx);
  const cv::Mat syy = blur(y.mul(y)) - my.mul(my);
  const cv::Mat sxy = blur(x.mul(y)) - mx.mul(my);
  const double c1 = (0.01 * 255) * (0.01 * 255), c2 = (0.03 * 255) * (0.03 * 255);
  const cv::Mat m = mask(box);
  double sum = 0;
  long n = 0;
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) {
      if (!m.at<uint8_t>(r, c)) continue;
      const double ux = mx.at<double>(r, c), uy = my.at<double>(r, c);
      const double num = (2 * ux * uy + c1) * (2 * sxy.at<double>(r, c) + c2);
      const double den = (ux * ux + uy * uy + c1) * (sxx.at<double>(r, c) + syy.at<double>(r, c) + c2);
      sum += num / den;
      ++n;
    }
  return sum / static_cast<double>(n);
}

cv::Mat convex_region_mask(cv::Size size, const std::vector<cv::Point2d>& points_px, double grow_px) {
  cv::Mat mask = cv::Mat::zeros(size, CV_8U);
  std::vector<cv::Point> pts;
  for (const cv::Point2d& p : points_px)
    if (std::isfinite(p.x) && std::isfinite(p.y)) pts.push_back(to_drawing(p));
  if (pts.size() < 3) return mask;
  std::vector<cv::Point> hull;
  cv::convexHull(pts, hull);
  cv::fillConvexPoly(mask, hull, cv::Scalar(255), cv::LINE_8, kShiftBits);
  const int g = static_cast<int>(std::lround(std::max(0.0, grow_px)));
  if (g > 0) {
    const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * g + 1, 2 * g + 1));
    cv::dilate(mask, mask, k);
  }
  return mask;
}

cv::Mat mouth_region_mask(cv::Size size, const std::array<cv::Point2d, 68>& lm) {
  std::vector<cv::Point2d> lips(lm.begin() + 48, lm.begin() + 60);
  const double width = cv::norm(lm[54] - lm[48]);
  return convex_region_mask(size, lips, 0.25 * width);
}

cv::Mat cavity_region_mask(cv::Size size, const std::array<cv::Point2d, 68>& lm) {
  // A pixel counts when its centre (x + 0.5, y + 0.5 in asset pixels) lies strictly inside.
  cv::Mat m = cv::Mat::zeros(size, CV_8U);
  std::vector<cv::Point2f> inner;
  for (int id = 60; id < 68; ++id) {
    const cv::Point2d& p = lm[static_cast<size_t>(id)];
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return m;
    inner.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
  }
  const cv::Rect box = cv::boundingRect(inner) & cv::Rect(0, 0, size.width, size.height);
  for (int y = box.y; y < box.y + box.height; ++y)
    for (int x = box.x; x < box.x + box.width; ++x)
      if (cv::pointPolygonTest(inner, cv::Point2f(x + 0.5f, y + 0.5f), false) > 0) m.at<uint8_t>(y, x) = 255;
  return m;
}

void masked_squared_error(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask, double* sum, double* values) {
  const double mse = masked_mse(a, b, mask);
  if (std::isnan(mse)) return;
  const double n = 3.0 * cv::countNonZero(mask);
  *sum += mse * n;
  *values += n;
}

cv::Mat face_region_mask(cv::Size size, const std::array<cv::Point2d, 68>& lm) {
  return convex_region_mask(size, std::vector<cv::Point2d>(lm.begin(), lm.end()), 0.0);
}

cv::Mat difference_image(const cv::Mat& a, const cv::Mat& b, double gain) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  d.convertTo(d, CV_8UC3, gain);
  return d;
}

cv::Rect mask_bounds(const cv::Mat& mask, double margin) {
  if (mask.empty() || cv::countNonZero(mask) == 0) return {};
  cv::Rect r = cv::boundingRect(mask);
  const int mx = static_cast<int>(std::lround(margin * r.width)), my = static_cast<int>(std::lround(margin * r.height));
  r.x -= mx;
  r.y -= my;
  r.width += 2 * mx;
  r.height += 2 * my;
  return r & cv::Rect(0, 0, mask.cols, mask.rows);
}

cv::Mat tile_strip(const std::vector<std::vector<cv::Mat>>& rows, const std::vector<std::string>& row_labels,
                   const std::vector<std::string>& column_labels, cv::Size tile) {
  size_t columns = 0;
  for (const auto& r : rows) columns = std::max(columns, r.size());
  if (rows.empty() || columns == 0 || tile.width <= 0 || tile.height <= 0) return {};
  const int label_w = 96, label_h = 18, gap = 2;
  const int W = label_w + static_cast<int>(columns) * (tile.width + gap);
  const int H = label_h + static_cast<int>(rows.size()) * (tile.height + gap);
  cv::Mat out(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  for (size_t c = 0; c < columns && c < column_labels.size(); ++c)
    cv::putText(out, column_labels[c], {label_w + static_cast<int>(c) * (tile.width + gap) + 2, label_h - 5}, font,
                0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (size_t r = 0; r < rows.size(); ++r) {
    const int y = label_h + static_cast<int>(r) * (tile.height + gap);
    if (r < row_labels.size())
      cv::putText(out, row_labels[r], {3, y + tile.height / 2 + 4}, font, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    for (size_t c = 0; c < rows[r].size(); ++c) {
      const cv::Mat& t = rows[r][c];
      if (t.empty() || t.type() != CV_8UC3) continue;
      cv::Mat resized;
      cv::resize(t, resized, tile, 0, 0, cv::INTER_AREA);
      resized.copyTo(out(cv::Rect(label_w + static_cast<int>(c) * (tile.width + gap), y, tile.width, tile.height)));
    }
  }
  return out;
}

}  // namespace facet::eval
