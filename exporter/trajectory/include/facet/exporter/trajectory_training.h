// facet/exporter/trajectory_training.h — step 7b: the trajectory model of the paper's section 4
// (after Ezzat, Geiger & Poggio 2002): per phoneme class a Gaussian (mean, diagonal variance) over
// the parameter vector [S, T] of the fitted training frames, and the smoothness weight lambda
// trained on held-out utterances by minimizing the parameter RMSE of the planned trajectory
// against the fitted one.
//
// Two refinements over a single table-wide lambda and fixed classes (docs/exporter-decisions.md):
// - lambda acts on every dimension divided by its spread over the training frames (the cost is not
//   scale-invariant), with one lambda for the shape dimensions and one for the texture dimensions,
//   each chosen on the validation utterances; stored as per-dimension smoothness weights;
// - a symbol with enough training frames gets a class of its own (Ezzat et al. train one Gaussian
//   per phoneme), its table class staying the fallback for the rarer symbols.
//
// Planning uses the SDK's banded solver (facet::solve_trajectory_dimension, facet/plan.hpp) with
// the SDK's conventions (frame i at time i / rate, duration weight D_tt = 1 / sqrt(n_p), gaps are
// silence), so lambda is trained for exactly the planner that will use it.
//
//   std::vector<TrajectoryUtterance> train = ..., validation = ...;
//   TrajectoryModel model;
//   Status st = train_trajectory_model(table, train, validation, {}, &model);
//   // model.means, model.variances (C x D), model.smoothness, model.warnings
//
// Thread safety: pure functions.
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "facet/alignment.h"
#include "facet/exporter/phoneme_classes.h"
#include "facet/exporter/status.h"

