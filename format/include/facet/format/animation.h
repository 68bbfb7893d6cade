// facet/format/animation.h — add a talking animation to a Facet .glb as a standard glTF animation.
//
// The shape part of an utterance (the glTF morph weights of the face mesh, one per PDM mode, in
// standard deviations) becomes a plain glTF 2.0 animation channel (path "weights") on the face
// node, so any glTF viewer plays the mouth motion without knowing Facet. The texture weights, which
// a plain viewer cannot use, ride along in the animation's extension object:
//
//   "animations": [{ "name": "utterance", "channels": [...], "samplers": [...],
//                    "extensions": { "FACET_talking_head": {
//                        "textureWeights": <accessor: F x N floats, SCALAR, row-major>,
//                        "prototypeCount": N } } }]
//
// keyed by the same keyframe times as the morph weights (the sampler input). Everything else in
// the file is kept byte for byte (JSON objects are re-serialized, the BIN chunk is extended).
//
//   facet::format::MorphAnimation anim;
//   anim.name = "hello";
//   anim.times_s = {0.0f, 0.04f, 0.08f};
//   anim.morph_target_count = 3;  anim.morph_weights = {...};      // 3 x 3
//   anim.texture_weight_count = 4; anim.texture_weights = {...};   // 3 x 4
//   std::vector<uint8_t> out;
//   facet::format::Error err = facet::format::add_morph_weight_animation(glb, anim, &out);
//
// Thread safe (no shared state); no exceptions.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "facet/format/error.h"

namespace facet::format {

struct MorphAnimation {
  std::string name = "utterance";
  // F keyframe times in seconds, finite, >= 0, strictly increasing, F >= 1.
  std::vector<float> times_s;
  // K = the face mesh's morph target count; morph_weights holds F x K values (keyframe-major).
  uint32_t morph_target_count = 0;
  std::vector<float> morph_weights;
  // N prototype weights per keyframe (0 = none written); texture_weights holds F x N values.
  uint32_t texture_weight_count = 0;
  std::vector<float> texture_weights;
  // "LINEAR" or "STEP" (glTF sampler interpolation).
  std::string interpolation = "LINEAR";
};

// Reads the .glb `glb_in` (must carry the FACET_talking_head root extension, whose "node" names
// the face node; the node's mesh must have morph_target_count targets) and writes to *glb_out the
// same file with `anim` appended to "animations". Errors: kNotGlb / kTruncated / kJsonParse for a
// bad container, kNotFacetAsset without the extension, kCountMismatch when sizes disagree,
// kInvalidValue for unsorted times or an unknown interpolation, kNonFinite for NaN or infinity,
// kLimitExceeded past the 1 GiB GLB limit. *glb_out is cleared on error.
Error add_morph_weight_animation(const std::vector<uint8_t>& glb_in, const MorphAnimation& anim,
                                 std::vector<uint8_t>* glb_out);

}  // namespace facet::format
