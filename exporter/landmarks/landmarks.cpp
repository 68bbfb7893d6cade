#include "facet/exporter/landmarks.h"

#include <algorithm>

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

int mirror_partner(int id) {
  // iBUG 300-W ordering: jaw 0-16, brows 17-26, nose 27-35, eyes 36-47, mouth 48-67.
  static const std::array<int, kLandmarkCount> kPartner = [] {
    std::array<int, kLandmarkCount> p{};
    for (int i = 0; i < kLandmarkCount; ++i) p[i] = i;
    auto pair = [&p](int a, int b) { p[a] = b; p[b] = a; };
    for (int i = 0; i <= 7; ++i) pair(i, 16 - i);
    for (int i = 0; i < 5; ++i) pair(17 + i, 26 - i);
    pair(31, 35);
    pair(32, 34);
    pair(36, 45);
    pair(37, 44);
    pair(38, 43);
    pair(39, 42);
    pair(40, 47);
    pair(41, 46);
    pair(48, 54);
    pair(49, 53);
    pair(50, 52);
    pair(55, 59);
    pair(56, 58);
    pair(60, 64);
    pair(61, 63);
    pair(65, 67);
    return p;
  }();
  return kPartner[static_cast<size_t>(id)];
}

}  // namespace facet::exporter
