// facet/exporter/landmarks.h — the iBUG 300-W 68-point markup as the exporter uses it: which points
// are rigid, which move with speech (paper section 2.2.2: non-rigid vs rigid facial part), and the
// left/right mirror partners used for the symmetry fill.
//
//   facet::exporter::LandmarkSet set = facet::exporter::default_landmark_set();
//   for (int id : set.non_rigid) { ... }               // jaw 4-12 + mouth 48-67
//   int partner = facet::exporter::mirror_partner(36); // 45
//
// Pixel coordinates follow asset.h: origin at the top-left corner of the top-left pixel.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace facet::exporter {

constexpr int kLandmarkCount = 68;

// Landmarks of one frame in one view. `visible[i]` is false where the annotation marks the point
// occluded (or it is absent); such a point's position must not be used. `present` is false when
// the frame has no annotation at all in this view.
struct ViewLandmarks {
  std::array<cv::Point2d, kLandmarkCount> points{};
  std::array<uint8_t, kLandmarkCount> visible{};
  bool present = false;

  int visible_count() const;
};

// Which landmarks belong to the non-rigid (speech) part and which to the rigid head.
struct LandmarkSet {
  std::vector<int> non_rigid;   // ascending iBUG ids
  std::vector<int> rigid;       // ascending iBUG ids, the complement
};

// The default split of DESIGN.md: jaw 4-12 and mouth 48-67 non-rigid, the rest rigid.
LandmarkSet default_landmark_set();

// Mirror partner of an iBUG id about the face's symmetry plane (self for points on the midline).
// Contract: 0 <= id < 68. Thread-safe.
int mirror_partner(int id);

// The 4 rigid landmarks whose correspondences define the head-motion homography of section 1.2:
// outer eye corners (36, 45) and the outer nostril points (31, 35), a non-degenerate quadrilateral.
constexpr std::array<int, 4> kNormalizationLandmarks{36, 45, 31, 35};

// Eye landmark ranges (the pupils are taken as the centroids of the eye contours).
constexpr int kRightEyeBegin = 36, kRightEyeEnd = 42;   // subject's right eye: 36..41
constexpr int kLeftEyeBegin = 42, kLeftEyeEnd = 48;     // subject's left eye: 42..47

}  // namespace facet::exporter
