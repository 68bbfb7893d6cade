// Step 4b — Procrustes alignment on the rigid landmarks (paper section 2.2; Umeyama's closed form).
#include "facet/exporter/procrustes.h"

#include <cmath>

namespace facet::exporter {

Status procrustes(const std::vector<cv::Vec3d>& source, const std::vector<cv::Vec3d>& target,
                  bool with_scale, RigidTransform* out) {
  if (source.size() != target.size() || source.size() < 3)
    return Status::error("procrustes", "needs two point sets of the same size >= 3");
  const double n = static_cast<double>(source.size());
  cv::Vec3d ms(0, 0, 0), mt(0, 0, 0);
  for (size_t i = 0; i < source.size(); ++i) {
    ms += source[i];
    mt += target[i];
  }
  ms /= n;
  mt /= n;
  cv::Matx33d C = cv::Matx33d::zeros();
  double var_s = 0;
  for (size_t i = 0; i < source.size(); ++i) {
    const cv::Vec3d a = source[i] - ms, b = target[i] - mt;
    C += cv::Matx33d(b[0] * a[0], b[0] * a[1], b[0] * a[2], b[1] * a[0], b[1] * a[1], b[1] * a[2],
                     b[2] * a[0], b[2] * a[1], b[2] * a[2]);
    var_s += a.dot(a);
  }
  if (var_s <= 1e-18) return Status::error("procrustes", "degenerate source points (all equal)");
  cv::Mat w, u, vt;
  cv::SVD::compute(cv::Mat(C), w, u, vt);
  cv::Matx33d U(u.ptr<double>()), Vt(vt.ptr<double>());
  double d = cv::determinant(U * Vt) < 0 ? -1.0 : 1.0;
  const cv::Matx33d S(1, 0, 0, 0, 1, 0, 0, 0, d);
  RigidTransform T;
  T.R = U * S * Vt;
  if (with_scale) {
    const double trace = w.at<double>(0) + w.at<double>(1) + d * w.at<double>(2);
    T.scale = trace / var_s;
  }
  T.t = mt - T.scale * (T.R * ms);
  *out = T;
  return Status::success();
}

}  // namespace facet::exporter
