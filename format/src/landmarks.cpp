#include "facet/format/landmarks.h"

#include <array>
#include <cstddef>

namespace facet::format {

int ibug_mirror_partner(int id) {
  static const std::array<int, kIbugLandmarkCount> kPartner = [] {
    std::array<int, kIbugLandmarkCount> p{};
    for (int i = 0; i < kIbugLandmarkCount; ++i) p[static_cast<size_t>(i)] = i;
    auto pair = [&p](int a, int b) {
      p[static_cast<size_t>(a)] = b;
      p[static_cast<size_t>(b)] = a;
    };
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

}  // namespace facet::format
