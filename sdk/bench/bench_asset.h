// The synthetic subject issue 5's speed targets are measured on (32 prototypes, 11 modes,
// 256 x 192 layouts, 512 x 512 frames), shared by facet-bench and facet-frame-sweep.
#pragma once

#include "facet/format/synthetic_asset.h"

namespace facet_bench {

inline facet::format::SyntheticAssetOptions benchmark_asset_options() {
  facet::format::SyntheticAssetOptions o;
  o.prototype_count = 32;
  o.mode_count = 11;
  o.layout_width_px = 256;
  o.layout_height_px = 192;
  o.frame_width_px = 512;
  o.frame_height_px = 512;
  o.grid_columns = 13;
  o.grid_rows = 9;
  return o;
}

}  // namespace facet_bench
