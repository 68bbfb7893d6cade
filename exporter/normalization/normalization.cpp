// Step 2 — head-motion normalization (paper section 1.2): "the residual head movements were
// analyzed using 4 corresponding points between the chosen reference image and the current image,
// with the small head movement approximated as perspective motions in the facial surface plane
// which had only 8 degrees of freedom"; masks of the non-rigid and rigid parts (Fig. 1).
#include "facet/exporter/normalization.h"

#include <cmath>

#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "facet/exporter/camera_model.h"

namespace facet::exporter {
namespace {

constexpr const char* kStep = "normalization";

double eye_distance(const ViewLandmarks& lm) {
  return cv::norm(lm.points[36] - lm.points[45]);
}

}  // namespace

Status head_motion_homography(const ViewLandmarks& frame, const ViewLandmarks& reference,
                              cv::Matx33d* H) {
  std::vector<cv::Point2f> src, dst;
  for (int id : kNormalizationLandmarks) {
    const size_t i = static_cast<size_t>(id);
    if (!frame.present || !reference.present || !frame.visible[i] || !reference.visible[i])
      return Status::error(kStep, "normalization landmark " + std::to_string(id) +
                                      " is not visible in the frame or in the reference");
    src.emplace_back(frame.points[i]);
    dst.emplace_back(reference.points[i]);
  }
  // A homography from 4 points needs a proper quadrilateral: no three (nearly) collinear.
  for (size_t a = 0; a < 4; ++a) {
    const cv::Point2f p = src[a], q = src[(a + 1) % 4], r = src[(a + 2) % 4];
    const double area2 = std::abs((q - p).cross(r - p));
    if (area2 < 1e-3 * std::max(1.0, cv::norm(q - p) * cv::norm(r - p)))
      return Status::error(kStep, "degenerate normalization quadrilateral (collinear landmarks)");
  }
  const cv::Mat h = cv::getPerspectiveTransform(src, dst);
  *H = cv::Matx33d(h.ptr<double>());
  return Status::success();
}

Status head_motion_homography_least_squares(const ViewLandmarks& frame, const ViewLandmarks& reference,
                                            const std::vector<int>& ids, cv::Matx33d* H) {
  std::vector<cv::Point2f> src, dst;
  if (frame.present && reference.present)
    for (int id : ids) {
      const size_t i = static_cast<size_t>(id);
      if (!frame.visible[i] || !reference.visible[i]) continue;
      src.emplace_back(frame.points[i]);
      dst.emplace_back(reference.points[i]);
    }
  if (src.size() < 6)
    return Status::error(kStep, "only " + std::to_string(src.size()) +
                                    " rigid landmarks are visible in both the frame and the reference (need 6)");
  const cv::Mat h = cv::findHomography(src, dst, 0);
  if (h.empty()) return Status::error(kStep, "degenerate least-squares homography");
  *H = cv::Matx33d(h.ptr<double>());
  if (!std::isfinite(cv::determinant(*H)) || std::abs(cv::determinant(*H)) < 1e-9)
    return Status::error(kStep, "degenerate least-squares homography");
  return Status::success();
}

FaceMasks make_face_masks(const ViewLandmarks& reference, cv::Size image_size,
                          const LandmarkSet& set) {
  FaceMasks m;
  m.non_rigid = cv::Mat::zeros(image_size, CV_8UC1);
  m.rigid = cv::Mat::zeros(image_size, CV_8UC1);
  const double iod = std::max(1.0, eye_distance(reference));
  auto hull_of = [&](const std::vector<int>& ids) {
    std::vector<cv::Point2f> pts;
    for (int id : ids) {
      const cv::Point2d p = reference.points[static_cast<size_t>(id)];
      pts.emplace_back(static_cast<float>(p.x - kOpenCvPixelShift),
                       static_cast<float>(p.y - kOpenCvPixelShift));
    }
    std::vector<cv::Point2f> hull;
    cv::convexHull(pts, hull);
    std::vector<cv::Point> ihull;
    for (const auto& p : hull) ihull.emplace_back(cvRound(p.x), cvRound(p.y));
    return ihull;
  };
  cv::fillConvexPoly(m.non_rigid, hull_of(set.non_rigid), cv::Scalar(255));
  const int grow = std::max(1, static_cast<int>(std::lround(0.04 * iod)));
  cv::dilate(m.non_rigid, m.non_rigid,
             cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * grow + 1, 2 * grow + 1)));
  // The face: all landmarks plus the brows lifted by half the eye distance (the forehead).
  std::vector<int> all(kLandmarkCount);
  for (int i = 0; i < kLandmarkCount; ++i) all[static_cast<size_t>(i)] = i;
  std::vector<cv::Point> face = hull_of(all);
  for (int id = 17; id <= 26; ++id) {
    const cv::Point2d p = reference.points[static_cast<size_t>(id)];
    face.emplace_back(cvRound(p.x - 0.5), cvRound(p.y - 0.5 - 0.5 * iod));
  }
  std::vector<cv::Point> face_hull;
  cv::convexHull(face, face_hull);
  cv::fillConvexPoly(m.rigid, face_hull, cv::Scalar(255));
  m.rigid.setTo(0, m.non_rigid);
  cv::Rect box = cv::boundingRect(m.non_rigid);
  const int pad = std::max(2, static_cast<int>(std::lround(0.05 * iod)));
  box.x -= pad;
  box.y -= pad;
  box.width += 2 * pad;
  box.height += 2 * pad;
  m.mouth_box = box & cv::Rect(0, 0, image_size.width, image_size.height);
  return m;
}

