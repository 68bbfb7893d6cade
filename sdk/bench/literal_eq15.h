// A literal implementation of the paper's eq. 15-17, the baseline that facet-bench compares the
// SDK's synthesizer against: every prototype of every view in use is warped on its own onto the
// target 2-D mesh into a full-size image (Phi(S_synth, S_i)), and the warped images are then
// summed with the texture weights and the view blend rho. Only the non-rigid part is rendered
// (alpha from the warped mask), like SynthesizeJob with draw_background = draw_rigid = false.
#pragma once

#include <cstdint>
#include <vector>

#include "facet/facet.hpp"

namespace facet_bench {

class LiteralEq15 {
 public:
  // Allocates the per-prototype warp targets once (2 x N images of the camera's size).
  LiteralEq15(const facet::Avatar& avatar, const facet::Camera& camera);
  // Renders into rgb (camera size, 3 channels). Parameters as for SynthesizeJob.
  void run(const float* shape, const float* texture, const facet::Pose& pose, uint8_t* rgb);

 private:
  const facet::Avatar& avatar_;
  facet::Camera camera_;
  facet::Workspace workspace_;
  std::vector<float> screen_, camera_vertices_;
  std::vector<uint8_t> visible_;
  std::vector<float> weights_;
  std::vector<std::vector<uint8_t>> warped_[2];  // per view, per prototype: W x H x 3
  std::vector<std::vector<uint8_t>> warped_mask_;  // per view: W x H
  std::vector<uint32_t> order_;
};

}  // namespace facet_bench
