// Texture by shape (FACET_talking_head 1.4, facet/plan.hpp): the planners' texture weights drawn
// towards those of the table rows nearest in shape, against the spec's formula written out here;
// the shape left as planned; PlanOptions::shape_texture; bad input to apply_shape_texture.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "sdk_test_support.h"

namespace {

facet::format::Asset shape_texture_asset(bool dominance) {
  facet::format::SyntheticAssetOptions o = facet_test::small_options();
  o.shape_texture = true;
  o.dominance_model = dominance;
  return facet::format::make_synthetic_asset(o);
}

// The spec's formula for one frame: y (D values) planned, the table's rows [S | T].
std::vector<double> reference_texture(const facet::format::PhonemeModel& pm, uint32_t K, const float* y) {
  const size_t D = pm.parameter_count, R = pm.shape_texture_table.size() / D;
  // Every row's squared distance, then a full sort by (squared distance, row).
  std::vector<std::pair<double, size_t>> d;
  for (size_t r = 0; r < R; ++r) {
    double s2 = 0;
    for (size_t k = 0; k < K; ++k) {
      const double e = (double{y[k]} - pm.shape_texture_table[r * D + k]) / pm.shape_texture_scale[k];
      s2 += e * e;
    }
    d.emplace_back(s2, r);
  }
  std::sort(d.begin(), d.end());
  std::vector<double> t(D - K, 0.0);
  double wsum = 0;
  for (size_t i = 0; i < pm.shape_texture_neighbours; ++i) {
    const double w = 1.0 / (0.001 + std::sqrt(d[i].first));
    for (size_t j = K; j < D; ++j) t[j - K] += w * pm.shape_texture_table[d[i].second * D + j];
    wsum += w;
  }
  const double b = pm.shape_texture_blend;
  for (size_t j = K; j < D; ++j) t[j - K] = b * y[j] + (1 - b) * t[j - K] / wsum;
  return t;
}

const std::vector<facet::TimedPhoneme> kPhones = {{"a", 0.1, 0.3}, {"m", 0.3, 0.4}, {"i:", 0.4, 0.7}, {"u:", 0.75, 1.0}};

// Both planners: each frame's texture is the formula applied to the plan without it, and its shape
// is that plan's.
TEST(ShapeTexture, PlansFollowTheSpecFormula) {
  for (bool dominance : {false, true}) {
    facet::format::Asset asset = shape_texture_asset(dominance);
    auto& pm = asset.phonemes;
    // Rows of random texture weights (non-negative, summing to 1), so that the neighbours' mean
    // differs from every single row.
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const uint32_t K = asset.shape.mode_count, D = pm.parameter_count;
    const size_t R = pm.shape_texture_table.size() / D;
    for (size_t r = 0; r < R; ++r) {
      float sum = 0;
      for (uint32_t j = K; j < D; ++j) sum += (pm.shape_texture_table[r * D + j] = u(rng));
      for (uint32_t j = K; j < D; ++j) pm.shape_texture_table[r * D + j] /= sum;
    }
    pm.shape_texture_blend = 0.3f;
    facet::Avatar avatar;
    ASSERT_TRUE(facet::Avatar::create(asset, &avatar).ok());
    ASSERT_TRUE(avatar.has_shape_texture());
    facet::PlanOptions with, without;
    without.shape_texture = false;
    facet::Trajectory a, b;
    ASSERT_TRUE(facet::plan_trajectory(avatar, kPhones, with, &a).ok());
    ASSERT_TRUE(facet::plan_trajectory(avatar, kPhones, without, &b).ok());
    ASSERT_EQ(a.frame_count(), b.frame_count());
    double moved = 0;
    for (uint32_t f = 0; f < a.frame_count(); ++f) {
      const std::vector<double> want = reference_texture(pm, K, b.frame(f).data);
      for (uint32_t k = 0; k < K; ++k) EXPECT_EQ(a.frame(f)[k], b.frame(f)[k]) << "frame " << f << " shape " << k;
      for (uint32_t j = K; j < D; ++j) {
        EXPECT_NEAR(a.frame(f)[j], want[j - K], 1e-6) << "dominance " << dominance << " frame " << f << " dim " << j;
        moved += std::fabs(double{a.frame(f)[j]} - b.frame(f)[j]);
      }
    }
    EXPECT_GT(moved, 0.1) << "the texture by shape changed nothing";
  }
}

// Blend 1 keeps the plan; blend 0 with one neighbour gives the nearest row's texture weights.
TEST(ShapeTexture, BlendEnds) {
  const uint32_t K = 2, D = 5;
  const std::vector<float> table = {0.0f, 0.0f, 1.0f, 0.0f, 0.0f,    // row 0 at the origin
                                    1.0f, 0.0f, 0.0f, 1.0f, 0.0f,    // row 1 at (1, 0)
                                    0.0f, 2.0f, 0.0f, 0.0f, 1.0f};   // row 2 at (0, 2): (0, 1) in scale units
  const std::vector<float> scale = {1.0f, 2.0f};
  std::vector<float> frames = {0.9f, 0.1f, 0.2f, 0.3f, 0.5f,     // nearest row 1
                               0.1f, 1.9f, 0.6f, 0.2f, 0.2f};    // nearest row 2 (0.05, 0.95)
  std::vector<float> keep = frames;
  ASSERT_EQ(facet::apply_shape_texture(K, D, table, scale, 1, 1.0f, keep), facet::Status::kOk);
  EXPECT_EQ(keep, frames);
  ASSERT_EQ(facet::apply_shape_texture(K, D, table, scale, 1, 0.0f, frames), facet::Status::kOk);
  EXPECT_EQ(std::vector<float>(frames.begin(), frames.begin() + 5), (std::vector<float>{0.9f, 0.1f, 0.0f, 1.0f, 0.0f}));
  EXPECT_EQ(std::vector<float>(frames.begin() + 5, frames.end()), (std::vector<float>{0.1f, 1.9f, 0.0f, 0.0f, 1.0f}));
  // The point (0.5, 0) is 0.5 from rows 0 and 1 and farther from row 2: two neighbours get equal
  // weights, and one neighbour is the lower row of the tie.
  std::vector<float> mid = {0.5f, 0.0f, 0.0f, 0.0f, 0.0f}, one = mid;
  ASSERT_EQ(facet::apply_shape_texture(K, D, table, scale, 2, 0.0f, mid), facet::Status::kOk);
  EXPECT_FLOAT_EQ(mid[2], 0.5f);
  EXPECT_FLOAT_EQ(mid[3], 0.5f);
  EXPECT_FLOAT_EQ(mid[4], 0.0f);
  ASSERT_EQ(facet::apply_shape_texture(K, D, table, scale, 1, 0.0f, one), facet::Status::kOk);
  EXPECT_EQ(std::vector<float>(one.begin() + 2, one.end()), (std::vector<float>{1.0f, 0.0f, 0.0f}));
}

TEST(ShapeTexture, BadInput) {
  const std::vector<float> table = {0.0f, 1.0f, 0.0f, 1.0f, 0.0f, 1.0f};   // 2 rows of D = 3
  const std::vector<float> scale = {1.0f};
  std::vector<float> frames = {0.5f, 0.5f, 0.5f};
  using facet::Status;
  EXPECT_EQ(facet::apply_shape_texture(1, 3, table, scale, 0, 0.5f, frames), Status::kInvalidArgument);
  EXPECT_EQ(facet::apply_shape_texture(1, 3, table, scale, 3, 0.5f, frames), Status::kInvalidArgument);
  EXPECT_EQ(facet::apply_shape_texture(1, 3, table, scale, 1, 1.5f, frames), Status::kInvalidArgument);
  EXPECT_EQ(facet::apply_shape_texture(1, 3, table, scale, 1, NAN, frames), Status::kInvalidArgument);
  const std::vector<float> zero = {0.0f};
  EXPECT_EQ(facet::apply_shape_texture(1, 3, table, zero, 1, 0.5f, frames), Status::kInvalidArgument);
  const std::vector<float> partial(table.begin(), table.end() - 1);
  EXPECT_EQ(facet::apply_shape_texture(1, 3, partial, scale, 1, 0.5f, frames), Status::kBufferSize);
  std::vector<float> short_frames = {0.5f, 0.5f};
  EXPECT_EQ(facet::apply_shape_texture(1, 3, table, scale, 1, 0.5f, short_frames), Status::kBufferSize);
  EXPECT_EQ(facet::apply_shape_texture(0, 3, table, scale, 1, 0.5f, frames), Status::kBufferSize);
  EXPECT_EQ(frames, (std::vector<float>{0.5f, 0.5f, 0.5f}));   // untouched by every refusal
  // An avatar refuses an asset whose table is not whole rows.
  facet::format::Asset asset = shape_texture_asset(false);
  asset.phonemes.shape_texture_table.pop_back();
  facet::Avatar avatar;
  EXPECT_FALSE(facet::Avatar::create(asset, &avatar).ok());
}

}  // namespace

