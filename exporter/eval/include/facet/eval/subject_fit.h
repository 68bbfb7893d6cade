// facet/eval/subject_fit.h — fitting the parameters of one corpus frame pair to a trained subject
// (.glb), so that facet-eval can score reconstruction alone and has the fitted trajectory of
// utterances the exporter never trained on.
//
// It is the exporter's own step 6 (paper section 3, eq. 10-11) rebuilt from what the asset stores:
// facet::exporter::ShapeFitter (Levenberg-Marquardt on the landmarks of both views, the PDM, the
// capture cameras with their distortion, the rigid landmarks of the rigid part) for S and the
// residual head pose, then facet::exporter::TextureBasis (masked least squares on the simplex over
// the asset's shape-normalized prototypes of both views, on every 2nd layout pixel as the exporter
// does) for T, started at the prototype nearest in Mahalanobis PDM distance.
//
//   SubjectFitter fitter;
//   std::string err;
//   if (!SubjectFitter::create(asset, avatar, &fitter, &err)) fail(err);
//   FrameFit fit;
//   fitter.fit(lm0, lm1, rgb0, rgb1, &fit, &err);
//   facet::Camera cam = posed_camera(avatar.capture_camera(0), fit.pose);
//
// Thread safety: after create() the fitter is immutable; fit() may run on several threads.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "facet/avatar.hpp"
#include "facet/exporter/camera_model.h"
#include "facet/exporter/corpus.h"
#include "facet/exporter/landmarks.h"
#include "facet/exporter/shape_fit.h"
#include "facet/format/asset.h"

namespace facet::eval {

struct FrameFit {
  std::array<double, 6> pose{};          // residual head motion: angle-axis (rad), translation (m)
  std::vector<float> parameters;         // K + N: S (standard deviations), T (sum 1)
  double landmark_rms_px = 0;            // reprojection RMS over both views' visible landmarks
  double texture_rms = 0;                // RMS of the texture fit, 0-255 scale, masked, both views
  std::array<double, 2> layout_psnr_db{};// per view: best blend of the prototypes vs the frame, in
                                         // the layout (what the texture space can reach at best)
};

class SubjectFitter {
 public:
  SubjectFitter();
  ~SubjectFitter();
  SubjectFitter(SubjectFitter&&) noexcept;
  SubjectFitter& operator=(SubjectFitter&&) noexcept;

  // Builds the fit model from the asset (read with facet::format) and its Avatar (for the decoded
  // prototypes and masks). False with *error for an asset the fitter cannot use.
  // `noise_px` is the corpus's landmark noise (landmark_noise_px below): the shape fit takes the
  // prior weight and Huber threshold the exporter took for it (exporter::fit_prior_weight_px,
  // fit_huber_px); 0: the fit's defaults.
  static bool create(const format::Asset& asset, const Avatar& avatar, SubjectFitter* out, std::string* error,
                     double noise_px = 0);

  // Fits one frame pair: landmarks of both views (corpus .pts, invisible points ignored) and the
  // frames as 8-bit RGB. False with *error (too few landmarks, a solver failure).
  bool fit(const exporter::FrameLandmarks& view0, const exporter::FrameLandmarks& view1,
           const cv::Mat& rgb0, const cv::Mat& rgb1, FrameFit* out, std::string* error) const;

  // The frame `rgb` of capture view `view` warped into that view's full-size layout through the
  // fitted mesh (what a perfect texture model would have to reproduce; diagnostics).
  cv::Mat frame_to_layout(uint32_t view, const FrameFit& fit, const cv::Mat& rgb) const;

  // The shape fit's model as built (its prior weight and Huber threshold, for the report).
  const exporter::ShapeFitModel& shape_model() const;

  // Capture pixels of the mesh vertices in `view` under a fitted pose and shape (diagnostics).
  std::vector<cv::Point2d> project_vertices(uint32_t view, const FrameFit& fit) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The camera `cam` with a rigid head motion folded in: for X' = R(pose) X + t(pose),
// Xc = R_cam X' + t_cam = (R_cam R(pose)) X + (R_cam t(pose) + t_cam).
Camera posed_camera(const Camera& cam, const std::array<double, 6>& pose);

// The landmarks' noise per view and axis (px) over `frames`, measured as the exporter measures it
// on its training frames (exporter::landmark_epipolar_medians, typical_epipolar_distance_px,
// landmark_noise_px), with the asset's capture cameras as the stereo rig; 0 if not measurable.
double landmark_noise_px(const format::Asset& asset, const std::vector<std::array<exporter::ViewLandmarks, 2>>& frames);

// A corpus landmark file as the fit takes it.
exporter::ViewLandmarks view_landmarks(const exporter::FrameLandmarks& lm);

// The same camera as the exporter's ModelCamera (intrinsics with distortion, model -> camera).
exporter::ModelCamera model_camera(const format::Camera& cam);

}  // namespace facet::eval
