// facet/exporter/normalization.h — step 2: head-motion normalization and the face masks
// (paper section 1.2 and Fig. 1).
//
// The subject's residual head motion is modelled as a perspective motion of the facial surface
// plane (8 degrees of freedom): a homography from 4 rigid landmarks of the frame to the same
// landmarks of the reference frame. Masks split the reference image into the non-rigid (speech)
// part and the rigid part of the face.
//
//   cv::Matx33d H;
//   Status st = head_motion_homography(frame_lm, reference_lm, &H);
//   FaceMasks masks = make_face_masks(reference_lm, {640, 480}, default_landmark_set());
//   NormalizedSampler sampler(masks.mouth_box, {36, 26});
//   cv::Mat sample = sampler.sample(frame_bgr, H);   // 36 x 26 BGR, reference-frame geometry
//
// Coordinates: asset pixel convention (camera_model.h). Thread safety: all functions are pure;
// a NormalizedSampler is immutable after construction and may be shared.
#pragma once

#include <opencv2/core.hpp>

#include "facet/exporter/landmarks.h"
#include "facet/exporter/status.h"

namespace facet::exporter {

// Homography H (asset pixels) with reference ~ H * frame for the kNormalizationLandmarks.
// Errors: a normalization landmark not visible in either, or a degenerate quadrilateral.
Status head_motion_homography(const ViewLandmarks& frame, const ViewLandmarks& reference,
                              cv::Matx33d* H);

// The fallback when a normalization landmark is hidden: the least-squares homography over every
// landmark of `ids` visible in both (at least 6 needed, so the fit is over-determined). Errors:
// too few common landmarks, or a degenerate fit.
Status head_motion_homography_least_squares(const ViewLandmarks& frame, const ViewLandmarks& reference,
                                            const std::vector<int>& ids, cv::Matx33d* H);

// Masks in reference-frame pixels (CV_8UC1, 255 inside).
struct FaceMasks {
  cv::Mat non_rigid;      // convex hull of the non-rigid landmarks, grown by 4 % of the eye distance
  cv::Mat rigid;          // the face (hull of all landmarks, plus the forehead) minus non_rigid
  cv::Rect mouth_box;     // bounding box of non_rigid, padded, inside the image
};
FaceMasks make_face_masks(const ViewLandmarks& reference, cv::Size image_size,
                          const LandmarkSet& set);

// Samples the head-motion-normalized mouth box of a frame on a small regular grid: grid pixel
// (u, v) shows the reference-frame point box.tl + (u + 0.5, v + 0.5) * box.size / grid, looked up
// in the frame through H^-1 (bilinear, after a box pre-filter matching the grid spacing).
class NormalizedSampler {
 public:
  NormalizedSampler(cv::Rect box, cv::Size grid);
  cv::Size grid() const { return grid_; }
  // frame: 8-bit BGR; H: frame -> reference homography. Returns grid-sized CV_8UC3.
  cv::Mat sample(const cv::Mat& frame_bgr, const cv::Matx33d& H) const;
  // The non-rigid mask resampled to the grid (CV_8UC1, 0 or 255).
  cv::Mat grid_mask(const cv::Mat& non_rigid_mask) const;

 private:
  cv::Rect box_;
  cv::Size grid_;
};

}  // namespace facet::exporter
