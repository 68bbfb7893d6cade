// facet/exporter/procrustes.h — step 4b: rigid (and similarity) Procrustes alignment of point sets
// (paper section 2.2: the 3-D shapes of all prototypes share one frame before the PCA; we align on
// the rigid landmarks so that only the speech motion is left in the non-rigid vertices).
//
//   RigidTransform T;
//   Status st = procrustes(source_points, target_points, false, &T);  // target ~ T(source)
//   cv::Vec3d q = T.apply(p);
//
// Thread safety: pure functions.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "facet/exporter/status.h"

namespace facet::exporter {

// q = scale * R * p + t.
struct RigidTransform {
  cv::Matx33d R = cv::Matx33d::eye();
  cv::Vec3d t{0, 0, 0};
  double scale = 1.0;
  cv::Vec3d apply(const cv::Vec3d& p) const { return scale * (R * p) + t; }
};

// Least-squares R, t (and the scale if `with_scale`) with target ~ T(source) (Kabsch / Umeyama;
// a reflection is never returned). Errors: sizes differ or fewer than 3 points, or degenerate.
Status procrustes(const std::vector<cv::Vec3d>& source, const std::vector<cv::Vec3d>& target,
                  bool with_scale, RigidTransform* out);

}  // namespace facet::exporter
