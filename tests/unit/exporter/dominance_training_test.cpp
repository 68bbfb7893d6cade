// Step 7c, the dominance model: fitted to utterances that a known dominance model produced (plus
// noise), it plans held-out utterances close to that model and better than the class Gaussians,
// and finds which class dominates.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "facet/exporter/dominance_training.h"
#include "facet/exporter/phoneme_classes.h"
#include "facet/exporter/trajectory_training.h"

namespace facet::exporter {
namespace {

constexpr int kDims = 3;

// The model the utterances come from: "p" closes dimension 0 and dominates it (weight 6), "a" and
// "i:" open it with weight 1; dimensions 1 and 2 are lip spread and a texture-like weight.
DominanceModel truth_model(const PhonemeClassTable& table) {
  const Eigen::Index C = static_cast<Eigen::Index>(table.class_names.size());
  DominanceModel m;
  m.targets = Eigen::MatrixXd::Zero(C, kDims);
  m.weights = Eigen::MatrixXd::Ones(C, kDims);
  m.timing = Eigen::MatrixXd(C, 3);
  for (Eigen::Index c = 0; c < C; ++c) m.timing.row(c) << 0.3, 4.0, 4.0;
  const auto set = [&](const char* sym, double t0, double t1, double t2, double w0) {
    const int c = table.classify(sym);
    m.targets.row(c) << t0, t1, t2;
    m.weights(c, 0) = w0;
  };
  set("a", 1.0, 0.0, 0.3, 1.0);
  set("i:", 0.5, 1.0, 0.6, 1.0);
  set("p", -0.2, 0.2, 0.1, 6.0);
  set("sil", 0.0, 0.1, 0.0, 1.0);
  m.timing.row(table.classify("p")) << 0.2, 7.0, 7.0;
  return m;
}

std::vector<TrajectoryUtterance> utterances(const DominanceModel& truth, const PhonemeClassTable& table, int count,
                                            uint32_t seed, double noise_sd) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> len(0.06, 0.22);
  std::uniform_int_distribution<int> pick(0, 2);
  std::normal_distribution<double> noise(0.0, noise_sd);
  const char* symbols[3] = {"a", "i:", "p"};
  std::vector<TrajectoryUtterance> out;
  for (int u = 0; u < count; ++u) {
    TrajectoryUtterance tu;
    tu.id = "u" + std::to_string(u);
    double t = 0.15;
    tu.phonemes.push_back({"sil", 0.0, t});
    for (int k = 0; k < 14; ++k) {
      const double d = len(rng);
      tu.phonemes.push_back({symbols[pick(rng)], t, t + d});
      t += d;
    }
    tu.phonemes.push_back({"sil", t, t + 0.15});
    t += 0.15;
    const long F = static_cast<long>(std::floor(t * 25)) + 1;
    EXPECT_TRUE(plan_with_dominance(truth, table, tu.phonemes, 25, F, &tu.parameters).ok());
    for (Eigen::Index i = 0; i < tu.parameters.size(); ++i) tu.parameters.data()[i] += noise(rng);
    out.push_back(std::move(tu));
  }
  return out;
}

TEST(DominanceTraining, RecoversAKnownModelBetterThanTheGaussians) {
  const PhonemeClassTable table = english_phoneme_classes();
  const DominanceModel truth = truth_model(table);
  const auto train = utterances(truth, table, 30, 1, 0.02);
  const auto held_noisy = utterances(truth, table, 6, 2, 0.02);
  const auto held_clean = utterances(truth, table, 6, 2, 0.0);
  // The Gaussians, trained as the exporter trains them (lambda on validation utterances).
  TrajectoryOptions to;
  to.shape_dimensions = 2;
  TrajectoryModel gauss;
  ASSERT_TRUE(train_trajectory_model(table, train, held_noisy, to, &gauss).ok());
  DominanceOptions o;
  o.max_iterations = 40;
  DominanceModel fit;
  const Status st = train_dominance_model(gauss.table, gauss.means, train, o, &fit);
  ASSERT_TRUE(st.ok()) << st.to_string();
  EXPECT_LT(fit.final_cost, 0.5 * fit.initial_cost);
  const Eigen::VectorXd unit = Eigen::VectorXd::Ones(kDims);
  double se = 0;
  long n = 0;
  for (const auto& u : held_clean) {
    Eigen::MatrixXd y;
    ASSERT_TRUE(plan_with_model(gauss, u.phonemes, 25, u.parameters.rows(), gauss.smoothness, &y).ok());
    const double r = trajectory_rmse(y, u.parameters, unit);
    se += r * r * static_cast<double>(u.parameters.size());
    n += u.parameters.size();
  }
  const double gauss_rmse = std::sqrt(se / static_cast<double>(n));
  const double fit_rmse = dominance_rmse(fit, gauss.table, held_clean, unit);
  std::printf("held-out RMSE against the true model's frames: dominance fit %.4f, Gaussians %.4f\n", fit_rmse,
              gauss_rmse);
  EXPECT_GE(fit_rmse, 0.0);
  EXPECT_LT(fit_rmse, 0.5 * gauss_rmse);
  EXPECT_LT(fit_rmse, 0.05);
  // "p" dominates dimension 0 more than the vowels do, and its target there is the closure's.
  const int p = gauss.table.classify("p"), a = gauss.table.classify("a"), i = gauss.table.classify("i:");
  EXPECT_GT(fit.weights(p, 0), 2.0 * fit.weights(a, 0));
  EXPECT_GT(fit.weights(p, 0), 2.0 * fit.weights(i, 0));
  EXPECT_NEAR(fit.targets(p, 0), -0.2, 0.15);
  EXPECT_NEAR(fit.targets(a, 0), 1.0, 0.1);
  for (Eigen::Index c = 0; c < fit.timing.rows(); ++c) {
    EXPECT_GE(fit.timing(c, 0), 0.0);
    EXPECT_LE(fit.timing(c, 0), 0.5);
    EXPECT_GT(fit.timing(c, 1), 0.0);
    EXPECT_GT(fit.timing(c, 2), 0.0);
  }
  // Started from the fit, a further short fit stays where it is.
  DominanceOptions again = o;
  again.max_iterations = 3;
  DominanceModel refit;
  ASSERT_TRUE(train_dominance_model(gauss.table, gauss.means, train, again, &refit, &fit).ok());
  EXPECT_NEAR(dominance_rmse(refit, gauss.table, held_clean, unit), fit_rmse, 0.1 * fit_rmse);
}

TEST(DominanceTraining, BadInputIsRefused) {
  const PhonemeClassTable table = english_phoneme_classes();
  const DominanceModel truth = truth_model(table);
  const auto train = utterances(truth, table, 2, 5, 0.0);
  const Eigen::Index C = static_cast<Eigen::Index>(table.class_names.size());
  DominanceModel out;
  EXPECT_FALSE(train_dominance_model(table, Eigen::MatrixXd::Zero(C - 1, kDims), train, {}, &out).ok());
  EXPECT_FALSE(train_dominance_model(table, Eigen::MatrixXd::Zero(C, kDims), {}, {}, &out).ok());
  EXPECT_FALSE(train_dominance_model(table, Eigen::MatrixXd::Zero(C, kDims + 1), train, {}, &out).ok());
  DominanceModel wrong = truth;
  wrong.timing.conservativeResize(C, 2);
  EXPECT_FALSE(train_dominance_model(table, Eigen::MatrixXd::Zero(C, kDims), train, {}, &out, &wrong).ok());
}

}  // namespace
}  // namespace facet::exporter
