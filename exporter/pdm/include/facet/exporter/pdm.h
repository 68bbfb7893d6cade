// facet/exporter/pdm.h — step 4d: the 3-D point distribution model of the paper's section 2.2
// (eq. 4-8): PCA of the aligned prototype shapes, keeping 95 % of the variance (paper: 11 modes).
//
//   PointDistributionModel pdm;
//   Status st = build_pdm(shapes, 0.95, 0, &pdm);     // shapes: 3L each, model space, metres
//   Eigen::VectorXd V = pdm.reconstruct(s);           // eq. (8), s in standard deviations
//
// Coefficients are in standard deviations (s_k = u_k^T (V - mean) / sqrt(lambda_k)), the unit of
// the asset's parameter vector and of the glTF morph weights. Thread safety: pure; the model is
// immutable plain data after build_pdm.
#pragma once

#include <vector>

#include <Eigen/Dense>

#include "facet/exporter/status.h"

namespace facet::exporter {

struct PointDistributionModel {
  Eigen::VectorXd mean;            // 3L, eq. (4) layout x1 y1 z1 x2 ...
  Eigen::MatrixXd modes;           // 3L x K, orthonormal columns u_k (eq. 5)
  Eigen::VectorXd eigenvalues;     // K, m^2, non-increasing, > 0
  std::vector<double> cumulative;  // cumulative variance fraction of all modes (for the report)
  Eigen::MatrixXd coefficients;    // N x K, the training shapes' coefficients (std devs)

  int vertex_count() const { return static_cast<int>(mean.size() / 3); }
  int mode_count() const { return static_cast<int>(eigenvalues.size()); }
  // Eq. (8): V = mean + sum_k s_k sqrt(lambda_k) u_k.
  Eigen::VectorXd reconstruct(const Eigen::VectorXd& s) const;
  // Eq. (6) in standard deviations.
  Eigen::VectorXd project(const Eigen::VectorXd& V) const;
  // Squared Mahalanobis distance between two coefficient vectors (they are whitened already).
  static double mahalanobis(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return (a - b).squaredNorm();
  }
};

// PCA of N shapes (each 3L). variance_kept in (0, 1]; fixed_modes > 0 forces the mode count
// (--modes N). Errors: fewer than 2 shapes, sizes differ, more modes requested than N - 1, no
// variance.
Status build_pdm(const std::vector<Eigen::VectorXd>& shapes, double variance_kept, int fixed_modes,
                 PointDistributionModel* out);

// The eigenvalue (m^2) below which a mode of the shapes' PCA is taken for noise: the optimal hard
// threshold of Gavish and Donoho (2014, "The optimal hard threshold for singular values is
// 4/sqrt(3)") for white noise of unknown level, omega(beta) times the median singular value of
// the centred N x 3L shape matrix, beta = min(N - 1, 3L) / max(N - 1, 3L) its aspect ratio, omega(beta)
// ~ 0.56 beta^3 - 0.95 beta^2 + 1.82 beta + 1.43; squared, for the covariance's eigenvalues.
// Landmarks noisier than the paper's hand-picked ones otherwise give as many modes as the 95 %
// rule finds room for (docs/exporter-decisions.md). 0 for fewer than 4 shapes or unequal sizes.
double noise_eigenvalue_threshold(const std::vector<Eigen::VectorXd>& shapes);

}  // namespace facet::exporter
