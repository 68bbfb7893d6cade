// Step 3 (texture space): streamed PCA, eq. (1) and Mahalanobis k-means on made-up sets with known
// answers.
#include "facet/exporter/texture_space.h"

#include <random>
#include <set>

#include <gtest/gtest.h>

namespace fe = facet::exporter;

TEST(TextureSpace, MahalanobisDistanceDividesByEigenvalues) {
  Eigen::VectorXd a(2), b(2), ev(2);
  a << 3, 1;
  b << 1, 2;
  ev << 4, 0.25;
  // (2^2)/4 + (1^2)/0.25 = 1 + 4
  EXPECT_DOUBLE_EQ(fe::mahalanobis_distance(a, b, ev), 5.0);
}

TEST(TextureSpace, ComponentsForVariance) {
  Eigen::VectorXd ev(5);
  ev << 50, 30, 15, 4, 1;   // cumulative 0.5 0.8 0.95 0.99 1
  EXPECT_EQ(fe::components_for_variance(ev, 0.95, 64), 3);
  EXPECT_EQ(fe::components_for_variance(ev, 0.96, 64), 4);
  EXPECT_EQ(fe::components_for_variance(ev, 0.95, 2), 2);
  EXPECT_EQ(fe::components_for_variance(ev, 0.5, 64), 1);
}

TEST(TextureSpace, StreamedPcaRecoversKnownSubspace) {
  const int d = 40, n = 1000;
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  // Three orthonormal directions with standard deviations 5, 3, 1 plus isotropic noise 0.05.
  Eigen::MatrixXd dirs = Eigen::MatrixXd::Zero(d, 3);
  for (int i = 0; i < d; ++i) {
    dirs(i, 0) = std::sin(0.3 * i + 0.1);
    dirs(i, 1) = std::cos(0.7 * i);
    dirs(i, 2) = (i % 5) - 2.0;
  }
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(dirs);
  const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(d, 3);
  Eigen::VectorXd mean(d);
  for (int i = 0; i < d; ++i) mean[i] = 100 + i;
  fe::StreamingPca pca(d);
  Eigen::MatrixXd truth_coords(n, 3);
  std::vector<float> x(d);
  for (int s = 0; s < n; ++s) {
    Eigen::Vector3d c(5 * g(rng), 3 * g(rng), 1 * g(rng));
    truth_coords.row(s) = c.transpose();
    Eigen::VectorXd v = mean + Q * c;
    for (int i = 0; i < d; ++i) x[static_cast<size_t>(i)] = static_cast<float>(v[i] + 0.05 * g(rng));
    ASSERT_TRUE(pca.add(x.data()).ok());
  }
  fe::PcaModel model;
  ASSERT_TRUE(pca.finish(0.95, 64, &model).ok());
  // 25 + 9 = 34 of 35.1 total is 96.9 %: two components reach 95 %.
  EXPECT_EQ(model.components(), 2);
  EXPECT_NEAR(model.eigenvalues[0], 25.0, 2.5);
  EXPECT_NEAR(model.eigenvalues[1], 9.0, 1.0);
  EXPECT_NEAR((model.mean - mean).norm(), 0.0, 0.5);
  EXPECT_GT(std::abs(model.basis.col(0).dot(Q.col(0))), 0.99);
  EXPECT_GT(std::abs(model.basis.col(1).dot(Q.col(1))), 0.99);
  Eigen::MatrixXd coords;
  ASSERT_TRUE(pca.project_all(model, &coords).ok());
  ASSERT_EQ(coords.rows(), n);
  // The projections equal the true coordinates up to the sign of each component.
  const double sign = model.basis.col(0).dot(Q.col(0)) > 0 ? 1.0 : -1.0;
  EXPECT_NEAR((coords.col(0) - sign * truth_coords.col(0)).cwiseAbs().maxCoeff(), 0.0, 0.6);
}

TEST(TextureSpace, MahalanobisKMeansFindsAnisotropicClusters) {
  // Four clusters laid out along both axes; axis 0 has a 100x larger variance, so in Euclidean
  // terms axis 1 would be ignored, but eq. (1) weighs both.
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  const double cx[4] = {-20, 20, -20, 20}, cy[4] = {-2, -2, 2, 2};
  const int per = 50;
  Eigen::MatrixXd pts(4 * per, 2);
  for (int c = 0; c < 4; ++c)
    for (int i = 0; i < per; ++i) pts.row(c * per + i) << cx[c] + 2.0 * g(rng), cy[c] + 0.2 * g(rng);
  Eigen::VectorXd ev(2);
  ev << 400, 4;
  fe::KMeansResult km = fe::mahalanobis_kmeans(pts, ev, 4, 100, 1);
  for (int c = 0; c < 4; ++c) {
    std::set<int> labels;
    for (int i = 0; i < per; ++i) labels.insert(km.assignment[static_cast<size_t>(c * per + i)]);
    EXPECT_EQ(labels.size(), 1u) << "cluster " << c << " was split";
  }
  std::set<int> all(km.assignment.begin(), km.assignment.end());
  EXPECT_EQ(all.size(), 4u);
  // Deterministic for a seed.
  fe::KMeansResult again = fe::mahalanobis_kmeans(pts, ev, 4, 100, 1);
  EXPECT_EQ(km.assignment, again.assignment);

  std::vector<int> rows;
  ASSERT_TRUE(fe::select_prototypes(pts, ev, 7, 5, 1, &rows).ok());
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0], 7);
  EXPECT_EQ(std::set<int>(rows.begin(), rows.end()).size(), 5u);
  // The four centre prototypes come from four different clusters.
  std::set<int> proto_clusters;
  for (size_t i = 1; i < rows.size(); ++i) proto_clusters.insert(rows[i] / per);
  EXPECT_EQ(proto_clusters.size(), 4u);
  EXPECT_FALSE(fe::select_prototypes(pts, ev, 0, 500, 1, &rows).ok());
  EXPECT_FALSE(fe::select_prototypes(pts, ev, 7, 5, 1, &rows, nullptr, nullptr, 5).ok());
}

