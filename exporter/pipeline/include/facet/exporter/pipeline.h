// facet/exporter/pipeline.h — the whole export: corpus in, FACET_talking_head asset out (paper
// sections 1-5, one step per module, see docs/exporter.md).
//
//   ExportOptions opt;
//   opt.corpus_dir = "corpus";
//   opt.output_path = "subject.glb";
//   opt.report_dir = "report";                // optional
//   ExportReport report;
//   Status st = run_export(opt, &report);
//   if (!st.ok()) std::fprintf(stderr, "%s\n", st.to_string().c_str());
//
// Steps: corpus check -> calibration -> landmarks and reference frame -> head-motion normalization
// and texture space (PCA + Mahalanobis k-means) -> 3-D PDM -> layouts and shape-normalized
// prototypes -> fitting of every frame (parallel) -> trajectory model -> rigid part -> packing.
// Output is deterministic for a given corpus and options (independent of the thread count).
// Thread safety: run_export uses `threads` worker threads internally; one export at a time per
// output path.
#pragma once

#include <functional>
#include <string>

#include <opencv2/core.hpp>

#include "facet/exporter/report.h"
#include "facet/exporter/status.h"

namespace facet::exporter {

struct ExportOptions {
  std::string corpus_dir;
  std::string output_path;
  std::string report_dir;             // empty: no report written (the struct is still filled)
  int prototypes = 32;                // N (--prototypes)
  int hull_prototypes = 8;            // of them chosen for the reach of the blends, not by k-means (--hull-prototypes)
  int modes = 0;                      // K; 0 = auto (95 % variance) (--modes N|auto)
  int hold_out = 0;                   // last N utterances left out of training (--hold-out)
  // Refine the phoneme classes' means for the planner (TrajectoryOptions); false keeps the sample
  // means (--sample-means).
  bool refine_means = true;
  // The dominance trajectory model (FACET 1.3): kAuto fits it and keeps it where it plans the
  // validation utterances at least 1 % better than the class Gaussians; kOn keeps it whatever the
  // validation says (with no validation utterances, fitted at prior strength 1); kOff leaves it out
  // (--dominance auto|on|off).
  enum class Dominance { kAuto, kOn, kOff };
  Dominance dominance = Dominance::kAuto;
  // The texture by shape (FACET 1.4): kAuto builds it and keeps it where it lowers the planned
  // texture's RMSE on the validation utterances by at least 1 %; kOff leaves it out
  // (--shape-texture auto|off).
  enum class ShapeTexture { kAuto, kOff };
  ShapeTexture shape_texture = ShapeTexture::kAuto;
  // At most this many rounds of refining the prototype images for the blends (the reference
  // frame's kept as recorded; it stops earlier once a round gains less than 1 % texture RMS); 0
  // keeps every prototype as recorded, the paper's texture space (--prototype-rounds).
  int prototype_rounds = 8;
  // Memory for the refinement's copy of every fitted frame's layout texels (about 91 KB a frame
  // pair with 256 x 192 layouts); a corpus that needs more decodes its frames again every round
  // instead, with the same result (--texel-cache-mb).
  double texel_cache_mb = 1024;
  bool draco = false;                 // Draco-compress the rigid primitive (--draco)
  // With clean plates of both views (corpus plates/): the rigid part reaches out to the subject's
  // outline in the frontal view (hair, ears, neck) and the asset carries background frames, the
  // reference frames without what the head draws there, so that a head turned between the views
  // does not show its captured image a second time (--head-shell; docs/exporter-decisions.md).
  bool head_shell = false;
  int threads = 2;
  double variance_kept = 0.95;        // texture space and PDM
  int max_texture_components = 64;
  cv::Size layout_size{256, 192};
  cv::Size texture_grid{40, 28};      // PCA sample grid over the mouth box
  int texture_fit_step = 2;           // texture fit on every 2nd layout pixel
  uint32_t seed = 1;                  // k-means seeding
  bool check_corpus = true;           // run the corpus checker first and refuse on problems
  std::function<void(const std::string&)> progress;   // one line per event; may be empty
};

// Checks where the results go, before any work: the output is not a folder and its folder exists
// and takes new files; the report folder (if any) is a folder or can be made (it is made at the
// end). Creates nothing. Status step "options".
Status check_outputs(const ExportOptions& options);

// check_outputs, then the whole export. ExportReport::asset_written says whether the asset was
// written: a failure before the packing's write leaves `output_path` as it was; the steps after
// it (truth, report) may still fail with the asset written.
Status run_export(const ExportOptions& options, ExportReport* report);

}  // namespace facet::exporter
