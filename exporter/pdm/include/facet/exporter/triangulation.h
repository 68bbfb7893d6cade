// facet/exporter/triangulation.h — step 4a: 3-D landmarks of a frame pair by binocular vision
// (paper section 2.2.2, Fig. 2), with the symmetry fill for landmarks seen in one view only.
//
//   Shape3D shape;
//   Status st = triangulate_landmarks(rig, frontal_lm, profile_lm, &shape);
//   cv::Vec3d nose_tip = shape.points[30];      // view-1 camera space, metres
//
// "The 3-D positions of some landmarks that could only be seen with frontal view needed to be
// estimated ... the landmark depth can be replaced by the depth of its symmetrical landmark about
// the symmetry axis ... The vertical perpendicular to the line between the two pupils was chosen to
// serve as the symmetry axis." We mirror the partner's 3-D point about the plane through the
// pupils' midpoint perpendicular to the inter-pupil line and take the point of the observed ray
// closest to that mirror image; a midline point seen once is the intersection of its ray with the
// plane. Thread safety: pure functions.
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "facet/exporter/calibration.h"
#include "facet/exporter/landmarks.h"
#include "facet/exporter/status.h"

namespace facet::exporter {

enum class PointSource : uint8_t {
  kMissing = 0,       // not recovered
  kTriangulated = 1,  // seen in both views
  kSymmetry = 2,      // seen in one view, depth from the mirror partner / symmetry plane
  kOccluded = 3,      // marked occluded in both views: triangulated from the annotated (guessed)
                      // positions, which agree with the epipolar geometry (counted in the report)
  kEstimated = 4,     // seen in view 1 only, no usable partner or correspondence: on the view-1
                      // ray at a coarse depth (counted in the report)
};

// A pair farther than this from its epipolar line is not a correspondence (paper section 2.2.2:
// "Epipolars were used to help the selection of correspondent landmark pairs"): e.g. jaw contour
// points, which a half-profile annotation puts on that view's silhouette, not on the same 3-D
// point as the frontal one.
constexpr double kEpipolarGatePx = 3.0;

// Distance (view-2 pixels) of px_view2 from the epipolar line of px_view1.
double epipolar_distance_px(const StereoRig& rig, const cv::Point2d& px_view1, const cv::Point2d& px_view2);

// 68 landmarks in view-1 camera space (OpenCV axes, metres).
struct Shape3D {
  std::array<cv::Vec3d, kLandmarkCount> points{};
  std::array<PointSource, kLandmarkCount> source{};
  int count(PointSource s) const;
};

// Linear (DLT) triangulation of one correspondence from undistorted rays of both views.
cv::Vec3d triangulate_point(const StereoRig& rig, const cv::Point2d& px_view1,
                            const cv::Point2d& px_view2);

// Triangulates every landmark visible in both views whose pair passes the epipolar gate, then
// fills those visible in one view by symmetry; a landmark still missing whose annotated positions
// (a guess, or the projection of the hidden point) pass the gate is triangulated from them
// (kOccluded); any other landmark with a view-1 position is put on its view-1 ray at the depth of
// the nearest recovered landmark in the view-1 image, averaged (when view 2 has a position for it)
// with the depth where that ray passes closest to the view-2 ray (kEstimated). Without both
// pupils (fewer than 2 triangulated points of either eye) there is no symmetry plane, and the
// points it would fill take the later estimates instead. `gate_px` is the epipolar gate of the points seen
// in both views (at least kEpipolarGatePx; the exporter widens it for noisy landmarks,
// epipolar_gate_for_noise); the occluded points' annotations are held to kEpipolarGatePx. Errors:
// a view without landmarks, or fewer than 8 landmarks seen in both views.
Status triangulate_landmarks(const StereoRig& rig, const ViewLandmarks& view1,
                             const ViewLandmarks& view2, Shape3D* out, double gate_px = kEpipolarGatePx);

// The gate for landmarks whose epipolar distances have the median `median_px` over true
// correspondences: 3 standard deviations of that (Gaussian) spread, median / 0.6745, and never
// below kEpipolarGatePx. At the synthetic subject's 0.7 px landmark noise it is kEpipolarGatePx.
double epipolar_gate_for_noise(double median_px);

// Each landmark's median epipolar distance over `frames` (frame pairs with both views present and
// the landmark visible in both; at least 3 of them; the upper median of an even count), for every
// landmark but the face contour
// (0-7, 9-16: silhouette points in the half-profile view), as (id, median px) in id order.
std::vector<std::pair<int, double>> landmark_epipolar_medians(
    const StereoRig& rig, const std::vector<const std::array<ViewLandmarks, 2>*>& frames);

// The (upper) median of those medians: a true correspondence's typical distance (-1 if none).
// For Gaussian landmark noise of sigma px per view and axis it is 0.6745 sqrt(2) sigma, so
// landmark_noise_px gives sigma back (0 for a median <= 0).
double typical_epipolar_distance_px(const std::vector<std::pair<int, double>>& medians);
double landmark_noise_px(double typical_epipolar_px);

// Reprojection error (pixels, both views, visible points only) of a shape: RMS over points.
double reprojection_rms(const StereoRig& rig, const Shape3D& shape, const ViewLandmarks& view1,
                        const ViewLandmarks& view2);

}  // namespace facet::exporter
