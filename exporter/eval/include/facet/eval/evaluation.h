// facet/eval/evaluation.h — facet-eval: how lifelike a trained subject is, measured against the
// ground truth of a synthetic corpus (issue 7, docs/quality.md).
//
// On the held-out utterances (the last `held_out` of the corpus, the ones `facet-export --hold-out
// N` left out of training) it
// - fits every frame pair to the subject (subject_fit.h) — the "fitted" trajectory and the pose;
// - plans each utterance from its alignment with the SDK (facet::plan_trajectory) and builds the
//   two baselines (trajectory_baselines.h);
// - synthesizes every frame of every variant (reconstruction = fitted parameters, planned, step
//   baseline, linear baseline) with facet::SynthesizeJob at view 1, view 2 and each novel yaw of
//   truth/, with the frame's fitted head pose, and scores PSNR / SSIM over the mouth region and the
//   whole face (regions from the true 2-D landmarks) and the mouth landmark error of the
//   synthesized shape against the true 2-D landmarks;
// - scores the trajectories (parameter RMSE against the fitted trajectory);
// - checks the targets of issue 7 and writes report.json and, with a figures folder, the strips.
//
//   EvalOptions opt;
//   opt.subject_path = "subject.glb"; opt.corpus_dir = "corpus"; opt.held_out = 3;
//   opt.json_path = "report.json"; opt.figures_dir = "figures";
//   EvalReport report;
//   std::string err;
//   if (!run_evaluation(opt, &report, &err)) std::fprintf(stderr, "%s\n", err.c_str());
//
// Thread safety: run_evaluation uses `threads` worker threads internally.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "facet/plan.hpp"