namespace {

// A random table of R rows with K shape coefficients and N texture weights, some rows repeated
// (with other texture weights) and some a float's step from another, and frames near and on rows.
facet::format::PhonemeModel random_table(uint32_t K, uint32_t N, size_t R, uint32_t seed) {
  facet::format::PhonemeModel pm;
  const uint32_t D = K + N;
  pm.parameter_count = D;
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (size_t r = 0; r < R; ++r) {
    std::vector<float> row(D);
    if (r > 0 && r % 11 == 10) {
      row.assign(pm.shape_texture_table.end() - D, pm.shape_texture_table.end());   // a repeat
      row[K] = 1.0f - row[K];
    } else if (r > 0 && r % 13 == 12) {
      row.assign(pm.shape_texture_table.end() - D, pm.shape_texture_table.end());   // a step away
      row[0] = std::nextafter(row[0], 1e9f);
      row[K] = 0.5f * row[K];
    } else {
      const float c = static_cast<float>(r % 7);   // seven clusters along the first coefficient
      for (uint32_t k = 0; k < K; ++k) row[k] = (k == 0 ? c : 0.0f) + (k == 3 ? 0.01f : 0.3f) * g(rng);
      for (uint32_t j = K; j < D; ++j) row[j] = u(rng);
    }
    pm.shape_texture_table.insert(pm.shape_texture_table.end(), row.begin(), row.end());
  }
  const float scales[] = {3.7f, 0.3f, 1.1f, 0.013f, 2.9f, 0.7f};
  for (uint32_t k = 0; k < K; ++k) pm.shape_texture_scale.push_back(scales[k % 6]);
  pm.shape_texture_blend = 0.2f;
  return pm;
}

std::vector<float> frames_near(const facet::format::PhonemeModel& pm, uint32_t K, size_t count, uint32_t seed) {
  const size_t D = pm.parameter_count, R = pm.shape_texture_table.size() / D;
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> frames;
  for (size_t f = 0; f < count; ++f) {
    const size_t r = (f * 7919) % R;
    for (uint32_t j = 0; j < K; ++j) {
      const float on = pm.shape_texture_table[r * D + j];
      // A third on a row exactly, a third a float's step from one, a third nearby.
      frames.push_back(f % 3 == 0 ? on : f % 3 == 1 ? std::nextafter(on, -1e9f) : on + 0.2f * g(rng));
    }
    for (size_t j = K; j < D; ++j) frames.push_back(u(rng));
  }
  return frames;
}

// Tables from a few rows to a subject's size: the tree search gives the spec formula's result for
// every frame, with every neighbour count up to all the rows.
TEST(ShapeTexture, TablesOfEverySizeMatchTheFullSort) {
  struct Case {
    uint32_t K, N;
    size_t R;
  };
  for (const Case c : {Case{1, 3, 12}, Case{2, 4, 9}, Case{5, 6, 16}, Case{5, 6, 300}, Case{5, 32, 3000}, Case{11, 4, 500}}) {
    facet::format::PhonemeModel pm = random_table(c.K, c.N, c.R, static_cast<uint32_t>(c.R + c.K));
    const uint32_t D = c.K + c.N;
    for (uint32_t k : {1u, 2u, 16u, static_cast<uint32_t>(c.R)}) {
      if (k > c.R) continue;
      pm.shape_texture_neighbours = k;
      const std::vector<float> frames = frames_near(pm, c.K, 150, k);
      std::vector<float> got = frames;
      ASSERT_EQ(facet::apply_shape_texture(c.K, D, pm.shape_texture_table, pm.shape_texture_scale, k,
                                           pm.shape_texture_blend, got),
                facet::Status::kOk);
      for (size_t f = 0; f * D < frames.size(); ++f) {
        const std::vector<double> want = reference_texture(pm, c.K, frames.data() + f * D);
        for (uint32_t j = c.K; j < D; ++j)
          ASSERT_NEAR(got[f * D + j], want[j - c.K], 1e-6)
              << "K " << c.K << " R " << c.R << " k " << k << " frame " << f << " dim " << j;
      }
    }
  }
  // More than a leaf's worth of identical rows (one leaf, whatever the split rule).
  facet::format::PhonemeModel same = random_table(3, 2, 1, 1);
  for (int r = 0; r < 20; ++r) same.shape_texture_table.insert(same.shape_texture_table.end(), same.shape_texture_table.begin(), same.shape_texture_table.begin() + 5);
  same.shape_texture_neighbours = 3;
  std::vector<float> f = frames_near(same, 3, 5, 2), got = f;
  ASSERT_EQ(facet::apply_shape_texture(3, 5, same.shape_texture_table, same.shape_texture_scale, 3, 0.2f, got), facet::Status::kOk);
  for (size_t i = 0; i < 5; ++i)
    for (uint32_t j = 3; j < 5; ++j) EXPECT_NEAR(got[i * 5 + j], reference_texture(same, 3, f.data() + i * 5)[j - 3], 1e-6);
}

// The tree the avatar builds when it loads (internal nodes, packed into its block) plans what the
// spec formula gives, with the dominance model and with the Gaussians.
TEST(ShapeTexture, AnAvatarsOwnTreeMatchesTheFullSort) {
  for (bool dominance : {false, true}) {
    facet::format::Asset asset = shape_texture_asset(dominance);
    auto& pm = asset.phonemes;
    const uint32_t K = asset.shape.mode_count, D = pm.parameter_count, N = D - K;
    const facet::format::PhonemeModel big = random_table(K, N, 400, 9);
    pm.shape_texture_table = big.shape_texture_table;
    for (size_t r = 0; r < 400; ++r) {   // texture parts on the simplex, shapes about the planned range
      float sum = 0;
      for (uint32_t j = K; j < D; ++j) sum += pm.shape_texture_table[r * D + j];
      for (uint32_t j = K; j < D; ++j) pm.shape_texture_table[r * D + j] /= sum;
      for (uint32_t k = 0; k < K; ++k) pm.shape_texture_table[r * D + k] = 0.4f * (pm.shape_texture_table[r * D + k] - 3.0f * (k == 0));
    }
    pm.shape_texture_neighbours = 16;
    pm.shape_texture_blend = 0.3f;
    facet::Avatar avatar;
    ASSERT_TRUE(facet::Avatar::create(asset, &avatar).ok());
    facet::PlanOptions without;
    without.shape_texture = false;
    facet::Trajectory a, b;
    ASSERT_TRUE(facet::plan_trajectory(avatar, kPhones, {}, &a).ok());
    ASSERT_TRUE(facet::plan_trajectory(avatar, kPhones, without, &b).ok());
    for (uint32_t f = 0; f < a.frame_count(); ++f) {
      const std::vector<double> want = reference_texture(pm, K, b.frame(f).data);
      for (uint32_t j = K; j < D; ++j) ASSERT_NEAR(a.frame(f)[j], want[j - K], 1e-6) << "frame " << f << " dim " << j;
    }
  }
}

TEST(ShapeTexture, NonFiniteShapesAreRefused) {
  const std::vector<float> table = {0.0f, 1.0f, 0.0f, 1.0f, 0.0f, 1.0f};
  const std::vector<float> scale = {1.0f};
  std::vector<float> frames = {0.5f, 0.5f, 0.5f, NAN, 0.5f, 0.5f};
  EXPECT_EQ(facet::apply_shape_texture(1, 3, table, scale, 1, 0.5f, frames), facet::Status::kNonFinite);
  EXPECT_EQ(frames[1], 0.5f);   // the first frame untouched too
  std::vector<float> fine = {0.5f, 0.5f, 0.5f};
  std::vector<float> bad_table = table;
  bad_table[3] = INFINITY;      // a row's shape
  EXPECT_EQ(facet::apply_shape_texture(1, 3, bad_table, scale, 1, 0.5f, fine), facet::Status::kNonFinite);
  bad_table = table;
  bad_table[4] = NAN;           // a row's texture
  EXPECT_EQ(facet::apply_shape_texture(1, 3, bad_table, scale, 1, 0.5f, fine), facet::Status::kNonFinite);
  EXPECT_EQ(fine, (std::vector<float>{0.5f, 0.5f, 0.5f}));
}

}  // namespace
