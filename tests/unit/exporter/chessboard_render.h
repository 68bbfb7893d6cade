// Test helper: renders chessboards as a calibrated camera sees them (ray casting per pixel, 2x2
// supersampling), for the calibration tests of the library and of `facet-export calibrate`.
#pragma once

#include <cmath>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "facet/exporter/camera_model.h"

namespace facet::exporter::testing_support {

// Renders a chessboard with `squares` squares (inner corners = squares - 1) lying in the plane
// z = 0 of the board frame, X_cam = Rb * X_board + tb, as seen by a camera with intrinsics `in`
// (asset pixel convention). Ray casting per pixel with 2x2 supersampling; white margin one square.
inline cv::Mat render_board(const Intrinsics& in, const cv::Matx33d& Rb, const cv::Vec3d& tb,
                            cv::Size squares, double square_m) {
  cv::Mat img(in.height_px, in.width_px, CV_8UC1);
  const cv::Vec3d n = Rb * cv::Vec3d(0, 0, 1);   // board normal in camera space
  const cv::Matx33d Rt = Rb.t();
  std::vector<cv::Point2d> px, rays;
  px.reserve(static_cast<size_t>(in.width_px) * static_cast<size_t>(in.height_px) * 4);
  for (int y = 0; y < in.height_px; ++y)
    for (int x = 0; x < in.width_px; ++x)
      for (int sy = 0; sy < 2; ++sy)
        for (int sx = 0; sx < 2; ++sx) px.emplace_back(x + (sx + 0.5) / 2.0, y + (sy + 0.5) / 2.0);
  cv::undistortPoints(px, rays, in.K(), in.distortion_mat());
  size_t k = 0;
  for (int y = 0; y < in.height_px; ++y)
    for (int x = 0; x < in.width_px; ++x) {
      int sum = 0;
      for (int s = 0; s < 4; ++s, ++k) {
        const cv::Vec3d d(rays[k].x, rays[k].y, 1.0);
        const double denom = n.dot(d);
        int value = 90;   // background grey
        if (std::abs(denom) > 1e-12) {
          const double lambda = n.dot(tb) / denom;
          const cv::Vec3d pb = Rt * (lambda * d - tb);
          const double u = pb[0] / square_m + 1.0, v = pb[1] / square_m + 1.0;   // 1 square margin
          if (u >= 0 && v >= 0 && u < squares.width + 2 && v < squares.height + 2) {
            const int iu = static_cast<int>(std::floor(u)), iv = static_cast<int>(std::floor(v));
            const bool border = iu == 0 || iv == 0 || iu > squares.width || iv > squares.height;
            value = (border || ((iu + iv) % 2 == 0)) ? 235 : 20;
          }
        }
        sum += value;
      }
      img.at<uint8_t>(y, x) = static_cast<uint8_t>(sum / 4);
    }
  return img;
}

inline cv::Matx33d rodrigues(double ax, double ay, double az) {
  cv::Matx33d R;
  cv::Rodrigues(cv::Vec3d(ax, ay, az), R);
  return R;
}

}  // namespace facet::exporter::testing_support
