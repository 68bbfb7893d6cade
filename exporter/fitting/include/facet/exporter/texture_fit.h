// facet/exporter/texture_fit.h — step 6b: the texture weights T of a frame (paper section 3,
// eq. 11, last two terms (I'_view - I_view)^2, with I' from eq. 3).
//
// In the shape-normalized layout (layout.h) eq. 3 is linear in T: the frame's layout image F_v is
// approximated by sum_i t_i P_{i,v} inside the mask. We minimize the masked squared error over
// both views subject to t_i >= 0 and sum t_i = 1 (a convex QP on the simplex, solved by
// accelerated projected gradient from the given start: the prototype nearest in Mahalanobis PDM
// distance, section 3). The N x N Gram matrix of the prototypes is computed once.
//
//   TextureBasis basis(layout_prototypes_per_view, layout_masks_per_view);
//   Eigen::VectorXd t;
//   double rms = basis.solve({frame_layout_v0, frame_layout_v1}, start, &t);
//
// Thread safety: a TextureBasis is immutable after construction; solve() may run concurrently.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Dense>
#include <opencv2/core.hpp>

namespace facet::exporter {

// Euclidean projection of v onto the probability simplex {t >= 0, sum t = 1}.
Eigen::VectorXd project_to_simplex(const Eigen::VectorXd& v);

// Minimizes t^T G t - 2 b^T t over the simplex by FISTA (accelerated projected gradient) from
// `start` (projected first), with step 1 / (2 lipschitz) for lipschitz >= the largest eigenvalue
// of G; stops after `iterations` steps, or once no weight moves by `tolerance` or more in a step.
Eigen::VectorXd minimize_on_simplex(const Eigen::MatrixXd& G, const Eigen::VectorXd& b, double lipschitz,
                                    const Eigen::VectorXd& start, int iterations, double tolerance);

class TextureBasis {
 public:
  TextureBasis() = default;
  // prototypes[view][i]: layout images (8-bit, 3 channels, all the same size per view);
  // masks[view]: 8-bit weights (255 = full weight). A view with no prototypes is not used.
  TextureBasis(const std::array<std::vector<cv::Mat>, 2>& prototypes,
               const std::array<cv::Mat, 2>& masks);
  int prototype_count() const { return n_; }
  // Minimizes the masked error; `frames[view]` like the prototypes (empty Mat: view unused for
  // this frame). Returns the RMS error per masked channel value (0-255 scale) at the optimum.
  double solve(const std::array<cv::Mat, 2>& frames, const Eigen::VectorXd& start,
               Eigen::VectorXd* t, int iterations = 300) const;
  // The blend sum_i t_i P_{i,view} as an 8-bit image (for the report's fitted-vs-observed figure).
  cv::Mat blend(int view, const Eigen::VectorXd& t) const;

 private:
  int n_ = 0;
  std::array<cv::Size, 2> size_{};
  std::array<Eigen::MatrixXf, 2> P_;       // per view: pixels*3 x N, each column pre-multiplied by sqrt(w)
  std::array<Eigen::VectorXf, 2> sqrt_w_;  // per view: pixels*3
  std::array<Eigen::MatrixXf, 2> raw_;     // per view: unweighted prototypes, pixels*3 x N
  std::array<Eigen::MatrixXd, 2> G_view_;  // N x N Gram per view
  Eigen::MatrixXd G_;                      // N x N Gram over both views
  std::array<double, 2> weight_sum_{};
  double lipschitz_ = 1.0;
};

}  // namespace facet::exporter
