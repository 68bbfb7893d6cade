// Shared fixtures of the sdk unit tests: a small synthetic avatar built once per process.
#pragma once

#include <gtest/gtest.h>

#include <vector>

#include "facet/facet.hpp"
#include "facet/format/synthetic_asset.h"

namespace facet_test {

inline facet::format::SyntheticAssetOptions small_options() {
  facet::format::SyntheticAssetOptions o;
  o.prototype_count = 6;
  o.mode_count = 4;
  o.layout_width_px = 96;
  o.layout_height_px = 72;
  o.frame_width_px = 200;
  o.frame_height_px = 160;
  return o;
}

inline const facet::format::Asset& small_asset() {
  static const facet::format::Asset asset = facet::format::make_synthetic_asset(small_options());
  return asset;
}

inline const facet::Avatar& small_avatar() {
  static const facet::Avatar avatar = [] {
    facet::Avatar a;
    const facet::Error e = facet::Avatar::create(small_asset(), &a);
    EXPECT_TRUE(e.ok()) << e.message;
    return a;
  }();
  return avatar;
}

// One-hot texture weights on the reference prototype and its shape coefficients.
inline std::vector<float> reference_parameters(const facet::Avatar& a) {
  std::vector<float> p(a.parameter_count(), 0.0f);
  const auto s = a.prototype_shape_coefficients(a.reference_prototype());
  for (size_t k = 0; k < s.size; ++k) p[k] = s[k];
  p[a.shape_mode_count() + a.reference_prototype()] = 1.0f;
  return p;
}

}  // namespace facet_test
