// facet/exporter/camera_model.h — the two capture cameras as the exporter computes with them:
// OpenCV pinhole + radial/tangential distortion (k1 k2 p1 p2 k3), extrinsics model -> camera.
//
//   facet::exporter::ModelCamera cam = rig.cameras[0];
//   cv::Point2d px = facet::exporter::project(cam, X_model);
//
// Pixel convention (asset.h): the origin is the top-left corner of the top-left pixel, pixel centres
// at (i + 0.5, j + 0.5). OpenCV image functions index pixel centres at integers; the exporter
// converts with kOpenCvPixelShift at those boundaries only (chessboard corners, remap, drawing).
#pragma once

#include <array>

#include <opencv2/core.hpp>

namespace facet::exporter {

// Add to an OpenCV image index coordinate to get an asset pixel coordinate.
constexpr double kOpenCvPixelShift = 0.5;

// Intrinsics of one camera in asset pixel convention.
struct Intrinsics {
  int width_px = 0, height_px = 0;
  double fx_px = 0, fy_px = 0, cx_px = 0, cy_px = 0;
  std::array<double, 5> distortion{};   // k1 k2 p1 p2 k3

  cv::Matx33d K() const { return {fx_px, 0, cx_px, 0, fy_px, cy_px, 0, 0, 1}; }
  cv::Mat distortion_mat() const { return cv::Mat(distortion, true).reshape(1, 1); }
};

// A camera with extrinsics: X_camera = R * X_model + t (metres, OpenCV camera axes).
struct ModelCamera {
  Intrinsics intrinsics;
  cv::Matx33d R = cv::Matx33d::eye();
  cv::Vec3d t{0, 0, 0};
};

// Projects a camera-space point through the distortion model into pixels. Templated so that Ceres
// can differentiate it (section 3, eq. 11: A (SU + V) / (SU + V)(3)). Contract: Xc[2] > 0.
template <typename T>
void project_camera_point(const Intrinsics& in, const T* Xc, T* uv) {
  const T x = Xc[0] / Xc[2];
  const T y = Xc[1] / Xc[2];
  const T r2 = x * x + y * y;
  const double k1 = in.distortion[0], k2 = in.distortion[1], p1 = in.distortion[2],
               p2 = in.distortion[3], k3 = in.distortion[4];
  const T radial = T(1.0) + r2 * (T(k1) + r2 * (T(k2) + r2 * T(k3)));
  const T xd = x * radial + T(2.0 * p1) * x * y + T(p2) * (r2 + T(2.0) * x * x);
  const T yd = y * radial + T(p1) * (r2 + T(2.0) * y * y) + T(2.0 * p2) * x * y;
  uv[0] = T(in.fx_px) * xd + T(in.cx_px);
  uv[1] = T(in.fy_px) * yd + T(in.cy_px);
}

// Model-space point -> pixel of `cam`. Thread-safe.
cv::Point2d project(const ModelCamera& cam, const cv::Vec3d& X_model);

// Model-space point -> camera space of `cam`.
inline cv::Vec3d to_camera(const ModelCamera& cam, const cv::Vec3d& X_model) {
  return cam.R * X_model + cam.t;
}

// Removes the distortion of pixel `px` of `in`: returns the normalized image coordinates
// (x/z, y/z) of its ray.
cv::Point2d undistort_to_normalized(const Intrinsics& in, const cv::Point2d& px);

}  // namespace facet::exporter