namespace facet::exporter {

// One utterance: its alignment and the fitted parameters of its frames (F x D, frame i at time
// i / frame_rate_hz from the utterance's start).
struct TrajectoryUtterance {
  std::string id;
  std::vector<TimedPhoneme> phonemes;
  Eigen::MatrixXd parameters;
  double frame_rate_hz = 25;
};

struct TrajectoryOptions {
  uint32_t order = 2;                 // difference operator W (1 or 2)
  double variance_floor_fraction = 0.05;   // per-dimension floor, fraction of the global variance
  std::vector<double> lambda_grid;    // empty: 10^(-3 .. 3) in steps of 10^0.25
  // Dimensions [0, shape_dimensions) are the shape group, the rest the texture group, each with
  // its own lambda (in units of the dimension's training variance). 0: one group, one lambda on
  // the raw parameters (every smoothness weight 1).
  uint32_t shape_dimensions = 0;
  // A symbol with at least this many training frames gets its own class (0: the table as given).
  uint32_t min_symbol_frames = 0;
  std::vector<double> texture_lambda_grid;  // grouped: the texture group's grid (empty: lambda_grid)
  // Grouped: full covariances over the shape dimensions per class (planned jointly), shrunk
  // towards their diagonal by K / (n + K) for a class of n frames.
  bool full_shape_covariance = false;
  // Grouped: after lambda, the class means of the diagonal dimensions are refined so that the
  // planned trajectories of the training utterances come closest to their fitted ones (Ezzat et
  // al. refine the initial sample means by gradient descent on that error; the planned trajectory
  // is linear in the means, so here it is a regularized least-squares solve per dimension). The
  // regularizer pulls class c towards its sample mean with weight gamma * n_c (n_c its training
  // frames); gamma is the best of its group's grid on the validation utterances, infinity
  // (the sample means) always a candidate; the group's lambda is chosen again together with gamma
  // (within 4 steps of its lambda grid around the lambda found with the sample means). The texture group keeps each class's sum over its dimensions (1 for
  // texture weights). Joint (full-covariance) shape dimensions are not refined. Empty: no
  // refinement of that group.
  std::vector<double> shape_mean_gamma_grid, texture_mean_gamma_grid;
};

struct TrajectoryModel {
  PhonemeClassTable table;            // may have gained classes for unknown symbols
  Eigen::MatrixXd means;              // C x D
  Eigen::MatrixXd variances;          // C x D, > 0
  std::vector<long> class_frames;     // C, training frames per class
  double smoothness = 1;              // lambda
  Eigen::VectorXd smoothness_weights; // D: dimension d is planned with smoothness * weight (empty: 1)
  uint32_t shape_dimensions = 0;      // K of the covariances below
  std::vector<Eigen::MatrixXd> shape_covariances;  // C of K x K (empty: diagonal), diag = variances
  std::vector<Eigen::MatrixXd> shape_precisions;   // their inverses
  double shape_lambda = 0, texture_lambda = 0;  // the groups' lambdas (normalized units), if grouped
  // The refinement's gamma per group (infinity: the sample means kept) and the validation RMSE of
  // each group before and after it (normalized units).
  double shape_mean_gamma = std::numeric_limits<double>::infinity();
  double texture_mean_gamma = std::numeric_limits<double>::infinity();
  double shape_rmse_sample_means = 0, shape_rmse_refined = 0, texture_rmse_sample_means = 0, texture_rmse_refined = 0;
  uint32_t order = 2;
  // (lambda, validation RMSE) over the grid; grouped: the RMSE over all dimensions with both
  // groups at that lambda, and per group in the two curves below.
  std::vector<std::pair<double, double>> lambda_curve;
  std::vector<std::pair<double, double>> shape_lambda_curve, texture_lambda_curve;
  double validation_rmse = 0;         // at the chosen lambda(s) (normalized units, see below)
  std::vector<std::string> split_symbols;  // symbols that got a class of their own
  std::vector<std::string> warnings;  // named warnings: empty classes, unknown symbols
};

// Per-frame class indices of an utterance with F frames under the SDK's conventions, and the
// number of frames of the phoneme instance each frame belongs to (for D).
void frame_classes(const PhonemeClassTable& table, const std::vector<TimedPhoneme>& phonemes,
                   double frame_rate_hz, long frame_count, std::vector<int>* classes,
                   std::vector<int>* run_lengths);

// Plans one utterance's trajectory (F x D) from class Gaussians with lambda times the model's
// smoothness weights (SDK solver).
Status plan_with_model(const TrajectoryModel& model, const std::vector<TimedPhoneme>& phonemes,
                       double frame_rate_hz, long frame_count, double lambda, Eigen::MatrixXd* y);

// RMSE between planned and fitted parameters, each dimension divided by its global standard
// deviation `dim_scale` (so shape and texture weigh alike); raw RMSE if dim_scale is empty.
double trajectory_rmse(const Eigen::MatrixXd& planned, const Eigen::MatrixXd& fitted,
                       const Eigen::VectorXd& dim_scale);

// Per-dimension standard deviation of the frames of `utts` (D values, at least 1e-6): the scale
// of the normalized RMSE.
Eigen::VectorXd trajectory_spread(const std::vector<TrajectoryUtterance>& utts, Eigen::Index dimensions);

// Normalized RMSE (trajectory_rmse with dim_scale) of `plan`'s trajectories of `utts` against
// their fitted frames, each utterance weighted by its frames; -1 if a plan fails.
double utterances_rmse(const std::vector<TrajectoryUtterance>& utts, const Eigen::VectorXd& dim_scale,
                       const std::function<Status(const TrajectoryUtterance&, Eigen::MatrixXd*)>& plan);

// utterances_rmse of the model's plans at its own smoothness.
double planned_rmse(const TrajectoryModel& model, const std::vector<TrajectoryUtterance>& utts,
                    const Eigen::VectorXd& dim_scale);

// Trains the class Gaussians on `train` and lambda on `validation` (if empty, on `train`).
// Symbols outside the table get their own class (warning); classes without frames take their
// neighbour's Gaussian (warning naming both). Errors: no training frames, inconsistent D.
Status train_trajectory_model(const PhonemeClassTable& table,
                              const std::vector<TrajectoryUtterance>& train,
                              const std::vector<TrajectoryUtterance>& validation,
                              const TrajectoryOptions& options, TrajectoryModel* out);

}  // namespace facet::exporter
