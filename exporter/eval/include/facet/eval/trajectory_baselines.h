// facet/eval/trajectory_baselines.h — parameter trajectories that facet-eval compares: the SDK's
// planned trajectory sampled at the corpus frames, and the two baselines of issue 7 (each
// phoneme's class mean held as a step; linear interpolation between the class means placed at the
// phoneme centres), plus the RMSE that ranks them against the fitted trajectory.
//
//   ParameterTrack planned, step, linear;
//   plan_track(avatar, phones, frames, &planned);
//   step_baseline(avatar, phones, frames, &step);
//   linear_baseline(avatar, phones, frames, &linear);
//   TrackError e = track_error(planned, fitted, shape_modes, scale);
//
// Conventions are the SDK planner's (facet/plan.hpp): frame i shows time i / frame_rate_hz from
// the utterance start; its phoneme is the one whose [start_s, end_s) contains that time; times in
// gaps, before the first or after the last phoneme are silence; symbols the asset does not know
// are silence. Thread safety: pure functions; the avatar is only read.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "facet/alignment.h"
#include "facet/avatar.hpp"
#include "facet/plan.hpp"

namespace facet::eval {

// F frames of D = K + N parameters [S, T], row-major.
struct ParameterTrack {
  uint32_t frames = 0;
  uint32_t dims = 0;
  std::vector<float> values;   // frames * dims
  const float* row(uint32_t i) const { return values.data() + static_cast<size_t>(i) * dims; }
  float* row(uint32_t i) { return values.data() + static_cast<size_t>(i) * dims; }
  void resize(uint32_t f, uint32_t d) {
    frames = f;
    dims = d;
    values.assign(static_cast<size_t>(f) * d, 0.0f);
  }
};

// Class index of each of `frame_count` frames (the SDK's conventions above).
std::vector<uint32_t> frame_classes(const Avatar& avatar, const std::vector<TimedPhoneme>& phonemes,
                                    uint32_t frame_count);

// The utterance planned by facet::plan_trajectory and sampled with Trajectory::sample at
// t = i / rate for i < frame_count (times past the plan's end are clamped by sample(); texture
// weights are thereby clamped >= 0 and renormalized, exactly what an application synthesizes).
// `planner` and `shape_texture` as PlanOptions'. Returns false with *error set if planning fails.
bool plan_track(const Avatar& avatar, const std::vector<TimedPhoneme>& phonemes, uint32_t frame_count,
                ParameterTrack* out, std::string* error, Planner planner = Planner::kAuto,
                bool shape_texture = true);

// Baseline 1: every frame takes the class mean of its phoneme (a step function).
void step_baseline(const Avatar& avatar, const std::vector<TimedPhoneme>& phonemes, uint32_t frame_count,
                   ParameterTrack* out);

// Baseline 2: the class mean of each phoneme (gaps and the lead-in count as silence intervals)
// placed at the phoneme's centre time, linearly interpolated between consecutive centres and held
// before the first and after the last centre.
void linear_baseline(const Avatar& avatar, const std::vector<TimedPhoneme>& phonemes, uint32_t frame_count,
                     ParameterTrack* out);

struct TrackError {
  double rmse = 0;           // all D dimensions, each divided by its scale (normalized units)
  double shape_rmse = 0;     // shape coefficients only, standard deviations (not rescaled)
  double texture_rmse = 0;   // texture weights only, raw weights (not rescaled)
  uint32_t frames = 0;
};

// RMSE of `a` against `reference` over the frames both have (the shorter count). `scale` has D
// positive entries (empty: all 1). `shape_modes` = K splits S from T.
TrackError track_error(const ParameterTrack& a, const ParameterTrack& reference, uint32_t shape_modes,
                       const std::vector<double>& scale);

// Per-dimension standard deviation of the asset's trajectory model: of the mixture of its class
// Gaussians with equal class weights, sqrt(mean_c(var_c + (mu_c - mean mu)^2)), floored at `floor`.
// The scale of TrackError::rmse in facet-eval: a property of the trained subject, not of the test
// frames, so a dimension that happens to be constant on the held-out frames does not blow up.
std::vector<double> model_scale(const Avatar& avatar, double floor = 1e-6);

// Per-dimension standard deviation over all frames of `tracks` (floored at `floor`): the scale
// that makes shape and texture dimensions weigh alike in TrackError::rmse.
std::vector<double> dimension_scale(const std::vector<const ParameterTrack*>& tracks, double floor = 1e-6);

}  // namespace facet::eval
