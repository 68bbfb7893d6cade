// Step 4d — PCA of the 3-D shape vectors (paper section 2.2.1, eq. 4-8; section 2.2.2: "the
// eigenmatrix U = [u_1 ... u_Ns] (Ns = 11) was obtained with a 95% deviation").
#include "facet/exporter/pdm.h"

#include <algorithm>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "facet/exporter/texture_space.h"

namespace facet::exporter {

Eigen::VectorXd PointDistributionModel::reconstruct(const Eigen::VectorXd& s) const {
  return mean + modes * (s.array() * eigenvalues.array().sqrt()).matrix();
}

Eigen::VectorXd PointDistributionModel::project(const Eigen::VectorXd& V) const {
  return ((modes.transpose() * (V - mean)).array() / eigenvalues.array().sqrt()).matrix();
}

Status build_pdm(const std::vector<Eigen::VectorXd>& shapes, double variance_kept, int fixed_modes,
                 PointDistributionModel* out) {
  constexpr const char* kStep = "pdm";
  const int n = static_cast<int>(shapes.size());
  if (n < 2) return Status::error(kStep, "the PDM needs at least 2 prototype shapes");
  const Eigen::Index d = shapes[0].size();
  for (const auto& s : shapes)
    if (s.size() != d) return Status::error(kStep, "prototype shapes differ in size");
  if (fixed_modes > n - 1)
    return Status::error(kStep, "--modes " + std::to_string(fixed_modes) + " needs at least " +
                                    std::to_string(fixed_modes + 1) + " prototypes, have " +
                                    std::to_string(n));
  Eigen::MatrixXd X(n, d);
  for (int i = 0; i < n; ++i) X.row(i) = shapes[static_cast<size_t>(i)].transpose();
  const Eigen::VectorXd mean = X.colwise().mean().transpose();
  X.rowwise() -= mean.transpose();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(X, Eigen::ComputeThinV);
  const Eigen::VectorXd ev = svd.singularValues().array().square() / (n - 1);
  const double total = ev.sum();
  if (!(total > 0)) return Status::error(kStep, "the prototype shapes have no variance");
  int k = fixed_modes > 0 ? fixed_modes : components_for_variance(ev, variance_kept, n - 1);
  int positive = 0;
  for (Eigen::Index i = 0; i < ev.size(); ++i) positive += ev[i] > 1e-12 * ev[0];
  k = std::min(k, positive);
  if (k < 1) return Status::error(kStep, "no shape mode with positive variance");
  PointDistributionModel p;
  p.mean = mean;
  p.modes = svd.matrixV().leftCols(k);
  for (int c = 0; c < k; ++c) {   // deterministic sign
    Eigen::Index arg;
    p.modes.col(c).cwiseAbs().maxCoeff(&arg);
    if (p.modes(arg, c) < 0) p.modes.col(c) *= -1.0;
  }
  p.eigenvalues = ev.head(k);
  double acc = 0;
  for (Eigen::Index i = 0; i < ev.size(); ++i) {
    acc += ev[i];
    p.cumulative.push_back(acc / total);
  }
  p.coefficients.resize(n, k);
  for (int i = 0; i < n; ++i) p.coefficients.row(i) = p.project(shapes[static_cast<size_t>(i)]).transpose();
  *out = std::move(p);
  return Status::success();
}

double noise_eigenvalue_threshold(const std::vector<Eigen::VectorXd>& shapes) {
  const Eigen::Index n = static_cast<Eigen::Index>(shapes.size());
  if (n < 4) return 0;
  const Eigen::Index dims = shapes[0].size();
  for (const Eigen::VectorXd& v : shapes)
    if (v.size() != dims || dims == 0) return 0;
  Eigen::MatrixXd X(n, dims);
  for (Eigen::Index i = 0; i < n; ++i) X.row(i) = shapes[static_cast<size_t>(i)].transpose();
  X.rowwise() -= X.colwise().mean();
  // The N x N Gram matrix has the covariance's non-zero eigenvalues (at most N - 1 after centring).
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(X * X.transpose() / static_cast<double>(n - 1));
  const Eigen::Index r = std::min(n - 1, dims);
  std::vector<double> ev;
  for (Eigen::Index i = n - r; i < n; ++i) ev.push_back(std::max(0.0, es.eigenvalues()[i]));   // ascending: the r largest
  std::nth_element(ev.begin(), ev.begin() + static_cast<std::ptrdiff_t>(ev.size() / 2), ev.end());
  const double med = ev[ev.size() / 2];
  // The aspect ratio of the centred (N - 1) x 3L matrix, the smaller side over the larger.
  const double rows = static_cast<double>(n - 1), cols = static_cast<double>(dims);
  const double beta = std::min(rows, cols) / std::max(rows, cols);
  const double omega = 0.56 * beta * beta * beta - 0.95 * beta * beta + 1.82 * beta + 1.43;
  return omega * omega * med;
}

}  // namespace facet::exporter
