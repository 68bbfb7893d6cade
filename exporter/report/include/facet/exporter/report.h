// facet/exporter/report.h — the export report: every figure of a run (calibration RMS, components
// and modes kept with their variance, prototype frames, per-frame fitting residuals, trajectory
// error on held-out utterances, step times, peak memory) as report.json, plus PNG figures a person
// looks at (variance curves, prototype contact sheets, PDM modes at +-2 sigma, fitted vs observed).
//
//   ExportReport report;                    // filled by run_export()
//   Status st = write_report("out/report", report);
//
// Thread safety: ExportReport is plain data; write_report writes files in one directory.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "facet/exporter/status.h"

namespace facet::exporter {

struct StepTime {
  std::string step;
  double seconds = 0;
};

struct FrameFitRecord {
  uint32_t frame = 0;
  double landmark_rms_px = -1;     // -1: fitted from texture alone
  double texture_rms = 0;          // RMS error of the texture fit (0-255 scale, masked)
  bool texture_only = false;
  bool held_out = false;
};

struct UtteranceError {
  std::string id;
  uint32_t frames = 0;
  double planned_rmse = 0;         // normalized parameter RMSE, planned vs fitted (what the SDK plays)
  double gaussian_rmse = 0;        // the class Gaussians' plan (= planned_rmse without a dominance model)
  double step_baseline_rmse = 0;   // each phoneme's class mean held as a step
};

// The outer eye corners' distance a person's face can have, metres (adults: about 0.09).
constexpr double kMinEyeDistance_m = 0.03;
constexpr double kMaxEyeDistance_m = 0.3;

struct ExportReport {
  std::string corpus, output;
  bool asset_written = false;           // the asset is at `output` (steps after the packing may still fail)
  // Calibration.
  std::string calibration_source;       // "calibration.yml" or "chessboard"
  double calibration_rms_px = -1;       // as declared by the file or measured
  double chessboard_rms_px = -1;        // measured from the chessboard pairs, -1 if none
  int chessboard_pairs = 0;
  // Frames.
  uint32_t frame_count = 0, training_frames = 0, held_out_frames = 0;
  uint32_t utterances = 0, held_out_utterances = 0;
  uint32_t reference_frame = 0;
  // Texture space (section 2.1).
  int texture_components = 0;
  int texture_dimension = 0;
  std::vector<double> texture_cumulative;
  std::vector<uint32_t> prototype_frames;
  // PDM (section 2.2).
  int pdm_modes = 0;
  // The reference face's outer eye corners (landmarks 36, 45) apart, metres; 0 if not both
  // triangulated. The export refuses a face outside [kMinEyeDistance_m, kMaxEyeDistance_m].
  double outer_eye_distance_m = 0;
  int pdm_vertices = 0;
  std::vector<double> pdm_cumulative;
  std::vector<double> pdm_eigenvalues;
  int triangles_3d = 0;
  // Depth terms of the added mesh vertices (mesh_topology.h depth_groups), one per group, as
  // multiples of nose base minus nose tip and in mm; the two-view colour error per pixel of their
  // triangles before and after (0-255 per channel, squared, mean).
  std::vector<double> vertex_depth_multiples, vertex_depth_mm;
  double vertex_depth_error_before = -1, vertex_depth_error_after = -1;
  std::array<int, 2> triangles_visible{};
  // Pixels of each view's reference frame replaced by its clean plate (-1: no plate).
  std::array<int, 2> reference_lifted_px{-1, -1};
  double prototype_reprojection_rms_px = 0;
  int symmetry_filled_points = 0;
  int occluded_triangulated_points = 0;   // occluded in both views, triangulated from annotations
  int depth_estimated_points = 0;         // frontal only, depth of the nearest recovered landmark
  std::vector<int> view2_excluded_landmarks;   // no stereo correspondence in view 2 (epipolar gate)
  // Median over the landmarks of their median epipolar distance (px; -1: none measured) and the
  // stereo gate it gave (triangulation.h: epipolar_gate_for_noise).
  double epipolar_median_px = -1, epipolar_gate_px = 0;
  double landmark_noise_px = 0;   // from the median: / (0.6745 sqrt 2), per view and axis
  // The PDM's noise threshold on the eigenvalues (m^2; Gavish-Donoho) and how many modes lie
  // above it (-1: not measured, e.g. with --modes N).
  double pdm_noise_threshold_m2 = -1;
  int pdm_modes_above_noise = -1;
  // Ground truth (synthetic subjects).
  double landmark3d_median_mm = -1, landmark3d_p90_mm = -1, landmark3d_direct_median_mm = -1;
  int landmark3d_points = 0;
  // Fitting (section 3).
  std::vector<FrameFitRecord> fits;
  double fit_landmark_rms_median_px = 0;
  double fit_prior_weight_px = 0;      // the shape prior's weight per standard deviation
  double fit_huber_px = 0;             // the Huber threshold on a landmark's residual
  double fit_texture_rms_median = 0;
  // Prototype images refined for the blends (0 rounds: the recorded frames) and the texture RMS
  // median of the training frames under the recorded prototypes, before the refinement.
  int prototype_rounds = 0;
  double fit_texture_rms_median_recorded_prototypes = -1;
  // Trajectories (section 4).
  double smoothness = 0;
  uint32_t smoothness_order = 2;
  std::vector<std::pair<double, double>> lambda_curve;
  double shape_lambda = 0, texture_lambda = 0;   // per-group lambdas (variance units)
  std::vector<std::pair<double, double>> shape_lambda_curve, texture_lambda_curve;
  std::vector<std::string> split_symbols;        // symbols with a class of their own
  bool full_shape_covariance = false;            // the kept model plans the shape jointly
  double diagonal_validation_rmse = 0, full_covariance_validation_rmse = 0;
  // The refinement of the class means per group: gamma (infinity: the sample means kept) and the
  // group's validation RMSE with the sample means and with the refined ones (lambda chosen again).
  double shape_mean_gamma = std::numeric_limits<double>::infinity();
  double shape_validation_rmse_sample_means = 0, shape_validation_rmse_refined = 0;
  double texture_mean_gamma = std::numeric_limits<double>::infinity();
  double texture_validation_rmse_sample_means = 0, texture_validation_rmse_refined = 0;
  double validation_rmse = 0;
  // The dominance model (FACET 1.3): fitted on the training split and compared with the class
  // Gaussians on the validation split (same units); kept when it is at least 1 % lower.
  bool dominance_tried = false, dominance_kept = false;
  double dominance_validation_rmse = 0, gaussian_validation_rmse = 0;
  double dominance_prior_strength = 0;                          // the best of the grid
  std::vector<std::pair<double, double>> dominance_curve;       // (prior strength, validation RMSE)
  int dominance_iterations = 0;
  double dominance_seconds = 0;
  // The texture by shape (FACET 1.4): the planned texture's validation RMSE without it and with the
  // best (neighbours, blend) of the grid; kept when at least 1 % lower.
  bool shape_texture_tried = false, shape_texture_kept = false;
  int shape_texture_rows = 0, shape_texture_neighbours = 0;
  double shape_texture_blend = 1.0;
  double shape_texture_validation_rmse_plan = 0, shape_texture_validation_rmse = 0;
  double shape_texture_seconds = 0;
  std::vector<UtteranceError> held_out;
  int phoneme_classes = 0;
  // Run.
  std::vector<StepTime> times;
  double total_seconds = 0;
  long peak_rss_kb = 0;
  std::vector<std::string> warnings;
  std::map<std::string, cv::Mat> figures;   // name (without .png) -> BGR image
};

// Writes DIR/report.json and DIR/<figure>.png (creates DIR). Errors: the directory or a file
// cannot be written.
Status write_report(const std::string& dir, const ExportReport& report);

// The report as JSON text (what report.json holds).
std::string report_json(const ExportReport& report);

// Peak resident memory of this process so far (getrusage), kilobytes.
long peak_rss_kb();

// Figure helpers (BGR images).
cv::Mat plot_cumulative_variance(const std::vector<std::pair<std::string, std::vector<double>>>& curves,
                                 const std::vector<int>& kept, double threshold);
cv::Mat contact_sheet(const std::vector<cv::Mat>& tiles, int columns, const std::vector<std::string>& labels);

}  // namespace facet::exporter
