// Internal: the texture atlas of the synthetic subject — skin with pores, colour variation, lips,
// painted eyes, brows and hair in (theta, phi) of the head grid; teeth, tongue and mouth lining in
// the strip below (layout constants in head_model.h).
#pragma once

#include <cstdint>

#include "head_model.h"
#include "rasterizer.h"

namespace facet::exporter::synth {

// Builds the atlas (HeadModel::kAtlasWidth x kAtlasHeight, RGB). Deterministic for (model, seed).
// Runs on `threads` threads.
Texture make_head_atlas(const HeadModel& model, uint64_t seed, int threads);

}  // namespace facet::exporter::synth
