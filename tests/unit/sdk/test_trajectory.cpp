// Trajectory planning: the banded solver against a dense Eigen solve, the shape of planned
// trajectories, unknown phonemes, bad input, alignment files.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "sdk_test_support.h"

namespace {

using facet_test::small_avatar;

Eigen::VectorXd dense_solve(const std::vector<double>& target, const std::vector<double>& w, double lambda,
                            int order) {
  const int F = static_cast<int>(target.size());
  const int rows = F - order;
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(std::max(rows, 0), F);
  for (int r = 0; r < rows; ++r) {
    if (order == 1) {
      W(r, r) = -1;
      W(r, r + 1) = 1;
    } else {
      W(r, r) = 1;
      W(r, r + 1) = -2;
      W(r, r + 2) = 1;
    }
  }
  Eigen::MatrixXd A = lambda * W.transpose() * W;
  Eigen::VectorXd b(F);
  for (int t = 0; t < F; ++t) {
    A(t, t) += w[static_cast<size_t>(t)];
    b(t) = w[static_cast<size_t>(t)] * target[static_cast<size_t>(t)];
  }
  return A.ldlt().solve(b);
}

TEST(TrajectorySolver, MatchesDenseSolve) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.05, 3.0), m(-2.0, 2.0);
  for (int order = 1; order <= 2; ++order) {
    for (int F : {1, 2, 3, 5, 17, 60}) {
      for (double lambda : {0.0, 0.3, 5.0, 200.0}) {
        std::vector<double> target(F), w(F), y(F), scratch(facet::trajectory_scratch_doubles(F));
        for (int t = 0; t < F; ++t) target[t] = m(rng), w[t] = u(rng);
        ASSERT_EQ(facet::solve_trajectory_dimension(target, w, lambda, order, scratch, y), facet::Status::kOk);
        const Eigen::VectorXd ref = dense_solve(target, w, lambda, order);
        for (int t = 0; t < F; ++t)
          EXPECT_NEAR(y[t], ref(t), 1e-8 * (1.0 + std::fabs(ref(t)))) << "order " << order << " F " << F << " t " << t;
      }
    }
  }
}

