// Step 3 — texture space (paper section 2.1): PCA of the masked, normalized frontal frames at
// 95 % variance ("14 principle basis vectors ... with a deviation of 95%"), k-means in PCA space
// with the Mahalanobis metric of eq. (1), nearest frame per centre, plus the reference image I_1.
#include "facet/exporter/texture_space.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "facet/exporter/texture_fit.h"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

namespace facet::exporter {
namespace {

constexpr const char* kStep = "texture_space";
constexpr int kChunkRows = 128;
constexpr int kCurveLength = 64;
// Up to this dimension the covariance is decomposed exactly; above it, randomized subspace
// iteration with this many extra passes finds the leading components.
constexpr int kExactEigenDim = 400;
constexpr int kSubspacePasses = 4;

// Uniform double in [0, 1) from a 32-bit Mersenne twister, independent of the library's
// distribution implementation (so results are the same with any standard library).
double uniform01(std::mt19937& rng) { return rng() / 4294967296.0; }

}  // namespace

int components_for_variance(const Eigen::VectorXd& ev, double variance_kept, int max_components) {
  double total = 0;
  int positive = 0;
  for (Eigen::Index i = 0; i < ev.size(); ++i)
    if (ev[i] > 0) {
      total += ev[i];
      ++positive;
    }
  if (positive == 0 || total <= 0) return 0;
  double acc = 0;
  int k = 0;
  while (k < positive) {
    acc += ev[k];
    ++k;
    if (acc >= variance_kept * total - 1e-12 * total) break;
  }
  return std::max(1, std::min({k, max_components, positive}));
}

StreamingPca::StreamingPca(int dim)
    : dim_(dim),
      shift_(Eigen::VectorXd::Zero(dim)),
      sum_(Eigen::VectorXd::Zero(dim)),
      scatter_(Eigen::MatrixXd::Zero(dim, dim)),
      chunk_(kChunkRows, dim) {
  spill_ = std::tmpfile();
  spill_failed_ = spill_ == nullptr;
}

StreamingPca::~StreamingPca() {
  if (spill_) std::fclose(spill_);
}

Status StreamingPca::add(const float* x) {
  if (spill_failed_) return Status::error(kStep, "cannot create the temporary spill file");
  if (count_ == 0)
    for (int i = 0; i < dim_; ++i) shift_[i] = x[i];
  for (int i = 0; i < dim_; ++i) chunk_(chunk_rows_, i) = x[i] - shift_[i];
  ++chunk_rows_;
  ++count_;
  if (std::fwrite(x, sizeof(float), static_cast<size_t>(dim_), spill_) != static_cast<size_t>(dim_)) {
    spill_failed_ = true;
    return Status::error(kStep, "writing the temporary spill file failed (disk full?)");
  }
  if (chunk_rows_ == kChunkRows) flush();
  return Status::success();
}

void StreamingPca::flush() {
  if (chunk_rows_ == 0) return;
  const auto rows = chunk_.topRows(chunk_rows_);
  sum_ += rows.colwise().sum().transpose();
  scatter_.selfadjointView<Eigen::Lower>().rankUpdate(rows.transpose());
  chunk_rows_ = 0;
}

Status StreamingPca::finish(double variance_kept, int max_components, PcaModel* out) {
  return finish_impl(variance_kept, max_components, 0, out);
}

Status StreamingPca::finish_fixed(int fixed_components, PcaModel* out) {
  return finish_impl(1.0, fixed_components, fixed_components, out);
}

Status StreamingPca::finish_impl(double variance_kept, int max_components, int fixed,
                                 PcaModel* out) {
  flush();
  if (count_ < 2) return Status::error(kStep, "PCA needs at least 2 frames, got " + std::to_string(count_));
  const double n = static_cast<double>(count_);
  const Eigen::VectorXd m = sum_ / n;
  Eigen::MatrixXd cov = scatter_.selfadjointView<Eigen::Lower>();
  cov = (cov - n * m * m.transpose()) / (n - 1);
  const double total = std::max(0.0, cov.trace());
  // The leading eigenpairs: exactly for a small dimension, else by randomized subspace iteration
  // (Halko, Martinsson & Tropp 2011) on the d x d covariance — O(d^2 l) per pass instead of the
  // O(d^3) of a full decomposition, with the total variance exact from the trace.
  const int want = fixed > 0 ? fixed : max_components;
  Eigen::VectorXd ev;
  Eigen::MatrixXd vecs;
  const int d = dim_;
  const int l = std::min(d, want + 16);
  if (d <= kExactEigenDim || l >= d / 2) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(cov);
    if (es.info() != Eigen::Success) return Status::error(kStep, "eigen-decomposition failed");
    ev = es.eigenvalues().reverse();
    vecs = es.eigenvectors().rowwise().reverse();
  } else {
    std::mt19937 rng(12345);
    Eigen::MatrixXd omega(d, l);
    for (Eigen::Index j = 0; j < omega.cols(); ++j)
      for (Eigen::Index i = 0; i < omega.rows(); ++i) omega(i, j) = uniform01(rng) - 0.5;
    Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(cov * omega).householderQ() *
                        Eigen::MatrixXd::Identity(d, l);
    for (int pass = 0; pass < kSubspacePasses; ++pass)
      Q = Eigen::HouseholderQR<Eigen::MatrixXd>(cov * Q).householderQ() * Eigen::MatrixXd::Identity(d, l);
    const Eigen::MatrixXd B = Q.transpose() * cov * Q;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (B + B.transpose()));
    if (es.info() != Eigen::Success) return Status::error(kStep, "eigen-decomposition failed");
    ev = es.eigenvalues().reverse();
    vecs = Q * es.eigenvectors().rowwise().reverse();
  }
  int k = 0;
  if (fixed > 0) {
    k = fixed;
  } else if (total > 0) {
    double acc = 0;
    while (k < ev.size()) {
      acc += std::max(0.0, ev[k]);
      ++k;
      if (acc >= variance_kept * total - 1e-12 * total) break;
    }
    k = std::max(1, std::min(k, max_components));
  }
  int positive = 0;
  for (Eigen::Index i = 0; i < ev.size(); ++i) positive += ev[i] > 1e-12 * std::max(1.0, ev[0]);
  k = std::min(k, positive);
  if (k < 1) return Status::error(kStep, "the frames have no texture variance (all identical?)");
  PcaModel model;
  model.mean = shift_ + m;
  model.basis = vecs.leftCols(k);
  // Fix each component's sign (largest |entry| positive) so the output is deterministic.
  for (int c = 0; c < k; ++c) {
    Eigen::Index arg;
    model.basis.col(c).cwiseAbs().maxCoeff(&arg);
    if (model.basis(arg, c) < 0) model.basis.col(c) *= -1.0;
  }
  model.eigenvalues = ev.head(k);
  model.total_variance = total;
  double acc = 0;
  for (int i = 0; i < std::min<int>(kCurveLength, static_cast<int>(ev.size())); ++i) {
    acc += std::max(0.0, ev[i]);
    model.cumulative.push_back(model.total_variance > 0 ? acc / model.total_variance : 0.0);
  }
  model.sample_count = count_;
  *out = std::move(model);
  return Status::success();
}

