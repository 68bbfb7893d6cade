#include "facet/exporter/landmarks.h"

#include <algorithm>

#include "facet/format/landmarks.h"

namespace facet::exporter {

int ViewLandmarks::visible_count() const {
  if (!present) return 0;
  return static_cast<int>(std::count(visible.begin(), visible.end(), uint8_t{1}));
}

LandmarkSet default_landmark_set() {
  LandmarkSet set;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const bool non_rigid = (i >= 4 && i <= 12) || (i >= 48 && i <= 67);
    (non_rigid ? set.non_rigid : set.rigid).push_back(i);
  }
  return set;
}

int mirror_partner(int id) { return format::ibug_mirror_partner(id); }

}  // namespace facet::exporter