// The joint solver (full class covariances) against a dense solve of the same normal equations,
// and against the per-dimension solver when the precisions are diagonal.
TEST(TrajectorySolver, JointMatchesDenseSolveAndDiagonalCase) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.2, 2.0), m(-2.0, 2.0), off(-0.4, 0.4);
  const uint32_t K = 3, C = 4;
  for (uint32_t order = 1; order <= 2; ++order) {
    for (int F : {1, 2, 4, 23}) {
      // Random SPD precisions: B B^T + diag.
      std::vector<double> P(C * K * K), Pdiag(C * K * K, 0.0);
      for (uint32_t c = 0; c < C; ++c) {
        Eigen::MatrixXd B(K, K);
        for (uint32_t i = 0; i < K; ++i)
          for (uint32_t j = 0; j < K; ++j) B(i, j) = off(rng);
        Eigen::MatrixXd S = B * B.transpose();
        for (uint32_t i = 0; i < K; ++i) S(i, i) += u(rng);
        for (uint32_t i = 0; i < K; ++i)
          for (uint32_t j = 0; j < K; ++j) P[(c * K + i) * K + j] = S(i, j);
        for (uint32_t i = 0; i < K; ++i) Pdiag[(c * K + i) * K + i] = S(i, i);
      }
      std::vector<uint32_t> cls(F);
      std::vector<double> w(F), target(F * K), lambda = {0.5, 3.0, 40.0};
      for (int t = 0; t < F; ++t) {
        cls[t] = static_cast<uint32_t>(rng() % C);
        w[t] = u(rng);
        for (uint32_t k = 0; k < K; ++k) target[t * K + k] = m(rng);
      }
      std::vector<double> y(F * K), scratch(facet::trajectory_joint_scratch_doubles(F, K, order));
      ASSERT_EQ(facet::solve_trajectory_joint(K, target, P, cls, w, lambda, order, scratch, y), facet::Status::kOk);
      // Dense: A = blockdiag(w_t P_c) + sum_k lambda_k (W^T W) on dimension k.
      const int n = F * static_cast<int>(K);
      Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
      Eigen::VectorXd r = Eigen::VectorXd::Zero(n);
      for (int t = 0; t < F; ++t)
        for (uint32_t i = 0; i < K; ++i)
          for (uint32_t j = 0; j < K; ++j) {
            A(t * K + i, t * K + j) += w[t] * P[(cls[t] * K + i) * K + j];
            r(t * K + i) += w[t] * P[(cls[t] * K + i) * K + j] * target[t * K + j];
          }
      const int rows = F - static_cast<int>(order);
      for (int row = 0; row < rows; ++row) {
        const double co[3] = {order == 1 ? -1.0 : 1.0, order == 1 ? 1.0 : -2.0, 1.0};
        for (uint32_t k = 0; k < K; ++k)
          for (uint32_t a = 0; a <= order; ++a)
            for (uint32_t b = 0; b <= order; ++b)
              A((row + a) * K + k, (row + b) * K + k) += lambda[k] * co[a] * co[b];
      }
      const Eigen::VectorXd ref = A.ldlt().solve(r);
      for (int i = 0; i < n; ++i) EXPECT_NEAR(y[i], ref(i), 1e-8 * (1.0 + std::fabs(ref(i)))) << "order " << order << " F " << F << " i " << i;
      // Diagonal precisions: each dimension is the per-dimension solve.
      ASSERT_EQ(facet::solve_trajectory_joint(K, target, Pdiag, cls, w, lambda, order, scratch, y), facet::Status::kOk);
      for (uint32_t k = 0; k < K; ++k) {
        std::vector<double> tk(F), wk(F), yk(F), sk(facet::trajectory_scratch_doubles(F));
        for (int t = 0; t < F; ++t) tk[t] = target[t * K + k], wk[t] = w[t] * Pdiag[(cls[t] * K + k) * K + k];
        ASSERT_EQ(facet::solve_trajectory_dimension(tk, wk, lambda[k], order, sk, yk), facet::Status::kOk);
        for (int t = 0; t < F; ++t) EXPECT_NEAR(y[t * K + k], yk[t], 1e-9 * (1.0 + std::fabs(yk[t])));
      }
    }
  }
  // Bad input.
  std::vector<double> t(6, 0.0), P = {1, 0, 0, 1}, w(3, 1.0), l(2, 1.0), y(6), s(facet::trajectory_joint_scratch_doubles(3, 2, 2));
  std::vector<uint32_t> cls(3, 0);
  EXPECT_EQ(facet::solve_trajectory_joint(2, t, P, cls, w, l, 2, s, y), facet::Status::kOk);
  cls[1] = 1;
  EXPECT_EQ(facet::solve_trajectory_joint(2, t, P, cls, w, l, 2, s, y), facet::Status::kInvalidArgument);
  cls[1] = 0;
  std::vector<double> notpd = {1, 2, 2, 1};
  EXPECT_EQ(facet::solve_trajectory_joint(2, t, notpd, cls, w, l, 0 + 2, s, y), facet::Status::kInvalidArgument);
  std::vector<double> small(5);
  EXPECT_EQ(facet::solve_trajectory_joint(2, t, P, cls, w, l, 2, small, y), facet::Status::kBufferSize);
}

TEST(TrajectorySolver, RejectsBadArguments) {
  std::vector<double> t(5, 0.0), w(5, 1.0), y(5), s(facet::trajectory_scratch_doubles(5));
  std::vector<double> small(4);
  EXPECT_EQ(facet::solve_trajectory_dimension(t, w, 1.0, 3, s, y), facet::Status::kInvalidArgument);
  EXPECT_EQ(facet::solve_trajectory_dimension(t, w, -1.0, 2, s, y), facet::Status::kInvalidArgument);
  EXPECT_EQ(facet::solve_trajectory_dimension(t, w, 1.0, 2, small, y), facet::Status::kBufferSize);
  EXPECT_EQ(facet::solve_trajectory_dimension(t, w, 1.0, 2, s, facet::Span<double>(small)), facet::Status::kBufferSize);
  w[2] = 0.0;
  EXPECT_EQ(facet::solve_trajectory_dimension(t, w, 1.0, 2, s, y), facet::Status::kInvalidArgument);
}