namespace facet::eval {

// The variants synthesized and scored, in report order. The first four are parameter trajectories
// synthesized by the SDK; the last two are references of the stage analysis drawn by
// layout_render.h with the fitted geometry: the true frames' own texture (warped into the layout
// through the fitted mesh and back: the ceiling of any texture model on this mesh) and the fitted
// prototype blend (the same parameters as the reconstruction, without the SDK's synthesis); both are
// painted over the SDK's reconstruction, so only the texels of the layout triangles differ.
enum class Variant : int {
  kReconstruction = 0,
  kPlanned = 1,
  kStepBaseline = 2,
  kLinearBaseline = 3,
  kTrueTexture = 4,
  kFittedBlendReference = 5,
};
constexpr int kTrajectoryVariantCount = 4;
constexpr int kVariantCount = 6;
// "reconstruction", "planned", "step_baseline", "linear_baseline", "true_texture_reference",
// "fitted_blend_reference".
const char* variant_name(Variant v);

struct EvalOptions {
  std::string subject_path;
  std::string corpus_dir;
  uint32_t held_out = 0;          // the last N utterances (>= 1)
  std::string json_path;          // empty: not written
  std::string figures_dir;        // empty: no figures (the strips, the close-ups, the trajectories)
  std::string markdown_path;      // empty: not written (docs/quality.md, see report_markdown)
  std::string markdown_image_dir = "images";   // the strips' folder as the markdown links it
  std::string command;            // the command line quoted in the markdown
  uint32_t threads = 2;
  uint32_t frame_step = 1;        // score every k-th frame of each utterance (trajectories use all)
  uint32_t strip_frames = 4;      // columns of each strip
  // --mirror: a yaw far on the side the capture views never saw (a novel view at a negative camera
  // yaw) is drawn as the mirror image of the captured side (SynthesizeJob::mirror_far_side, default
  // threshold). Default: as captured, as the SDK and the samples draw it by default.
  bool mirror_far_side = false;
  // --planner: which of the asset's trajectory models plans the "planned" variant (PlanOptions::
  // planner; default: as the SDK plans, the dominance model where the asset has one).
  Planner planner = Planner::kAuto;
  // --shape-texture off: the planned variant without the asset's texture by shape
  // (PlanOptions::shape_texture; default: as the SDK plans, with it where the asset has one).
  bool shape_texture = true;
  std::function<void(const std::string&)> progress;   // one line per event; may be empty
};

// Mean over the scored frames of one view or yaw and one variant.
struct ImageScores {
  double mouth_psnr_db = 0, mouth_ssim = 0;
  double face_psnr_db = 0, face_ssim = 0;
  double landmark_error_px = 0;   // mean distance, mouth landmarks 48-67
  // The inside of the mouth (the true inner lip polygon, within the mouth region), pooled over the
  // frames (closed mouths add nothing): its PSNR, and its share of the mouth region's squared
  // error.
  double cavity_psnr_db = 0, cavity_error_share = 0;
  // The mouth region's pixels that no layout triangle covers under the fitted geometry (filled
  // by the SDK from the rigid part or the background: 1 - mouth_layout_coverage of them), pooled
  // the same way; scored for the variants drawn with the fitted geometry (reconstruction, true
  // texture, fitted blend), NaN for the others.
  double outside_mesh_psnr_db = 0, outside_mesh_error_share = 0;
  uint32_t frames = 0;
};

struct TargetScores {
  std::string name;               // "view1", "view2", "yaw15", ...
  double yaw_deg = 0;             // camera yaw about the head (0 frontal)
  bool capture_view = false;
  ImageScores variants[kVariantCount];
  double layout_fit_psnr_db = -1; // capture views: best prototype blend vs frame in the layout
  // Fraction of the mouth region that the layout triangles of the views in use cover under the
  // fitted geometry; the rest the SDK fills from triangles outside the layouts, the rigid part or
  // the background.
  double mouth_layout_coverage = -1;
  // Share of the mouth region's pixels inside the mouth (pooled over the frames).
  double cavity_pixel_share = 0;
};

struct TrajectoryScores {
  double rmse = 0, shape_rmse = 0, texture_rmse = 0;
  // Mean over frames of 1 / sum_i t_i^2 (T clamped >= 0, renormalized): how many prototypes a frame
  // blends in effect (1 = one prototype; a class mean of many frames blends many, hence blurs).
  double effective_prototypes = 0;
};

struct UtteranceScores {
  std::string id;
  uint32_t frames = 0;
  TrajectoryScores variants[kVariantCount];   // reconstruction row is 0 by definition
};

struct TargetCheck {
  std::string name;               // what is asserted
  double value = 0, threshold = 0;
  bool met = false;
};

struct EvalReport {
  std::string subject, corpus;
  std::vector<std::string> held_out_ids;
  uint32_t frames = 0, scored_frames = 0;
  double fit_landmark_rms_median_px = 0, fit_texture_rms_median = 0;
  double truth_check_px = -1;     // mean |projected true landmark - .pts landmark|, capture views
  double landmark_noise_px = 0;   // the training frames' landmark noise, as the exporter measures it
  double fit_prior_weight_px = 0; // the fit's shape prior from it (exporter::fit_prior_weight_px)
  double fit_huber_px = 0;        // and its Huber threshold (exporter::fit_huber_px)
  uint32_t mesh_triangles = 0;    // non-rigid 3-D triangles of the subject
  uint32_t layout_triangles[2] = {0, 0};   // of them, in each view's layout
  bool mirror_far_side = false;   // EvalOptions::mirror_far_side of the run
  std::string planner;            // the model that planned: "dominance" or "gaussian"
  bool shape_texture = false;     // the planned texture drawn towards the rows nearest in shape (1.4)
  std::vector<TargetScores> targets;
  TrajectoryScores trajectory[kVariantCount];
  std::vector<UtteranceScores> utterances;
  std::vector<TargetCheck> checks;
  std::vector<std::string> strips;     // written figure files (relative to figures_dir)
  std::string trajectory_figure;       // the first held-out utterance's shape modes over time, or ""
  std::string closeup_figure;          // the first strip frame's lips at every view, magnified, or ""
  uint32_t closeup_frame = 0;          // its corpus frame
  std::vector<std::string> warnings;
  double seconds = 0;
  bool all_met() const;
};

bool run_evaluation(const EvalOptions& options, EvalReport* report, std::string* error);

// report.json text.
std::string report_json(const EvalReport& report);

// docs/quality.md: the method, the targets, the table per view and yaw with the baselines, the
// trajectory scores, where the quality goes, and the strips (`image_dir` is the strips' folder
// relative to the markdown file, e.g. "images"). `command` is the line that regenerates it.
std::string report_markdown(const EvalReport& report, const std::string& image_dir, const std::string& command);

// The targets applied to a report's scores (fills report->checks).
void check_targets(EvalReport* report);

}  // namespace facet::eval
