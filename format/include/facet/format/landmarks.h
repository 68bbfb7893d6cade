// facet/format/landmarks.h — facts of the iBUG 300-W 68-point markup (subject.landmarkMarkup
// "ibug68") that the asset's landmark ids refer to, shared by the exporter and the runtime.
//
//   int partner = facet::format::ibug_mirror_partner(36);   // 45
#pragma once

namespace facet::format {

constexpr int kIbugLandmarkCount = 68;

// Mirror partner of an iBUG id about the face's plane of symmetry (itself for points on the
// midline: 8, 27-30, 33, 51, 57, 62, 66). Ordering: jaw 0-16, brows 17-26, nose 27-35, eyes
// 36-47, mouth 48-67. Contract: 0 <= id < 68. Thread-safe.
int ibug_mirror_partner(int id);

}  // namespace facet::format