Status StreamingPca::project_all(const PcaModel& model, Eigen::MatrixXd* coordinates) const {
  if (spill_failed_ || !spill_) return Status::error(kStep, "the spill file is unavailable");
  if (model.dim() != dim_) return Status::error(kStep, "PCA model dimension mismatch");
  std::fflush(spill_);
  std::rewind(spill_);
  coordinates->resize(count_, model.components());
  std::vector<float> buf(static_cast<size_t>(dim_) * kChunkRows);
  Eigen::MatrixXd block(dim_, kChunkRows);
  long done = 0;
  while (done < count_) {
    const long rows = std::min<long>(kChunkRows, count_ - done);
    const size_t want = static_cast<size_t>(rows) * static_cast<size_t>(dim_);
    if (std::fread(buf.data(), sizeof(float), want, spill_) != want)
      return Status::error(kStep, "reading the temporary spill file failed");
    for (long r = 0; r < rows; ++r)
      for (int i = 0; i < dim_; ++i)
        block(i, r) = buf[static_cast<size_t>(r) * static_cast<size_t>(dim_) + static_cast<size_t>(i)] -
                      model.mean[i];
    coordinates->middleRows(done, rows) =
        (model.basis.transpose() * block.leftCols(rows)).transpose();
    done += rows;
  }
  return Status::success();
}