std::vector<facet::TimedPhoneme> long_aa() {
  return {{"sil", 0.0, 0.4}, {"a", 0.4, 1.6}, {"sil", 1.6, 2.0}};
}

TEST(Trajectory, PassesNearClassMeansForLongPhonemesAndIsSmooth) {
  const facet::Avatar& a = small_avatar();
  facet::Trajectory tr;
  const facet::Error e = facet::plan_trajectory(a, long_aa(), {}, &tr);
  ASSERT_TRUE(e.ok()) << e.message;
  EXPECT_TRUE(tr.warnings().empty());
  EXPECT_EQ(tr.frame_count(), 51u);  // floor(2.0 * 25) + 1
  EXPECT_NEAR(tr.duration_s(), 2.0, 1e-9);
  const uint32_t aa = static_cast<uint32_t>(a.phoneme_class("a"));
  const auto mu_aa = a.class_mean(aa);
  const auto mu_sil = a.class_mean(a.silence_class());
  std::vector<float> p(a.parameter_count());
  // Middle of the long phoneme: near the class mean (relative to the sil -> aa step).
  ASSERT_EQ(tr.sample(1.0, p), facet::Status::kOk);
  for (uint32_t k = 0; k < a.shape_mode_count(); ++k) {
    const double step = std::fabs(mu_aa[k] - mu_sil[k]);
    EXPECT_NEAR(p[k], mu_aa[k], 0.1 * step + 1e-3) << "mode " << k;
  }
  ASSERT_EQ(tr.sample(0.05, p), facet::Status::kOk);
  EXPECT_NEAR(p[0], mu_sil[0], 0.25 * std::fabs(mu_aa[0] - mu_sil[0]) + 1e-3);
  // Smooth: far less curvature than the piecewise-constant targets, and no jumps.
  double rough_y = 0, rough_mu = 0, max_step = 0;
  for (uint32_t f = 1; f + 1 < tr.frame_count(); ++f) {
    const float y0 = tr.frame(f - 1)[0], y1 = tr.frame(f)[0], y2 = tr.frame(f + 1)[0];
    rough_y += (y2 - 2 * y1 + y0) * (y2 - 2 * y1 + y0);
    const float m0 = a.class_mean(tr.frame_class(f - 1))[0], m1 = a.class_mean(tr.frame_class(f))[0],
                m2 = a.class_mean(tr.frame_class(f + 1))[0];
    rough_mu += (m2 - 2 * m1 + m0) * (m2 - 2 * m1 + m0);
    max_step = std::max(max_step, static_cast<double>(std::fabs(y1 - y0)));
  }
  EXPECT_LT(rough_y, 0.05 * rough_mu);
  EXPECT_LT(max_step, 0.5 * std::fabs(mu_aa[0] - mu_sil[0]));
}

