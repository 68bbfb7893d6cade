// facet/exporter/shape_fit.h — step 6a: fitting the 3-D PDM and the head pose of one frame pair to
// its landmarks in both views with Levenberg-Marquardt (paper section 3, eq. 10-11, first two
// terms: A (SU + V) / (SU + V)(3) - m_view1 and the same through R, T_t for view 2).
//
// The unknowns are the shape coefficients S (standard deviations) and a small head pose (the
// subject's residual motion, section 1.2) that moves the whole model: X' = R(r) X + t. Rigid
// landmarks sit at their reference positions; non-rigid ones follow the PDM. A weak Gaussian prior
// on S keeps unobserved modes at the mean; a Huber loss tolerates a few bad landmarks.
//
//   ShapeFitter fitter(model);
//   ShapeFit fit;
//   Status st = fitter.fit(frontal_lm, profile_lm, nullptr, &fit);
//   // fit.s: K coefficients; fit.rms_px: landmark reprojection RMS
//
// Thread safety: a ShapeFitter is immutable after construction; fit() may run concurrently.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Dense>

#include "facet/exporter/camera_model.h"
#include "facet/exporter/landmarks.h"
#include "facet/exporter/mesh_topology.h"
#include "facet/exporter/pdm.h"
#include "facet/exporter/status.h"

namespace facet::exporter {

// iBUG face-contour landmarks that are no stereo correspondence in a half-profile view: 0-7, 9-16
// (the chin tip 8 is on the symmetry plane and kept).
std::vector<int> default_view2_ignored_landmarks();

struct ShapeFitModel {
  std::array<ModelCamera, 2> cameras;
  PointDistributionModel pdm;                       // over the mesh vertices (3 x vertex count)
  MeshTopology topology;                            // which vertex is which landmark
  std::array<cv::Vec3d, kLandmarkCount> rigid_model{};  // model-space landmark positions (reference)
  std::vector<int> rigid_ids;                       // landmarks fitted at rigid_model positions
  // Landmarks never fitted in view 2 (the half-profile): by default the face contour 0-7, 9-16,
  // which a half-profile annotation puts on that view's silhouette (docs/exporter.md).
  std::vector<int> view2_ignored = default_view2_ignored_landmarks();
  double prior_weight = 0.1;                        // residual weight per standard deviation (px;
                                                    // the exporter: fit_prior_weight_px)
  double huber_px = 3.0;                            // the exporter: fit_huber_px
  int max_iterations = 50;
};

struct ShapeFit {
  std::array<double, 6> pose{};     // angle-axis (rad) and translation (m) of the head in model space
  Eigen::VectorXd s;                // K shape coefficients, standard deviations
  double rms_px = 0;                // landmark reprojection RMS over both views
  int observations = 0;             // landmark observations used
  int iterations = 0;
};

// The shape prior's weight for landmarks with Gaussian noise of `noise_px` per view and axis: the
// posterior's prior term weighs one standard deviation of a mode like `noise_px` of landmark
// residual, so that noisier landmarks lean more on the PDM (docs/exporter-decisions.md). Never
// below `floor_px` (ShapeFitModel's default, 0.1); `noise_px` <= 0 (not measured): the floor.
inline double fit_prior_weight_px(double floor_px, double noise_px) { return noise_px > floor_px ? noise_px : floor_px; }

// The Huber threshold on a landmark's 2-D residual for that noise: 3 sigma (beyond it lie about 1 %
// of the residuals of Gaussian noise), never below `floor_px` (ShapeFitModel's default, 3 px,
// which is 3 sigma of the synthetic subject's 0.7 px noise and more): noisier landmarks keep
// their weight instead of being treated as outliers.
inline double fit_huber_px(double floor_px, double noise_px) { return 3 * noise_px > floor_px ? 3 * noise_px : floor_px; }

class ShapeFitter {
 public:
  explicit ShapeFitter(ShapeFitModel model);
  const ShapeFitModel& model() const { return model_; }
  // Fits one frame pair. `init` (may be null) seeds pose and S. Errors: fewer than 6 usable
  // landmark observations, or a Ceres failure (reported with its message).
  Status fit(const ViewLandmarks& view0, const ViewLandmarks& view1, const ShapeFit* init,
             ShapeFit* out) const;
  // Model-space mesh vertices of coefficients s (eq. 8), before the pose.
  std::vector<cv::Vec3d> vertices(const Eigen::VectorXd& s) const;
  // Capture-pixel positions of the mesh vertices in `view` under pose and s (eq. 12-13 with the
  // capture camera).
  std::vector<cv::Point2d> project_vertices(int view, const std::array<double, 6>& pose,
                                            const Eigen::VectorXd& s) const;

 private:
  ShapeFitModel model_;
  std::vector<int> vertex_of_landmark_;   // 68 -> mesh vertex or -1
};

// Applies a pose (angle-axis + translation) to a model-space point.
cv::Vec3d apply_pose(const std::array<double, 6>& pose, const cv::Vec3d& X);

}  // namespace facet::exporter