double mahalanobis_distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                            const Eigen::VectorXd& eigenvalues) {
  return ((a - b).array().square() / eigenvalues.array()).sum();
}

KMeansResult mahalanobis_kmeans(const Eigen::MatrixXd& points, const Eigen::VectorXd& eigenvalues,
                                int k, int max_iterations, uint32_t seed) {
  const Eigen::Index n = points.rows();
  // Whitening turns eq. (1) into the squared Euclidean distance.
  const Eigen::RowVectorXd inv_sd = eigenvalues.array().rsqrt().matrix().transpose();
  const Eigen::MatrixXd z = points.array().rowwise() * inv_sd.array();
  std::mt19937 rng(seed);
  Eigen::MatrixXd c(k, points.cols());
  // k-means++ seeding.
  Eigen::VectorXd d2 = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  Eigen::Index first = static_cast<Eigen::Index>(uniform01(rng) * static_cast<double>(n));
  c.row(0) = z.row(std::min(first, n - 1));
  for (int j = 1; j < k; ++j) {
    d2 = d2.cwiseMin((z.rowwise() - c.row(j - 1)).rowwise().squaredNorm());
    const double total = d2.sum();
    Eigen::Index pick = 0;
    if (total > 0) {
      double r = uniform01(rng) * total;
      for (pick = 0; pick < n - 1; ++pick) {
        r -= d2[pick];
        if (r < 0) break;
      }
    }
    c.row(j) = z.row(pick);
  }
  KMeansResult res;
  res.assignment.assign(static_cast<size_t>(n), -1);
  for (int it = 0; it < max_iterations; ++it) {
    bool changed = false;
    Eigen::VectorXd best_d(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Index arg;
      best_d[i] = (c.rowwise() - z.row(i)).rowwise().squaredNorm().minCoeff(&arg);
      if (res.assignment[static_cast<size_t>(i)] != static_cast<int>(arg)) {
        res.assignment[static_cast<size_t>(i)] = static_cast<int>(arg);
        changed = true;
      }
    }
    res.iterations = it + 1;
    if (!changed && it > 0) break;
    Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(k, points.cols());
    std::vector<int> counts(static_cast<size_t>(k), 0);
    for (Eigen::Index i = 0; i < n; ++i) {
      const int a = res.assignment[static_cast<size_t>(i)];
      sums.row(a) += z.row(i);
      ++counts[static_cast<size_t>(a)];
    }
    for (int j = 0; j < k; ++j) {
      if (counts[static_cast<size_t>(j)] > 0) {
        c.row(j) = sums.row(j) / counts[static_cast<size_t>(j)];
      } else {
        // An empty cluster takes the point farthest from its centre.
        Eigen::Index far;
        best_d.maxCoeff(&far);
        c.row(j) = z.row(far);
        best_d[far] = 0;
      }
    }
  }
  res.inertia = 0;
  for (Eigen::Index i = 0; i < n; ++i)
    res.inertia += (z.row(i) - c.row(res.assignment[static_cast<size_t>(i)])).squaredNorm();
  res.centres = c.array().rowwise() / inv_sd.array();
  return res;
}

