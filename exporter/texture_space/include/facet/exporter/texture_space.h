// facet/exporter/texture_space.h — step 3: the texture space of the paper's section 2.1.
//
// PCA of the masked, head-motion-normalized frontal frames keeping 95 % of the variance, then
// k-means in PCA space with the Mahalanobis metric of eq. (1); the frame nearest each centre
// becomes a prototype, with the reference frame as prototype I_1.
//
// Memory stays bounded whatever the corpus length: StreamingPca keeps only the mean and the d x d
// scatter of the (small, downsampled) sample vectors, and spills each vector to an anonymous
// temporary file for the projection pass; the PCA coordinates (n x k, k ~ 15) are all that is
// held per frame.
//
//   StreamingPca pca(dim);
//   for (each frame) pca.add(sample.data());               // pass 1, streamed
//   PcaModel model;
//   Status st = pca.finish(0.95, 64, &model);               // eigen-decomposition of the scatter
//   Eigen::MatrixXd P = pca.project_all(model);             // pass 2 from the spill file
//   std::vector<int> protos = select_prototypes(P, model.eigenvalues, reference, 32, 1);
//
// Thread safety: StreamingPca is single-threaded; the free functions are pure.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <vector>

#include <Eigen/Dense>

#include "facet/exporter/status.h"

namespace facet::exporter {

// The result of a PCA: x ~ mean + basis * p.
struct PcaModel {
  Eigen::VectorXd mean;             // d
  Eigen::MatrixXd basis;            // d x k, orthonormal columns, by decreasing eigenvalue
  Eigen::VectorXd eigenvalues;      // k, variances of the components (> 0)
  std::vector<double> cumulative;   // fraction of the total variance kept by the first 1, 2, ...
                                    // components (up to 64 entries, for the variance curve)
  double total_variance = 0;
  long sample_count = 0;

  int dim() const { return static_cast<int>(mean.size()); }
  int components() const { return static_cast<int>(eigenvalues.size()); }
  Eigen::VectorXd project(const Eigen::VectorXd& x) const { return basis.transpose() * (x - mean); }
};

// Chooses the component count: the smallest k whose cumulative variance fraction reaches
// `variance_kept`, clamped to [1, max_components] and to the number of positive eigenvalues.
int components_for_variance(const Eigen::VectorXd& eigenvalues_desc, double variance_kept,
                            int max_components);

// Streamed PCA over d-dimensional vectors.
class StreamingPca {
 public:
  explicit StreamingPca(int dim);
  ~StreamingPca();
  StreamingPca(const StreamingPca&) = delete;
  StreamingPca& operator=(const StreamingPca&) = delete;

  // Adds one vector of dim() floats. Buffers chunks of 128 and folds them into the scatter.
  Status add(const float* x);
  long count() const { return count_; }
  int dim() const { return dim_; }

  // Eigen-decomposes the scatter. variance_kept in (0, 1]; max_components >= 1. Errors: fewer
  // than 2 vectors, no variance.
  Status finish(double variance_kept, int max_components, PcaModel* out);
  // `fixed_components` > 0 forces that many components instead of the variance rule.
  Status finish_fixed(int fixed_components, PcaModel* out);

  // Pass 2: the PCA coordinates of every added vector, in order (count() x k).
  Status project_all(const PcaModel& model, Eigen::MatrixXd* coordinates) const;

 private:
  void flush();
  Status finish_impl(double variance_kept, int max_components, int fixed, PcaModel* out);
  int dim_;
  long count_ = 0;
  Eigen::VectorXd shift_;           // the first vector: accumulate around it for stability
  Eigen::VectorXd sum_;             // sum of (x - shift)
  Eigen::MatrixXd scatter_;         // sum of (x - shift)(x - shift)^T
  Eigen::MatrixXd chunk_;           // pending rows
  int chunk_rows_ = 0;
  std::FILE* spill_ = nullptr;      // anonymous temporary file with every vector (float32)
  bool spill_failed_ = false;
};

// Eq. (1): d(p_m, p_n) = (p_m - p_n)^T Sigma^-1 (p_m - p_n) with Sigma = diag(eigenvalues) the
// PCA covariance. Contract: sizes agree, eigenvalues > 0.
double mahalanobis_distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                            const Eigen::VectorXd& eigenvalues);

struct KMeansResult {
  Eigen::MatrixXd centres;          // k x dims, in the input coordinates
  std::vector<int> assignment;      // n, cluster of each point
  double inertia = 0;               // sum of Mahalanobis distances to the assigned centres
  int iterations = 0;
};

// k-means (k-means++ seeding from `seed`, then Lloyd) under the Mahalanobis metric of eq. (1):
// points (n x dims) are whitened by the eigenvalues, clustered in Euclidean space, and the centres
// mapped back. Deterministic for given inputs. Contract: 1 <= k <= n.
KMeansResult mahalanobis_kmeans(const Eigen::MatrixXd& points, const Eigen::VectorXd& eigenvalues,
                                int k, int max_iterations, uint32_t seed);

// Section 2.1: the reference frame first, then for each of the prototype_count - 1 - hull_count
// k-means centres the nearest (Mahalanobis) frame not chosen yet ("when an image's clustering
// center did not overlap any image, the nearest image was chosen"), then hull_count frames chosen
// one at a time as the frame that the best convex blend (weights >= 0 summing to 1, as the texture
// weights are) of the prototypes chosen so far represents worst in the whitened space. The k-means
// medoids lie inside the cloud of frames, so blends of them alone cannot reach its extremes (the
// widest-open or most-spread mouths); hull_count = 0 is the paper's selection. Returns row indices
// into `points`. Only rows with eligible[row] != 0 can become prototypes (all rows if `eligible`
// is null; e.g. frames that have landmarks in both views). Errors: prototype_count < 1 or more
// than the eligible rows, reference out of range or not eligible, hull_count outside
// [0, prototype_count - 1].
Status select_prototypes(const Eigen::MatrixXd& points, const Eigen::VectorXd& eigenvalues,
                         int reference_row, int prototype_count, uint32_t seed,
                         std::vector<int>* rows, KMeansResult* clustering = nullptr,
                         const std::vector<uint8_t>* eligible = nullptr, int hull_count = 0);

// Squared distance from z to the convex hull of the columns of A (G = A^T A, lipschitz >= the
// largest eigenvalue of G), by 80 FISTA steps on the simplex.
double simplex_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, double lipschitz, const Eigen::VectorXd& z);

}  // namespace facet::exporter
