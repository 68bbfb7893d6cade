// Step 4a — triangulation and symmetry fill (paper section 2.2.2).
#include "facet/exporter/triangulation.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/calib3d.hpp>

namespace facet::exporter {
namespace {

constexpr const char* kStep = "pdm";

struct Ray {
  cv::Vec3d origin, dir;   // view-1 camera space, dir unit
};

Ray view_ray(const StereoRig& rig, int view, const cv::Point2d& px) {
  const cv::Point2d n = undistort_to_normalized(rig.views[static_cast<size_t>(view)], px);
  cv::Vec3d d(n.x, n.y, 1.0);
  if (view == 0) return {cv::Vec3d(0, 0, 0), d / cv::norm(d)};
  const cv::Matx33d Rt = rig.R.t();
  const cv::Vec3d o = -(Rt * rig.T);
  d = Rt * d;
  return {o, d / cv::norm(d)};
}

cv::Vec3d closest_on_ray(const Ray& r, const cv::Vec3d& p) {
  const double s = std::max(0.0, (p - r.origin).dot(r.dir));
  return r.origin + s * r.dir;
}

bool usable(const ViewLandmarks& lm, int id) {
  return lm.present && lm.visible[static_cast<size_t>(id)];
}

// The median of |x| over the standard deviation, for x Gaussian.
constexpr double kMedianAbsPerSigma = 0.6745;

// The upper median (of an even count, the larger middle value); v must not be empty.
double upper_median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

int Shape3D::count(PointSource s) const {
  return static_cast<int>(std::count(source.begin(), source.end(), s));
}

double epipolar_distance_px(const StereoRig& rig, const cv::Point2d& px1, const cv::Point2d& px2) {
  const cv::Point2d a = undistort_to_normalized(rig.views[0], px1);
  const cv::Point2d b = undistort_to_normalized(rig.views[1], px2);
  const cv::Matx33d Tx(0, -rig.T[2], rig.T[1], rig.T[2], 0, -rig.T[0], -rig.T[1], rig.T[0], 0);
  const cv::Vec3d line = (Tx * rig.R) * cv::Vec3d(a.x, a.y, 1.0);
  const double norm = std::hypot(line[0], line[1]);
  if (norm < 1e-15) return 0.0;
  return std::abs(line.dot(cv::Vec3d(b.x, b.y, 1.0))) / norm * rig.views[1].fx_px;
}

cv::Vec3d triangulate_point(const StereoRig& rig, const cv::Point2d& px1, const cv::Point2d& px2) {
  const cv::Point2d a = undistort_to_normalized(rig.views[0], px1);
  const cv::Point2d b = undistort_to_normalized(rig.views[1], px2);
  // DLT on normalized coordinates with P1 = [I | 0], P2 = [R | T].
  const cv::Matx34d P1(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0);
  const cv::Matx34d P2(rig.R(0, 0), rig.R(0, 1), rig.R(0, 2), rig.T[0], rig.R(1, 0), rig.R(1, 1),
                       rig.R(1, 2), rig.T[1], rig.R(2, 0), rig.R(2, 1), rig.R(2, 2), rig.T[2]);
  cv::Matx44d A;
  for (int c = 0; c < 4; ++c) {
    A(0, c) = a.x * P1(2, c) - P1(0, c);
    A(1, c) = a.y * P1(2, c) - P1(1, c);
    A(2, c) = b.x * P2(2, c) - P2(0, c);
    A(3, c) = b.y * P2(2, c) - P2(1, c);
  }
  cv::Mat w, u, vt;
  cv::SVD::compute(cv::Mat(A), w, u, vt, cv::SVD::FULL_UV);
  const double h = vt.at<double>(3, 3);
  return {vt.at<double>(3, 0) / h, vt.at<double>(3, 1) / h, vt.at<double>(3, 2) / h};
}

double epipolar_gate_for_noise(double median_px) {
  if (!std::isfinite(median_px)) return kEpipolarGatePx;
  return std::max(kEpipolarGatePx, 3.0 * median_px / kMedianAbsPerSigma);
}

std::vector<std::pair<int, double>> landmark_epipolar_medians(
    const StereoRig& rig, const std::vector<const std::array<ViewLandmarks, 2>*>& frames) {
  std::vector<std::pair<int, double>> out;
  for (int id = 0; id < kLandmarkCount; ++id) {
    if (id <= 16 && id != 8) continue;
    const size_t ii = static_cast<size_t>(id);
    std::vector<double> d;
    for (const auto* l : frames) {
      const auto& f = *l;
      if (f[0].present && f[1].present && f[0].visible[ii] && f[1].visible[ii])
        d.push_back(epipolar_distance_px(rig, f[0].points[ii], f[1].points[ii]));
    }
    if (d.size() >= 3) out.emplace_back(id, upper_median(std::move(d)));
  }
  return out;
}

double typical_epipolar_distance_px(const std::vector<std::pair<int, double>>& medians) {
  if (medians.empty()) return -1;
  std::vector<double> m;
  for (const auto& e : medians) m.push_back(e.second);
  return upper_median(std::move(m));
}

double landmark_noise_px(double typical_epipolar_px) {
  return typical_epipolar_px > 0 ? typical_epipolar_px / (kMedianAbsPerSigma * std::sqrt(2.0)) : 0.0;
}

Status triangulate_landmarks(const StereoRig& rig, const ViewLandmarks& v1,
                             const ViewLandmarks& v2, Shape3D* out, double gate_px) {
  if (!v1.present || !v2.present)
    return Status::error(kStep, std::string("no landmarks in view ") + (v1.present ? "2" : "1"));
  Shape3D s;
  s.source.fill(PointSource::kMissing);
  // A view-2 observation that fails the epipolar gate is no correspondence: treat the landmark as
  // seen in view 1 only.
  ViewLandmarks v2c = v2;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const size_t ii = static_cast<size_t>(i);
    if (usable(v1, i) && usable(v2, i) && epipolar_distance_px(rig, v1.points[ii], v2.points[ii]) > gate_px)
      v2c.visible[ii] = 0;
  }
  for (int i = 0; i < kLandmarkCount; ++i) {
    if (!usable(v1, i) || !usable(v2c, i)) continue;
    s.points[static_cast<size_t>(i)] = triangulate_point(rig, v1.points[static_cast<size_t>(i)],
                                                         v2.points[static_cast<size_t>(i)]);
    s.source[static_cast<size_t>(i)] = PointSource::kTriangulated;
  }
  if (s.count(PointSource::kTriangulated) < 8)
    return Status::error(kStep, "only " + std::to_string(s.count(PointSource::kTriangulated)) +
                                    " landmarks are visible in both views (need >= 8)");
  bool need_fill = false;
  for (int i = 0; i < kLandmarkCount; ++i)
    need_fill |= s.source[static_cast<size_t>(i)] == PointSource::kMissing && (usable(v1, i) || usable(v2c, i));
  // Symmetry plane: through the pupils' midpoint, normal along the inter-pupil line. Without both
  // pupils there is none, and the points it would fill are left to the estimates below.
  auto eye_centre = [&](int begin, int end, cv::Vec3d* c) {
    cv::Vec3d sum(0, 0, 0);
    int n = 0;
    for (int i = begin; i < end; ++i)
      if (s.source[static_cast<size_t>(i)] == PointSource::kTriangulated) {
        sum += s.points[static_cast<size_t>(i)];
        ++n;
      }
    if (n < 2) return false;
    *c = sum / n;
    return true;
  };
  cv::Vec3d right, left;
  if (need_fill && eye_centre(kRightEyeBegin, kRightEyeEnd, &right) && eye_centre(kLeftEyeBegin, kLeftEyeEnd, &left)) {
    const cv::Vec3d mid = 0.5 * (right + left);
    const cv::Vec3d normal = (left - right) / cv::norm(left - right);
    std::array<cv::Vec3d, kLandmarkCount> filled = s.points;
    std::array<PointSource, kLandmarkCount> filled_src = s.source;
    for (int i = 0; i < kLandmarkCount; ++i) {
      const size_t ii = static_cast<size_t>(i);
      if (s.source[ii] != PointSource::kMissing) continue;
      const int view = usable(v1, i) ? 0 : (usable(v2c, i) ? 1 : -1);
      if (view < 0) continue;
      const Ray ray = view_ray(rig, view, (view == 0 ? v1 : v2c).points[ii]);
      const int partner = mirror_partner(i);
      if (partner == i) {
        const double denom = ray.dir.dot(normal);
        if (std::abs(denom) < 1e-9) continue;
        const double lambda = (mid - ray.origin).dot(normal) / denom;
        if (lambda <= 0) continue;
        filled[ii] = ray.origin + lambda * ray.dir;
      } else {
        const size_t pp = static_cast<size_t>(partner);
        if (s.source[pp] != PointSource::kTriangulated) continue;
        const cv::Vec3d p = s.points[pp];
        const cv::Vec3d mirrored = p - 2.0 * (p - mid).dot(normal) * normal;
        filled[ii] = closest_on_ray(ray, mirrored);
      }
      filled_src[ii] = PointSource::kSymmetry;
    }
    s.points = filled;
    s.source = filled_src;
  }
  // Last resort: points occluded in both views (e.g. the inner upper lip of a closed mouth, jaw
  // points on the silhouette) still carry annotated positions; triangulate those rather than lose
  // a vertex of the PDM. Behind-the-camera results are left missing. These are guesses or
  // silhouette points, so the gate stays the fixed one: a gate widened for noise would take more
  // of them for correspondences.
  for (int i = 0; i < kLandmarkCount; ++i) {
    const size_t ii = static_cast<size_t>(i);
    if (s.source[ii] != PointSource::kMissing) continue;
    if (epipolar_distance_px(rig, v1.points[ii], v2.points[ii]) > kEpipolarGatePx) continue;
    const cv::Vec3d X = triangulate_point(rig, v1.points[ii], v2.points[ii]);
    const cv::Vec3d X2 = rig.R * X + rig.T;
    if (!(X[2] > 0) || !(X2[2] > 0) || !std::isfinite(X[0] + X[1] + X[2])) continue;
    s.points[ii] = X;
    s.source[ii] = PointSource::kOccluded;
  }
  // Depth of a view-1-only point, on its own view-1 ray: that of the nearest recovered landmark in
  // the view-1 image (a point of the same surface patch), averaged with the silhouette depth below.
  const Shape3D recovered = s;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const size_t ii = static_cast<size_t>(i);
    if (s.source[ii] != PointSource::kMissing) continue;
    double best = 1e300;
    int nearest = -1;
    for (int j = 0; j < kLandmarkCount; ++j) {
      const size_t jj = static_cast<size_t>(j);
      if (recovered.source[jj] == PointSource::kMissing || recovered.source[jj] == PointSource::kEstimated) continue;
      const double d = cv::norm(v1.points[ii] - v1.points[jj]);
      if (d < best) {
        best = d;
        nearest = j;
      }
    }
    if (nearest < 0) continue;
    const cv::Point2d n = undistort_to_normalized(rig.views[0], v1.points[ii]);
    double z = recovered.points[static_cast<size_t>(nearest)][2];
    // With a view-2 annotation (a silhouette point there, not the same 3-D point), the point of
    // the frontal ray closest to the view-2 ray is a second coarse depth, biased the other way
    // (the nearest landmark lies on the front of the face); their mean scored best in facet-eval
    // on the synthetic subject (docs/exporter-decisions.md).
    if (v2.present) {
      const Ray r1 = view_ray(rig, 0, v1.points[ii]), r2 = view_ray(rig, 1, v2.points[ii]);
      const cv::Vec3d w = r1.origin - r2.origin;
      const double b = r1.dir.dot(r2.dir), dd = r1.dir.dot(w), e = r2.dir.dot(w);
      const double den = 1 - b * b;
      if (den > 1e-9) {
        const cv::Vec3d X = r1.origin + ((b * e - dd) / den) * r1.dir;
        if (X[2] > 0 && (rig.R * X + rig.T)[2] > 0) z = 0.5 * (z + X[2]);
      }
    }
    s.points[ii] = cv::Vec3d(n.x * z, n.y * z, z);
    s.source[ii] = PointSource::kEstimated;
  }
  *out = s;
  return Status::success();
}

double reprojection_rms(const StereoRig& rig, const Shape3D& shape, const ViewLandmarks& v1,
                        const ViewLandmarks& v2) {
  double sum = 0;
  int n = 0;
  for (int view = 0; view < 2; ++view) {
    const ViewLandmarks& lm = view == 0 ? v1 : v2;
    for (int i = 0; i < kLandmarkCount; ++i) {
      const size_t ii = static_cast<size_t>(i);
      if (shape.source[ii] == PointSource::kMissing || !usable(lm, i)) continue;
      // A view-2 annotation that was no correspondence (epipolar gate) is not reprojected.
      if (view == 1 && shape.source[ii] != PointSource::kTriangulated) continue;
      cv::Vec3d Xc = shape.points[ii];
      if (view == 1) Xc = rig.R * Xc + rig.T;
      double uv[2];
      project_camera_point(rig.views[static_cast<size_t>(view)], Xc.val, uv);
      const double dx = uv[0] - lm.points[ii].x, dy = uv[1] - lm.points[ii].y;
      sum += dx * dx + dy * dy;
      ++n;
    }
  }
  return n ? std::sqrt(sum / n) : 0.0;
}

}  // namespace facet::exporter