// Per-dimension smoothness weights (FACET_talking_head 1.1): weights w with smoothness lambda plan
// dimension d exactly as smoothness lambda * w[d] without weights would.
TEST(Trajectory, SmoothnessWeightsScaleLambdaPerDimension) {
  const facet::Avatar& plain = small_avatar();
  const uint32_t D = plain.parameter_count();
  // Two dimensions whose class means differ between "a" and silence: one gets 40 times the
  // smoothing, the other a hundredth of it.
  const auto mu_a = plain.class_mean(static_cast<uint32_t>(plain.phoneme_class("a")));
  const auto mu_sil = plain.class_mean(plain.silence_class());
  std::vector<uint32_t> moving;
  for (uint32_t j = 0; j < D; ++j)
    if (std::fabs(mu_a[j] - mu_sil[j]) > 1e-3) moving.push_back(j);
  ASSERT_GE(moving.size(), 2u);
  const uint32_t smooth = moving[0], sharp = moving[1];
  facet::format::Asset weighted_asset = facet_test::small_asset();
  facet::format::Asset scaled_asset = facet_test::small_asset();
  weighted_asset.phonemes.smoothness_weights.assign(D, 1.0f);
  weighted_asset.phonemes.smoothness_weights[smooth] = 40.0f;
  weighted_asset.phonemes.smoothness_weights[sharp] = 0.01f;
  scaled_asset.phonemes.smoothness *= 40.0f;
  facet::Avatar weighted, scaled;
  ASSERT_TRUE(facet::Avatar::create(weighted_asset, &weighted).ok());
  ASSERT_TRUE(facet::Avatar::create(scaled_asset, &scaled).ok());
  ASSERT_EQ(weighted.smoothness_weights().size, D);
  EXPECT_EQ(weighted.smoothness_weights()[smooth], 40.0f);
  ASSERT_EQ(plain.smoothness_weights().size, D);
  for (uint32_t j = 0; j < D; ++j) EXPECT_EQ(plain.smoothness_weights()[j], 1.0f);
  const std::vector<facet::TimedPhoneme> phones = {{"sil", 0.0, 0.2}, {"a", 0.2, 0.32}, {"sil", 0.32, 0.44},
                                                   {"a", 0.44, 0.6}, {"sil", 0.6, 0.9}};
  facet::Trajectory tw, tp, ts;
  ASSERT_TRUE(facet::plan_trajectory(weighted, phones, {}, &tw).ok());
  ASSERT_TRUE(facet::plan_trajectory(plain, phones, {}, &tp).ok());
  ASSERT_TRUE(facet::plan_trajectory(scaled, phones, {}, &ts).ok());
  ASSERT_EQ(tw.frame_count(), tp.frame_count());
  const auto rough = [](const facet::Trajectory& t, uint32_t j) {
    double r = 0;
    for (uint32_t f = 1; f + 1 < t.frame_count(); ++f) {
      const double c = t.frame(f + 1)[j] - 2 * t.frame(f)[j] + t.frame(f - 1)[j];
      r += c * c;
    }
    return r;
  };
  for (uint32_t f = 0; f < tw.frame_count(); ++f) {
    EXPECT_NEAR(tw.frame(f)[smooth], ts.frame(f)[smooth], 1e-5) << "frame " << f;   // = lambda * 40
    for (uint32_t j = 0; j < D; ++j)
      if (j != smooth && j != sharp) {
        EXPECT_EQ(tw.frame(f)[j], tp.frame(f)[j]) << "frame " << f << " dim " << j;
      }
  }
  EXPECT_LT(rough(tw, smooth), 0.5 * rough(tp, smooth));
  EXPECT_GT(rough(tw, sharp), 1.5 * rough(tp, sharp));
}

