// facet/format/synthetic_asset.h — a deterministic, valid and plausible Facet asset for tests,
// benchmarks and the demo, generated in memory without any corpus.
//
// Geometry: a mouth-region patch (about 8 cm wide) on an ellipsoidal head (radius about 9 cm,
// origin at the head centre, glTF axes, metres), triangulated on a grid; view 0 is a frontal
// camera at 0.6 m, view 1 the same camera turned 45 degrees about +Y; each view's layout is the
// mean shape really projected into that camera. Shape modes are orthonormalized smooth deformation
// fields (jaw opening, lip spread, protrusion, then smooth harmonics), eigenvalues decrease.
// Prototypes are distinct RGB patterns in each layout (lips that follow the prototype's shape
// coefficients, plus a per-prototype pattern); the reference frames show the head with the mouth.
// The phoneme model has a silence class "sil" and a few classes fed by espeak-ng symbols.
//
//   facet::format::SyntheticAssetOptions opt;
//   opt.prototype_count = 32;  opt.layout_width_px = 256;  opt.layout_height_px = 192;
//   facet::format::Asset asset = facet::format::make_synthetic_asset(opt);
//   // validate(asset).num_errors() == 0
//
// Same options give the same asset (bit for bit) on the same platform. Thread safe.
#pragma once

#include <cstdint>

#include "facet/format/asset.h"

namespace facet::format {

struct SyntheticAssetOptions {
  uint32_t prototype_count = 4;        // N >= 1; prototype 0 is the neutral reference
  uint32_t mode_count = 3;             // K >= 1, at most 3 * vertex count
  uint32_t layout_width_px = 64;       // per-view texture layout size
  uint32_t layout_height_px = 48;
  uint32_t grid_columns = 9;           // vertex grid of the mouth patch (>= 2 each)
  uint32_t grid_rows = 7;
  uint32_t frame_width_px = 160;       // capture camera / reference frame size
  uint32_t frame_height_px = 120;
  uint32_t phoneme_class_count = 6;    // 2..6: sil, aa, iy, uw, m, f (first n of them)
  uint64_t seed = 1;                   // varies prototype coefficients and patterns
  bool draco_rigid = false;            // sets Asset::draco_rigid
  bool background_frames = false;      // each view gets a background frame: its backdrop alone
  // The phonemes get a dominance model (1.3): the class means as targets, weight 1 (the bilabial
  // class "m" 4 on the shape dimensions), plateau 0.3, both rates 4.
  bool dominance_model = false;
  // The phonemes get a texture by shape (1.4): one row per prototype, its shape coefficients and
  // its own texture weight 1; the scale the modes' standard deviations; 2 neighbours, blend 0.5.
  bool shape_texture = false;
};

// Builds the asset. Out-of-range options are clamped to the nearest valid value.
Asset make_synthetic_asset(const SyntheticAssetOptions& options);

}  // namespace facet::format
