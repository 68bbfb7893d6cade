// facet/exporter/dominance_training.h — step 7c: the dominance trajectory model (FACET_talking_head
// 1.3; the model and its planning are facet/plan.hpp's "Dominance planning"). Each class gets a
// target and a dominance weight per parameter and a timing (plateau, fall-off before and after),
// fitted by Levenberg-Marquardt (Ceres) so that the model's frames come closest to the fitted
// training frames, each dimension in units of its spread over the training frames.
//
//   DominanceModel dm;
//   Status st = train_dominance_model(model.table, model.means, train, {}, &dm);
//   double rmse = dominance_rmse(dm, model.table, validation, scale);
//
// Thread safety: pure functions.
#pragma once

#include <vector>

#include <Eigen/Dense>

#include "facet/exporter/phoneme_classes.h"
#include "facet/exporter/status.h"
#include "facet/exporter/trajectory_training.h"

namespace facet::exporter {

struct DominanceOptions {
  // Priors, each a residual per value (the data terms are one per frame and dimension):
  double weight_prior = 1.0;    // on the log dominance weight (towards 0, i.e. weight 1)
  double target_prior = 1.0;    // on the target, in spread units, towards the class's initial mean
  double timing_prior = 1.0;    // on the timing's parameters (logit plateau, log rates)
  int max_iterations = 12;
  int threads = 1;
};

struct DominanceModel {
  Eigen::MatrixXd targets;   // C x D
  Eigen::MatrixXd weights;   // C x D, > 0
  Eigen::MatrixXd timing;    // C x 3: plateau fraction (0 .. 0.5), rate before, rate after (> 0)
  double initial_cost = 0, final_cost = 0;
  int iterations = 0;
  double seconds = 0;
};

// Fits the model on `train` (frames at i / frame_rate_hz; classes from `table`, silence for gaps
// and unknown symbols, as the SDK plans). `initial_means` (C x D) starts the targets and is where
// the target prior pulls a class (the class Gaussians' means; classes without training frames
// keep them). Errors: no training frames, sizes that disagree.
// `start` (optional, same classes and dimensions) starts the fit from a model fitted before
// instead of from the means (the priors still pull towards the means and the initial timing).
Status train_dominance_model(const PhonemeClassTable& table, const Eigen::MatrixXd& initial_means,
                             const std::vector<TrajectoryUtterance>& train, const DominanceOptions& options,
                             DominanceModel* out, const DominanceModel* start = nullptr);

// Plans one utterance (F x D) with the model through the SDK's evaluation (dominance_segments,
// evaluate_dominance), the segments running to the later of the last phoneme's end and the last
// frame (the SDK plans to the last phoneme's end plus PlanOptions::tail_s and holds its last frame).
Status plan_with_dominance(const DominanceModel& model, const PhonemeClassTable& table,
                           const std::vector<TimedPhoneme>& phonemes, double frame_rate_hz, long frame_count,
                           Eigen::MatrixXd* y);

// Normalized RMSE (trajectory_rmse's units) of the model's plans against the fitted frames of
// `utts`; -1 on a planning error.
double dominance_rmse(const DominanceModel& model, const PhonemeClassTable& table,
                      const std::vector<TrajectoryUtterance>& utts, const Eigen::VectorXd& dim_scale);

}  // namespace facet::exporter