NormalizedSampler::NormalizedSampler(cv::Rect box, cv::Size grid) : box_(box), grid_(grid) {}

cv::Mat NormalizedSampler::sample(const cv::Mat& frame_bgr, const cv::Matx33d& H) const {
  // grid (index space) -> reference (asset) -> frame (asset) -> frame (index space).
  const double sx = static_cast<double>(box_.width) / grid_.width;
  const double sy = static_cast<double>(box_.height) / grid_.height;
  const cv::Matx33d grid_to_ref(sx, 0, box_.x + 0.5 * sx, 0, sy, box_.y + 0.5 * sy, 0, 0, 1);
  const cv::Matx33d ref_to_frame = H.inv();
  const cv::Matx33d to_index(1, 0, -kOpenCvPixelShift, 0, 1, -kOpenCvPixelShift, 0, 0, 1);
  const cv::Matx33d M = to_index * ref_to_frame * grid_to_ref;
  // Pre-filter so that the decimation does not alias: box blur over one grid step.
  const int kx = std::max(1, static_cast<int>(std::lround(sx))) | 1;
  const int ky = std::max(1, static_cast<int>(std::lround(sy))) | 1;
  const cv::Rect roi = (cv::Rect(box_.x - 2 * box_.width / 10 - kx, box_.y - 2 * box_.height / 10 - ky,
                                 box_.width + 4 * box_.width / 10 + 2 * kx,
                                 box_.height + 4 * box_.height / 10 + 2 * ky)) &
                       cv::Rect(0, 0, frame_bgr.cols, frame_bgr.rows);
  cv::Mat blurred;
  cv::blur(frame_bgr(roi), blurred, cv::Size(kx, ky));
  const cv::Matx33d shift(1, 0, -roi.x, 0, 1, -roi.y, 0, 0, 1);
  cv::Mat out;
  cv::warpPerspective(blurred, out, cv::Mat(shift * M), grid_,
                      cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  return out;
}

cv::Mat NormalizedSampler::grid_mask(const cv::Mat& non_rigid_mask) const {
  cv::Mat crop = non_rigid_mask(box_), out;
  cv::resize(crop, out, grid_, 0, 0, cv::INTER_AREA);
  cv::threshold(out, out, 127, 255, cv::THRESH_BINARY);
  return out;
}

}  // namespace facet::exporter
