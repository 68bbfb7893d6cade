#include "facet/exporter/camera_model.h"

#include <vector>

#include <opencv2/calib3d.hpp>

namespace facet::exporter {

cv::Point2d project(const ModelCamera& cam, const cv::Vec3d& X_model) {
  const cv::Vec3d Xc = to_camera(cam, X_model);
  double uv[2];
  project_camera_point(cam.intrinsics, Xc.val, uv);
  return {uv[0], uv[1]};
}

cv::Point2d undistort_to_normalized(const Intrinsics& in, const cv::Point2d& px) {
  // The distortion model is the same in both pixel conventions as long as cx, cy and px agree.
  std::vector<cv::Point2d> src{px}, dst;
  cv::undistortPoints(src, dst, in.K(), in.distortion_mat(), cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
  return dst[0];
}

}  // namespace facet::exporter