double simplex_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, double lipschitz, const Eigen::VectorXd& z) {
  const Eigen::Index m = A.cols();
  const Eigen::VectorXd w = minimize_on_simplex(G, A.transpose() * z, lipschitz,
                                                Eigen::VectorXd::Constant(m, 1.0 / static_cast<double>(m)), 80, 0.0);
  return (A * w - z).squaredNorm();
}

Status select_prototypes(const Eigen::MatrixXd& points, const Eigen::VectorXd& eigenvalues,
                         int reference_row, int prototype_count, uint32_t seed,
                         std::vector<int>* rows, KMeansResult* clustering,
                         const std::vector<uint8_t>* eligible, int hull_count) {
  const long n = static_cast<long>(points.rows());
  auto ok_row = [eligible](long i) { return !eligible || (*eligible)[static_cast<size_t>(i)] != 0; };
  long n_eligible = 0;
  for (long i = 0; i < n; ++i) n_eligible += ok_row(i);
  if (prototype_count < 1)
    return Status::error(kStep, "--prototypes must be at least 1");
  if (prototype_count > n_eligible)
    return Status::error(kStep, "too few frames: " + std::to_string(n_eligible) +
                                    " usable training frames (with landmarks in both views) for " +
                                    std::to_string(prototype_count) + " prototypes");
  if (reference_row < 0 || reference_row >= n || !ok_row(reference_row))
    return Status::error(kStep, "reference frame row out of range or not usable");
  rows->clear();
  rows->push_back(reference_row);
  if (prototype_count == 1) return Status::success();
  if (hull_count < 0 || hull_count > prototype_count - 1)
    return Status::error(kStep, "the hull prototypes must number from 0 to the prototypes less one");
  const int centre_count = prototype_count - 1 - hull_count;
  KMeansResult km;
  if (centre_count > 0) km = mahalanobis_kmeans(points, eigenvalues, centre_count, 100, seed);
  std::vector<uint8_t> taken(static_cast<size_t>(n), 0);
  for (long i = 0; i < n; ++i) taken[static_cast<size_t>(i)] = ok_row(i) ? 0 : 1;
  taken[static_cast<size_t>(reference_row)] = 1;
  for (int j = 0; j < centre_count; ++j) {
    double best = std::numeric_limits<double>::infinity();
    long arg = -1;
    const Eigen::VectorXd centre = km.centres.row(j).transpose();
    for (long i = 0; i < n; ++i) {
      if (taken[static_cast<size_t>(i)]) continue;
      const double d = mahalanobis_distance(points.row(i).transpose(), centre, eigenvalues);
      if (d < best) {
        best = d;
        arg = i;
      }
    }
    taken[static_cast<size_t>(arg)] = 1;
    rows->push_back(static_cast<int>(arg));
  }
  // Hull prototypes: each the frame that the best convex blend of the prototypes so far
  // represents worst (whitened squared residual), so the blend's reach grows towards the extremes.
  const Eigen::RowVectorXd inv_sd = eigenvalues.array().rsqrt().matrix().transpose();
  const Eigen::MatrixXd z = points.array().rowwise() * inv_sd.array();
  while (static_cast<int>(rows->size()) < prototype_count) {
    const Eigen::Index m = static_cast<Eigen::Index>(rows->size());
    Eigen::MatrixXd A(z.cols(), m);
    for (Eigen::Index j = 0; j < m; ++j) A.col(j) = z.row((*rows)[static_cast<size_t>(j)]).transpose();
    const Eigen::MatrixXd G = A.transpose() * A;
    const double lipschitz = std::max(1e-12, G.norm());
    double worst = -1;
    long arg = -1;
    for (long i = 0; i < n; ++i) {
      if (taken[static_cast<size_t>(i)]) continue;
      const double r = simplex_residual(A, G, lipschitz, z.row(i).transpose());
      if (r > worst) worst = r, arg = i;
    }
    taken[static_cast<size_t>(arg)] = 1;
    rows->push_back(static_cast<int>(arg));
  }
  if (clustering) *clustering = std::move(km);
  return Status::success();
}

}  // namespace facet::exporter