// Full shape covariances (FACET_talking_head 1.1): diagonal ones plan exactly as the variances do;
// correlated ones change the shape dimensions only, and the texture dimensions not at all.
TEST(Trajectory, ShapeCovariancesPlanTheShapeJointly) {
  const facet::format::Asset& base = facet_test::small_asset();
  const uint32_t K = base.shape.mode_count, D = base.phonemes.parameter_count;
  const size_t C = base.phonemes.class_names.size();
  facet::format::Asset diag = base, full = base;
  diag.phonemes.shape_covariances.assign(C * K * K, 0.0f);
  for (size_t c = 0; c < C; ++c)
    for (uint32_t k = 0; k < K; ++k) diag.phonemes.shape_covariances[(c * K + k) * K + k] = base.phonemes.variances[c * D + k];
  full.phonemes.shape_covariances = diag.phonemes.shape_covariances;
  for (size_t c = 0; c < C; ++c) {   // correlate modes 0 and 1 (correlation 0.8)
    const float v0 = base.phonemes.variances[c * D], v1 = base.phonemes.variances[c * D + 1];
    full.phonemes.shape_covariances[(c * K + 0) * K + 1] = full.phonemes.shape_covariances[(c * K + 1) * K + 0] =
        0.8f * std::sqrt(v0 * v1);
  }
  facet::Avatar ad, af;
  ASSERT_TRUE(facet::Avatar::create(diag, &ad).ok());
  ASSERT_TRUE(facet::Avatar::create(full, &af).ok());
  facet::Trajectory tp, td, tf;
  const std::vector<facet::TimedPhoneme> phones = {{"sil", 0.0, 0.2}, {"a", 0.2, 0.5}, {"sil", 0.5, 0.8}};
  ASSERT_TRUE(facet::plan_trajectory(small_avatar(), phones, {}, &tp).ok());
  ASSERT_TRUE(facet::plan_trajectory(ad, phones, {}, &td).ok());
  ASSERT_TRUE(facet::plan_trajectory(af, phones, {}, &tf).ok());
  double moved = 0;
  for (uint32_t f = 0; f < tp.frame_count(); ++f)
    for (uint32_t j = 0; j < D; ++j) {
      EXPECT_NEAR(td.frame(f)[j], tp.frame(f)[j], 1e-5 * (1 + std::fabs(tp.frame(f)[j]))) << f << " " << j;
      if (j >= K) {
        EXPECT_EQ(tf.frame(f)[j], tp.frame(f)[j]);
      } else {
        moved += std::fabs(tf.frame(f)[j] - tp.frame(f)[j]);
      }
    }
  EXPECT_GT(moved, 1e-4);
  // Not positive definite: refused at load.
  facet::format::Asset bad = full;
  bad.phonemes.shape_covariances[1] = bad.phonemes.shape_covariances[K] = 10.0f;
  facet::Avatar ab;
  EXPECT_EQ(facet::Avatar::create(bad, &ab).status, facet::Status::kInvalidAsset);
}

TEST(Trajectory, SamplesAreNormalizedAndInterpolated) {
  const facet::Avatar& a = small_avatar();
  facet::Trajectory tr;
  ASSERT_TRUE(facet::plan_trajectory(a, long_aa(), {}, &tr).ok());
  std::vector<float> p(a.parameter_count()), q(a.parameter_count());
  for (double t : {-1.0, 0.0, 0.33, 1.234, 2.0, 5.0}) {
    ASSERT_EQ(tr.sample(t, p), facet::Status::kOk);
    double sum = 0;
    for (uint32_t i = 0; i < a.prototype_count(); ++i) {
      EXPECT_GE(p[a.shape_mode_count() + i], 0.0f);
      sum += p[a.shape_mode_count() + i];
    }
    EXPECT_NEAR(sum, 1.0, 1e-5);
  }
  // Halfway between frames 10 and 11 the shape is the mean of the two frames.
  ASSERT_EQ(tr.sample(10.5 / 25.0, p), facet::Status::kOk);
  for (uint32_t k = 0; k < a.shape_mode_count(); ++k)
    EXPECT_NEAR(p[k], 0.5f * (tr.frame(10)[k] + tr.frame(11)[k]), 1e-5);
  // Clamped at both ends.
  ASSERT_EQ(tr.sample(-3.0, p), facet::Status::kOk);
  ASSERT_EQ(tr.sample(0.0, q), facet::Status::kOk);
  EXPECT_EQ(p, q);
}

TEST(Trajectory, UnknownPhonemesMapToSilenceOrFail) {
  const facet::Avatar& a = small_avatar();
  std::vector<facet::TimedPhoneme> ph = {{"sil", 0.0, 0.2}, {"Q#", 0.2, 0.5}, {"m", 0.5, 0.7}};
  facet::Trajectory tr;
  facet::Error e = facet::plan_trajectory(a, ph, {}, &tr);
  ASSERT_TRUE(e.ok()) << e.message;
  ASSERT_EQ(tr.warnings().size(), 1u);
  EXPECT_NE(tr.warnings()[0].find("Q#"), std::string::npos);
  EXPECT_EQ(tr.frame_class(8), static_cast<int32_t>(a.silence_class()));  // t = 0.32 s
  facet::PlanOptions strict;
  strict.unknown_phonemes = facet::UnknownPhonemePolicy::kFail;
  e = facet::plan_trajectory(a, ph, strict, &tr);
  EXPECT_EQ(e.status, facet::Status::kUnknownPhoneme);
  EXPECT_NE(e.message.find("Q#"), std::string::npos);
  EXPECT_TRUE(tr.empty());
}

