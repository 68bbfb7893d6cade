// facet-talk --gltf: the avatar plus one utterance as a standard glTF animation of the face mesh's
// morph weights (facet/format/animation.h), playable by any glTF viewer; the texture weights ride in
// the animation's FACET_talking_head extension.
//
//   std::string problem;
//   if (!facet::samples::write_portable_animation("subject.glb", avatar, traj, "hello", "hello.glb",
//                                                 &problem)) std::fprintf(stderr, "%s\n", ...);
#pragma once

#include <string>

#include "facet/facet.hpp"

namespace facet::samples {

// One keyframe per trajectory frame (at the asset's frame rate), the parameters as
// Trajectory::sample gives them (texture weights renormalized). Reads asset_path again for its
// bytes, so the output is that file plus the animation.
bool write_portable_animation(const std::string& asset_path, const Avatar& avatar, const Trajectory& traj,
                              const std::string& name, const std::string& out_path, std::string* problem);

}  // namespace facet::samples