// Hull prototypes widen what convex blends reach: on a disc of points (in a 3-D space), k-means medoids sit inside
// it and far rim points stay out of their hull; choosing some prototypes as the worst-represented
// point lowers the largest distance from a point to the prototypes' convex hull.
TEST(TextureSpace, HullPrototypesReachTheExtremes) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = 600;
  Eigen::MatrixXd pts(n, 3);
  for (int i = 0; i < n; ++i) {
    const double r = std::sqrt(u(rng)), a = 6.283185307179586 * u(rng);
    pts.row(i) << 10 * r * std::cos(a), 10 * r * std::sin(a), 0.0;
  }
  Eigen::VectorXd ev(3);
  ev << 25, 25, 1;
  auto worst_residual = [&](const std::vector<int>& rows) {
    const Eigen::RowVectorXd inv_sd = ev.array().rsqrt().matrix().transpose();
    const Eigen::MatrixXd z = pts.array().rowwise() * inv_sd.array();
    Eigen::MatrixXd A(3, static_cast<Eigen::Index>(rows.size()));
    for (size_t j = 0; j < rows.size(); ++j) A.col(static_cast<Eigen::Index>(j)) = z.row(rows[j]).transpose();
    const Eigen::MatrixXd G = A.transpose() * A;
    double worst = 0;
    for (int i = 0; i < n; ++i) worst = std::max(worst, fe::simplex_residual(A, G, G.norm(), z.row(i).transpose()));
    return worst;
  };
  std::vector<int> centres, hull;
  ASSERT_TRUE(fe::select_prototypes(pts, ev, 0, 9, 1, &centres).ok());
  ASSERT_TRUE(fe::select_prototypes(pts, ev, 0, 9, 1, &hull, nullptr, nullptr, 6).ok());
  ASSERT_EQ(hull.size(), 9u);
  EXPECT_EQ(hull[0], 0);
  EXPECT_EQ(std::set<int>(hull.begin(), hull.end()).size(), 9u);
  // The hull prototypes lie on the rim.
  for (size_t j = 3; j < hull.size(); ++j) EXPECT_GT(pts.row(hull[j]).head<2>().norm(), 8.0) << "prototype " << j;
  const double w_centres = worst_residual(centres), w_hull = worst_residual(hull);
  EXPECT_LT(w_hull, 0.5 * w_centres) << "worst whitened residual: k-means only " << w_centres << ", with hull " << w_hull;
}

// Above 400 dimensions the PCA takes the randomized path: its leading eigenvalues, the component
// count and the total variance must match a full decomposition of the same covariance.
TEST(TextureSpace, RandomizedPcaMatchesTheExactDecomposition) {
  const int d = 900, n = 300, rank = 30;
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd dirs(d, rank);
  for (int i = 0; i < d; ++i)
    for (int j = 0; j < rank; ++j) dirs(i, j) = g(rng);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(dirs);
  const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(d, rank);
  fe::StreamingPca pca(d);
  Eigen::MatrixXd X(n, d);
  std::vector<float> x(d);
  for (int s = 0; s < n; ++s) {
    Eigen::VectorXd c(rank);
    for (int j = 0; j < rank; ++j) c[j] = g(rng) * 40.0 / (1.0 + j);   // decaying spectrum
    Eigen::VectorXd v = Q * c;
    for (int i = 0; i < d; ++i) {
      x[static_cast<size_t>(i)] = static_cast<float>(128.0 + v[i] + 0.5 * g(rng));
      X(s, i) = x[static_cast<size_t>(i)];
    }
    ASSERT_TRUE(pca.add(x.data()).ok());
  }
  fe::PcaModel model;
  ASSERT_TRUE(pca.finish(0.95, 64, &model).ok());
  const Eigen::MatrixXd centred = X.rowwise() - X.colwise().mean();
  const Eigen::MatrixXd cov = centred.transpose() * centred / (n - 1);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(cov, Eigen::EigenvaluesOnly);
  const Eigen::VectorXd exact = es.eigenvalues().reverse();
  EXPECT_NEAR(model.total_variance, exact.sum(), 1e-3 * exact.sum());
  EXPECT_EQ(model.components(), fe::components_for_variance(exact, 0.95, 64));
  for (int k = 0; k < std::min(10, model.components()); ++k)
    EXPECT_NEAR(model.eigenvalues[k], exact[k], 1e-3 * exact[k]) << "component " << k;
}
