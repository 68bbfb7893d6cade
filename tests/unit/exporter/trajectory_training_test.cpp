// Step 7b, trajectory training: per-group lambdas on variance-normalized dimensions (stored as
// smoothness weights) and classes of their own for frequent symbols.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "facet/exporter/phoneme_classes.h"
#include "facet/exporter/trajectory_training.h"

namespace facet::exporter {
namespace {

// Utterances alternating "a" (open) and "p" (closed) or "b" with jittered lengths at 25 Hz. Dimension 0
// ("shape", a few millimetres) follows a smoothed open/closed target; dimension 1 ("texture", on
// the simplex scale) is the same signal scaled down. Both scales matter: one raw lambda cannot fit
// both. "a" differs from "aa" (same table class) by its level in dimension 0.
std::vector<TrajectoryUtterance> utterances(int count, uint32_t seed, double lag = 0.45) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> len(0.08, 0.24);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<TrajectoryUtterance> out;
  for (int u = 0; u < count; ++u) {
    TrajectoryUtterance tu;
    tu.id = "u" + std::to_string(u);
    double t = 0;
    tu.phonemes.push_back({"sil", 0.0, 0.2});
    t = 0.2;
    for (int k = 0; k < 10; ++k) {
      const char* sym = k % 2 == 0 ? (k % 4 == 0 ? "a" : "aa") : (k % 3 == 0 ? "p" : "b");
      const double d = len(rng);
      tu.phonemes.push_back({sym, t, t + d});
      t += d;
    }
    tu.phonemes.push_back({"sil", t, t + 0.2});
    t += 0.2;
    const long F = static_cast<long>(std::floor(t * 25)) + 1;
    tu.parameters.resize(F, 2);
    double y = 0;
    for (long i = 0; i < F; ++i) {
      const double time = i / 25.0;
      double target = 0;
      for (const TimedPhoneme& p : tu.phonemes)
        if (p.start_s <= time && time < p.end_s) target = p.symbol == "a" ? 1.0 : p.symbol == "aa" ? 0.6 : 0.0;
      y += lag * (target - y);   // the articulators lag the targets
      tu.parameters(i, 0) = 0.004 * (y + 0.05 * noise(rng));
      tu.parameters(i, 1) = 0.1 * (y + 0.05 * noise(rng));
    }
    out.push_back(std::move(tu));
  }
  return out;
}

TEST(TrajectoryTraining, GroupedLambdasAreStoredAsSmoothnessWeights) {
  const auto train = utterances(20, 1), val = utterances(5, 2);
  const PhonemeClassTable table = english_phoneme_classes();
  TrajectoryOptions o;
  o.shape_dimensions = 1;
  TrajectoryModel m;
  ASSERT_TRUE(train_trajectory_model(table, train, val, o, &m).ok());
  EXPECT_EQ(m.smoothness, 1.0);
  ASSERT_EQ(m.smoothness_weights.size(), 2);
  EXPECT_GT(m.shape_lambda, 0.0);
  EXPECT_GT(m.texture_lambda, 0.0);
  EXPECT_FALSE(m.shape_lambda_curve.empty());
  EXPECT_EQ(m.shape_lambda_curve.size(), m.texture_lambda_curve.size());
  // The two dimensions are the same signal at scales 0.004 and 0.1: in variance units they want
  // about the same lambda, so the raw weights differ by about the squared scale ratio.
  const double ratio = m.smoothness_weights[0] / m.smoothness_weights[1];
  EXPECT_GT(ratio, 625.0 / 10.0);
  EXPECT_LT(ratio, 625.0 * 10.0);
  // Planned with the trained weights, both dimensions do better than with one raw lambda chosen
  // over both (the ungrouped model).
  TrajectoryModel raw;
  ASSERT_TRUE(train_trajectory_model(table, train, val, {}, &raw).ok());
  EXPECT_EQ(raw.smoothness_weights.size(), 0);
  EXPECT_LT(m.validation_rmse, raw.validation_rmse);
  std::printf("validation RMSE (normalized): grouped %.4f, one raw lambda %.4f\n", m.validation_rmse,
              raw.validation_rmse);
}

TEST(TrajectoryTraining, FrequentSymbolsGetClassesOfTheirOwn) {
  const auto train = utterances(20, 3), val = utterances(5, 4);
  const PhonemeClassTable table = english_phoneme_classes();
  TrajectoryOptions o;
  o.shape_dimensions = 1;
  o.min_symbol_frames = 25;
  TrajectoryModel m, plain;
  ASSERT_TRUE(train_trajectory_model(table, train, val, o, &m).ok());
  o.min_symbol_frames = 0;
  ASSERT_TRUE(train_trajectory_model(table, train, val, o, &plain).ok());
  // "a" and "aa" share vowel_open in the table; "p" and "b" share bilabial. Each class keeps one
  // symbol of the table (and its aliases) and the other frequent one gets its own class.
  EXPECT_NE(m.table.classify("a"), m.table.classify("aa"));
  EXPECT_NE(m.table.classify("p"), m.table.classify("b"));
  EXPECT_EQ(plain.table.classify("a"), plain.table.classify("aa"));
  EXPECT_EQ(m.table.class_names.size(), plain.table.class_names.size() + m.split_symbols.size());
  EXPECT_GE(m.split_symbols.size(), 2u);
  // Every class but silence still has a symbol.
  for (size_t c = 0; c < m.table.class_names.size(); ++c) {
    if (c == m.table.silence_class) continue;
    bool has = false;
    for (const auto& e : m.table.inventory) has = has || e.second == c;
    EXPECT_TRUE(has) << m.table.class_names[c];
  }
  // The split classes tell "a" (level 1) from "aa" (0.6): the means differ, and the model plans better.
  const int ca = m.table.classify("a"), caa = m.table.classify("aa");
  EXPECT_GT(m.means(ca, 0) - m.means(caa, 0), 0.0005);
  EXPECT_LT(m.validation_rmse, plain.validation_rmse);
  // A table class whose symbols all left keeps the statistics of all of them (for its aliases):
  // bilabial ("p", "b" split; "P", "B", "M" remain) has the frames of both.
  const int bil = m.table.class_index("bilabial");
  ASSERT_GE(bil, 0);
  const int cp = m.table.classify("p"), cb = m.table.classify("b");
  ASSERT_NE(cp, bil);
  ASSERT_NE(cb, bil);
  EXPECT_GT(m.class_frames[static_cast<size_t>(cp)], 0);
  EXPECT_EQ(m.class_frames[static_cast<size_t>(bil)],
            m.class_frames[static_cast<size_t>(cp)] + m.class_frames[static_cast<size_t>(cb)]);
  for (const std::string& w : m.warnings) EXPECT_EQ(w.find("'bilabial' has no training frames"), std::string::npos) << w;
}

// Trains with the sample means (plain) and with one group's means refined over `grid` (shape
// group if `shape`, else texture): one shape dimension, split classes. `o` keeps the options.
void train_plain_and_refined(const std::vector<TrajectoryUtterance>& train, const std::vector<TrajectoryUtterance>& val,
                             bool shape, const std::vector<double>& grid, TrajectoryOptions* o, TrajectoryModel* plain,
                             TrajectoryModel* refined) {
  const PhonemeClassTable table = english_phoneme_classes();
  o->shape_dimensions = 1;
  o->min_symbol_frames = 25;
  ASSERT_TRUE(train_trajectory_model(table, train, val, *o, plain).ok());
  (shape ? o->shape_mean_gamma_grid : o->texture_mean_gamma_grid) = grid;
  ASSERT_TRUE(train_trajectory_model(table, train, val, *o, refined).ok());
}

// The articulators of these utterances lag their targets, so a short phoneme's sample mean falls
// short of its target, and the planner, smoothing again, falls shorter still. Refining the means
// for the planner (least squares on the training utterances, gamma chosen on the validation ones)
// (lambda chosen again with them) must lower the validation error of the shape group, push the
// open vowel's mean out beyond its sample mean, and leave the texture group (no grid) as it was.
TEST(TrajectoryTraining, ShapeMeansRefinedForThePlanner) {
  const auto train = utterances(20, 5, 0.2), val = utterances(5, 6, 0.2);
  TrajectoryOptions o;
  TrajectoryModel plain, refined;
  ASSERT_NO_FATAL_FAILURE(train_plain_and_refined(train, val, true, {0.01, 0.1, 1.0}, &o, &plain, &refined));
  EXPECT_TRUE(std::isfinite(refined.shape_mean_gamma));
  EXPECT_FALSE(std::isfinite(refined.texture_mean_gamma));
  EXPECT_LT(refined.shape_rmse_refined, 0.99 * refined.shape_rmse_sample_means);
  EXPECT_LT(refined.validation_rmse, plain.validation_rmse);
  // The sample-means error is the plain model's at its own lambda (the best of its curve).
  double plain_best = 1e300;
  for (const auto& [lambda, rmse] : plain.shape_lambda_curve) plain_best = std::min(plain_best, rmse);
  EXPECT_NEAR(refined.shape_rmse_sample_means, plain_best, 1e-9);
  const int ca = refined.table.classify("a");
  EXPECT_GT(refined.means(ca, 0), plain.means(ca, 0));
  for (Eigen::Index c = 0; c < plain.means.rows(); ++c) EXPECT_EQ(refined.means(c, 1), plain.means(c, 1));
  std::printf("validation shape RMSE: sample means %.4f, refined (gamma %.3g) %.4f\n", refined.shape_rmse_sample_means,
              refined.shape_mean_gamma, refined.shape_rmse_refined);
  // A gamma so large that the refined means are the sample means to rounding: no gain, so the
  // sample means are kept (ties go to them).
  o.shape_mean_gamma_grid = {1e15};
  TrajectoryModel tied;
  ASSERT_TRUE(train_trajectory_model(english_phoneme_classes(), train, val, o, &tied).ok());
  EXPECT_FALSE(std::isfinite(tied.shape_mean_gamma));
  for (Eigen::Index c = 0; c < plain.means.rows(); ++c) EXPECT_EQ(tied.means(c, 0), plain.means(c, 0));
}

// The texture group is refined too (its lambda chosen again with it), keeping every class's sum
// over the texture dimensions: here three "texture weights" that sum to 1 in every frame.
TEST(TrajectoryTraining, TextureMeansRefinedKeepTheirSums) {
  // Different per-class spreads in the three dimensions (a square and noise), so that refining
  // each dimension on its own would not keep the sums.
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0.0, 0.03);
  auto with_weights = [&](std::vector<TrajectoryUtterance> us) {
    for (TrajectoryUtterance& u : us) {
      Eigen::MatrixXd p(u.parameters.rows(), 4);
      for (Eigen::Index i = 0; i < p.rows(); ++i) {
        const double y = u.parameters(i, 1) / 0.1;   // the lagged open / closed signal
        p(i, 0) = u.parameters(i, 0);
        p(i, 1) = 0.2 + 0.5 * y + noise(rng);
        p(i, 2) = 0.5 - 0.4 * y * y;
        p(i, 3) = 1.0 - p(i, 1) - p(i, 2);
      }
      u.parameters = p;
    }
    return us;
  };
  const auto train = with_weights(utterances(20, 7, 0.2)), val = with_weights(utterances(5, 8, 0.2));
  TrajectoryOptions o;
  TrajectoryModel plain, refined;
  ASSERT_NO_FATAL_FAILURE(train_plain_and_refined(train, val, false, {0.01, 0.1, 1.0}, &o, &plain, &refined));
  EXPECT_TRUE(std::isfinite(refined.texture_mean_gamma));
  EXPECT_FALSE(std::isfinite(refined.shape_mean_gamma));   // no shape grid
  EXPECT_LT(refined.texture_rmse_refined, 0.99 * refined.texture_rmse_sample_means);
  double moved = 0;
  for (Eigen::Index c = 0; c < refined.means.rows(); ++c) {
    EXPECT_NEAR(refined.means.row(c).tail(3).sum(), plain.means.row(c).tail(3).sum(), 1e-9) << c;
    EXPECT_EQ(refined.means(c, 0), plain.means(c, 0));
    moved = std::max(moved, (refined.means.row(c).tail(3) - plain.means.row(c).tail(3)).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(moved, 0.01);
  std::printf("validation texture RMSE: sample means %.4f, refined (gamma %.3g) %.4f\n",
              refined.texture_rmse_sample_means, refined.texture_mean_gamma, refined.texture_rmse_refined);
}

// Full shape covariances: symmetric positive definite, diagonal = the class variances, the
// precisions their inverses, and planning with them solves the shape dimensions together.
TEST(TrajectoryTraining, FullShapeCovariances) {
  // Two shape dimensions moving together (the second a scaled copy of the first plus noise).
  auto utts = utterances(20, 5);
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (auto& u : utts) {
    Eigen::MatrixXd p(u.parameters.rows(), 3);
    p.col(0) = u.parameters.col(0);
    for (Eigen::Index i = 0; i < p.rows(); ++i) p(i, 1) = 0.5 * u.parameters(i, 0) + 0.0004 * noise(rng);
    p.col(2) = u.parameters.col(1);
    u.parameters = p;
  }
  const std::vector<TrajectoryUtterance> train(utts.begin(), utts.begin() + 16), val(utts.begin() + 16, utts.end());
  TrajectoryOptions o;
  o.shape_dimensions = 2;
  o.full_shape_covariance = true;
  TrajectoryModel m;
  ASSERT_TRUE(train_trajectory_model(english_phoneme_classes(), train, val, o, &m).ok());
  ASSERT_EQ(m.shape_dimensions, 2u);
  ASSERT_EQ(m.shape_covariances.size(), static_cast<size_t>(m.means.rows()));
  ASSERT_EQ(m.shape_precisions.size(), m.shape_covariances.size());
  bool correlated = false;
  for (size_t c = 0; c < m.shape_covariances.size(); ++c) {
    const Eigen::MatrixXd& S = m.shape_covariances[c];
    EXPECT_NEAR(S(0, 1), S(1, 0), 1e-15);
    for (int k = 0; k < 2; ++k) EXPECT_EQ(S(k, k), m.variances(static_cast<Eigen::Index>(c), k));
    EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(S).info(), Eigen::Success);
    EXPECT_LT((S * m.shape_precisions[c] - Eigen::MatrixXd::Identity(2, 2)).norm(), 1e-8);
    if (m.class_frames[c] > 50) correlated = correlated || S(0, 1) / std::sqrt(S(0, 0) * S(1, 1)) > 0.3;
  }
  EXPECT_TRUE(correlated);
  // Planned: finite, and different from the diagonal model's shape (the texture dimension equal).
  TrajectoryModel diag = m;
  diag.shape_covariances.clear();
  diag.shape_precisions.clear();
  Eigen::MatrixXd yf, yd;
  ASSERT_TRUE(plan_with_model(m, val[0].phonemes, 25, val[0].parameters.rows(), m.smoothness, &yf).ok());
  ASSERT_TRUE(plan_with_model(diag, val[0].phonemes, 25, val[0].parameters.rows(), m.smoothness, &yd).ok());
  EXPECT_TRUE(yf.allFinite());
  EXPECT_GT((yf.leftCols(2) - yd.leftCols(2)).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((yf.col(2) - yd.col(2)).cwiseAbs().maxCoeff(), 1e-12);
}

}  // namespace
}  // namespace facet::exporter
