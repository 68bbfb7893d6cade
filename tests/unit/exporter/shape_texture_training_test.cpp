// Step 7d, the texture by shape: the table holds the training frames (every s-th beyond max_rows)
// with each shape coefficient's spread as its scale, and applied to frames whose texture is a
// function of their shape it recovers that texture where a plan that ignores the shape does not.
#include <gtest/gtest.h>

#include <cmath>

#include "facet/exporter/shape_texture_training.h"
#include "facet/exporter/trajectory_training.h"

namespace facet::exporter {
namespace {

// Texture weights that depend on the shape, not linearly: how far the "mouth" (s0) is open, bent
// by the lips' spread (s1).
Eigen::Vector2d texture_of(double s0, double s1) {
  const double open = 1.0 / (1.0 + std::exp(-6.0 * (s0 - 0.4 * s1 * s1)));
  return {open, 1.0 - open};
}

std::vector<TrajectoryUtterance> utterances(int count, int frames, double phase) {
  std::vector<TrajectoryUtterance> out;
  for (int u = 0; u < count; ++u) {
    TrajectoryUtterance t;
    t.id = "u" + std::to_string(u);
    t.parameters.resize(frames, 4);
    for (int f = 0; f < frames; ++f) {
      const double s0 = std::sin(0.31 * f + u + phase), s1 = 2.0 * std::cos(0.17 * f + 2 * u + phase);
      t.parameters.row(f) << s0, s1, texture_of(s0, s1).transpose();
    }
    out.push_back(t);
  }
  return out;
}

TEST(ShapeTextureTraining, RowsAreTheTrainingFrames) {
  const auto train = utterances(3, 50, 0.0);
  ShapeTextureModel m;
  ASSERT_TRUE(build_shape_texture_rows(train, 2, {}, &m).ok());
  ASSERT_EQ(m.rows.rows(), 150);
  EXPECT_EQ(m.rows.row(57), train[1].parameters.row(7));
  const Eigen::VectorXd spread = trajectory_spread(train, 4);
  EXPECT_DOUBLE_EQ(m.scale(0), spread(0));
  EXPECT_DOUBLE_EQ(m.scale(1), spread(1));
  EXPECT_TRUE(m.empty());   // neighbours and blend are the caller's
  ShapeTextureOptions o;
  o.max_rows = 60;          // every third frame
  ASSERT_TRUE(build_shape_texture_rows(train, 2, o, &m).ok());
  ASSERT_EQ(m.rows.rows(), 50);
  EXPECT_EQ(m.rows.row(1), train[0].parameters.row(3));
  EXPECT_FALSE(build_shape_texture_rows(train, 4, {}, &m).ok());   // no texture dimensions
  EXPECT_FALSE(build_shape_texture_rows({}, 2, {}, &m).ok());
}

TEST(ShapeTextureTraining, RecoversATextureThatFollowsTheShape) {
  const auto train = utterances(6, 80, 0.0), held = utterances(2, 80, 0.5);
  ShapeTextureModel m;
  ASSERT_TRUE(build_shape_texture_rows(train, 2, {}, &m).ok());
  m.neighbours = 4;
  m.blend = 0.0;
  double plan_se = 0, fixed_se = 0;
  for (const auto& u : held) {
    // A "plan" with the right shape and the training frames' mean texture.
    Eigen::MatrixXd plan = u.parameters;
    plan.col(2).setConstant(0.5);
    plan.col(3).setConstant(0.5);
    Eigen::MatrixXd fixed = plan;
    ASSERT_TRUE(apply_shape_texture_model(m, 2, &fixed).ok());
    EXPECT_EQ(fixed.leftCols(2), plan.leftCols(2));   // the shape as planned
    plan_se += (plan.rightCols(2) - u.parameters.rightCols(2)).squaredNorm();
    fixed_se += (fixed.rightCols(2) - u.parameters.rightCols(2)).squaredNorm();
    for (Eigen::Index f = 0; f < fixed.rows(); ++f) EXPECT_NEAR(fixed(f, 2) + fixed(f, 3), 1.0, 1e-5);
  }
  EXPECT_LT(fixed_se, 0.05 * plan_se) << fixed_se << " against " << plan_se;
  // Blend 1 leaves the plan as it was (to single precision).
  m.blend = 1.0;
  Eigen::MatrixXd plan = held[0].parameters;
  plan.col(2).setConstant(0.25);
  plan.col(3).setConstant(0.75);
  Eigen::MatrixXd same = plan;
  ASSERT_TRUE(apply_shape_texture_model(m, 2, &same).ok());
  EXPECT_TRUE(same.isApprox(plan, 1e-6));
}

}  // namespace
}  // namespace facet::exporter
