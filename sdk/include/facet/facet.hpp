// facet/facet.hpp — the Facet runtime SDK (facet::sdk) in one include.
//
// Load a FACET_talking_head avatar, plan a speech trajectory from timed phonemes, evaluate a
// frame's geometry, synthesize its image on the CPU (or hand the weights to a GPU shader, see
// docs/gpu-integration.md). The C API for engines that bind C is facet/facet.h.
//
//   #include <facet/facet.hpp>
//
//   facet::Avatar avatar;
//   if (!facet::Avatar::load_file("subject.glb", &avatar).ok()) return 1;
//   facet::Trajectory traj;
//   facet::plan_trajectory_from_file(avatar, "hello.lab", {}, &traj);
//   facet::Workspace ws(avatar);
//   std::vector<float> p(avatar.parameter_count());
//   facet::Camera cam = avatar.capture_camera(0);
//   std::vector<uint8_t> rgb(3 * size_t(cam.width_px) * cam.height_px);
//   for (uint32_t f = 0; f < traj.frame_count(); ++f) {
//     traj.sample(f / traj.frame_rate_hz(), p);
//     facet::SynthesizeJob job;
//     job.avatar = &avatar;
//     job.shape = {p.data(), avatar.shape_mode_count()};
//     job.texture = {p.data() + avatar.shape_mode_count(), avatar.prototype_count()};
//     job.pose = {0.2f * std::sin(0.5f * f / 25.0f), 0.0f, 0.0f};
//     job.camera = cam; job.pixels = rgb; job.workspace = ws.bytes();
//     if (job.Run() != facet::Status::kOk) return 1;
//     write_png(rgb);
//   }
#pragma once

#include "facet/alignment.h"
#include "facet/avatar.hpp"
#include "facet/evaluate.hpp"
#include "facet/plan.hpp"
#include "facet/span.hpp"
#include "facet/status.hpp"
#include "facet/synthesize.hpp"
#include "facet/workspace.hpp"