TEST(Trajectory, BadInputReturnsTheRightStatus) {
  const facet::Avatar& a = small_avatar();
  facet::Trajectory tr;
  EXPECT_EQ(facet::plan_trajectory(a, {}, {}, &tr).status, facet::Status::kInvalidArgument);
  EXPECT_EQ(facet::plan_trajectory(a, {{"a", 0.5, 0.2}}, {}, &tr).status, facet::Status::kInvalidArgument);
  EXPECT_EQ(facet::plan_trajectory(a, {{"a", 0.0, NAN}}, {}, &tr).status, facet::Status::kNonFinite);
  EXPECT_EQ(facet::plan_trajectory(a, {{"a", 0.0, 0.5}, {"m", 0.3, 0.6}}, {}, &tr).status,
            facet::Status::kInvalidArgument);
  facet::Avatar empty;
  EXPECT_EQ(facet::plan_trajectory(empty, long_aa(), {}, &tr).status, facet::Status::kInvalidArgument);
  ASSERT_TRUE(facet::plan_trajectory(a, long_aa(), {}, &tr).ok());
  std::vector<float> wrong(a.parameter_count() + 1);
  EXPECT_EQ(tr.sample(0.1, wrong), facet::Status::kBufferSize);
  std::vector<float> p(a.parameter_count());
  EXPECT_EQ(tr.sample(NAN, p), facet::Status::kNonFinite);
  facet::Trajectory none;
  EXPECT_EQ(none.sample(0.0, p), facet::Status::kInvalidArgument);
}

TEST(Trajectory, ShortPhonemeStillGetsAFrame) {
  const facet::Avatar& a = small_avatar();
  // /m/ lasts 15 ms, less than a frame interval (40 ms), between frames 5 (0.20 s) and 6.
  std::vector<facet::TimedPhoneme> ph = {{"a", 0.0, 0.205}, {"m", 0.205, 0.22}, {"a", 0.22, 0.6}};
  facet::Trajectory tr;
  ASSERT_TRUE(facet::plan_trajectory(a, ph, {}, &tr).ok());
  bool seen = false;
  for (uint32_t f = 0; f < tr.frame_count(); ++f) seen = seen || tr.frame_class(f) == a.phoneme_class("m");
  EXPECT_TRUE(seen);
}

TEST(Trajectory, PlansFromAnAlignmentFile) {
  const facet::Avatar& a = small_avatar();
  const std::string path = ::testing::TempDir() + "facet_sdk_plan_test.lab";
  FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr);
  const std::string lab = facet::write_htk_lab(long_aa());
  std::fputs(lab.c_str(), f);
  std::fclose(f);
  facet::Trajectory from_file, direct;
  facet::Error e = facet::plan_trajectory_from_file(a, path, {}, &from_file);
  ASSERT_TRUE(e.ok()) << e.message;
  ASSERT_TRUE(facet::plan_trajectory(a, long_aa(), {}, &direct).ok());
  ASSERT_EQ(from_file.frame_count(), direct.frame_count());
  for (uint32_t i = 0; i < direct.frame_count(); ++i)
    for (uint32_t j = 0; j < a.parameter_count(); ++j) EXPECT_FLOAT_EQ(from_file.frame(i)[j], direct.frame(i)[j]);
  std::remove(path.c_str());
  e = facet::plan_trajectory_from_file(a, "/nonexistent/x.lab", {}, &from_file);
  EXPECT_EQ(e.status, facet::Status::kIoError);
}

}  // namespace
