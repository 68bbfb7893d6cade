// Dominance planning (FACET_talking_head 1.3, facet/plan.hpp): the planner against an independent
// evaluation of the spec's formula, the choice between the two planners, and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "sdk_test_support.h"

namespace {

facet::format::Asset dominance_asset() {
  facet::format::SyntheticAssetOptions o = facet_test::small_options();
  o.dominance_model = true;
  return facet::format::make_synthetic_asset(o);
}

// The spec's formula written out directly: segments as (class, start, end).
struct Seg {
  uint32_t cls;
  double s, e;
};
std::vector<double> reference_frame(const facet::format::PhonemeModel& pm, const std::vector<Seg>& segs, double t) {
  const size_t D = pm.parameter_count;
  std::vector<double> x(segs.size());
  for (size_t i = 0; i < segs.size(); ++i) {
    const float* g = &pm.dominance_timing[3 * segs[i].cls];
    const double d = std::max(segs[i].e - segs[i].s, 0.001), m = 0.5 * (segs[i].s + segs[i].e);
    const double r = t < m ? g[1] : g[2];
    x[i] = r * std::max(0.0, std::fabs(t - m) - g[0] * d) / (d + 0.08);
  }
  const double x_min = *std::min_element(x.begin(), x.end());
  std::vector<double> y(D);
  for (size_t k = 0; k < D; ++k) {
    double num = 0, den = 0;
    for (size_t i = 0; i < segs.size(); ++i) {
      if (x[i] - x_min > 30) continue;
      const double w = pm.dominance_weights[segs[i].cls * D + k] * std::exp(-(x[i] - x_min));
      num += w * pm.dominance_targets[segs[i].cls * D + k];
      den += w;
    }
    y[k] = num / den;
  }
  return y;
}

// Random targets, weights and timing; an utterance with a lead silence, a gap and a tail.
TEST(Dominance, PlanFollowsTheSpecFormula) {
  facet::format::Asset asset = dominance_asset();
  auto& pm = asset.phonemes;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (float& v : pm.dominance_targets) v = 4 * u(rng) - 2;
  for (float& v : pm.dominance_weights) v = std::exp(3 * u(rng) - 1.5f);
  for (size_t c = 0; c * 3 < pm.dominance_timing.size(); ++c) {
    pm.dominance_timing[3 * c] = 0.5f * u(rng);
    pm.dominance_timing[3 * c + 1] = 1 + 8 * u(rng);
    pm.dominance_timing[3 * c + 2] = 1 + 8 * u(rng);
  }
  facet::Avatar avatar;
  ASSERT_TRUE(facet::Avatar::create(asset, &avatar).ok());
  ASSERT_TRUE(avatar.has_dominance_model());
  const std::vector<facet::TimedPhoneme> phones = {{"a", 0.13, 0.30}, {"m", 0.30, 0.34}, {"i:", 0.34, 0.52},
                                                   {"u:", 0.70, 0.71}, {"f", 0.71, 0.95}};
  facet::PlanOptions po;
  po.tail_s = 0.2;
  facet::Trajectory tr;
  const facet::Error e = facet::plan_trajectory(avatar, phones, po, &tr);
  ASSERT_TRUE(e.ok()) << e.message;
  const auto cls = [&](const char* s) { return static_cast<uint32_t>(avatar.phoneme_class(s)); };
  const uint32_t sil = avatar.silence_class();
  const std::vector<Seg> segs = {{sil, 0.0, 0.13},    {cls("a"), 0.13, 0.30},  {cls("m"), 0.30, 0.34},
                                 {cls("i:"), 0.34, 0.52}, {sil, 0.52, 0.70},   {cls("u:"), 0.70, 0.71},
                                 {cls("f"), 0.71, 0.95},  {sil, 0.95, 1.15}};
  ASSERT_EQ(tr.frame_count(), 29u);   // floor(1.15 * 25) + 1
  for (uint32_t f = 0; f < tr.frame_count(); ++f) {
    const std::vector<double> want = reference_frame(pm, segs, f / 25.0);
    for (uint32_t k = 0; k < avatar.parameter_count(); ++k)
      EXPECT_NEAR(tr.frame(f)[k], want[k], 1e-5 * (1 + std::fabs(want[k]))) << "frame " << f << " dim " << k;
  }
}

// A long utterance (a thousand phonemes, pauses among them) is planned from the segments near each
// frame only; the frames are bit for bit those of the sums over every segment.
TEST(Dominance, LongUtterancesMatchTheSumOverEverySegment) {
  const facet::format::Asset asset = dominance_asset();
  facet::Avatar avatar;
  ASSERT_TRUE(facet::Avatar::create(asset, &avatar).ok());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> len(0.03, 0.25);
  std::uniform_int_distribution<int> pick(0, 6);
  const char* symbols[] = {"a", "i:", "u:", "m", "f", "E", "sil"};
  std::vector<facet::TimedPhoneme> phones;
  double t = 0.1;
  for (int i = 0; i < 1000; ++i) {
    const double d = i % 97 == 0 ? 1.5 : i % 31 == 0 ? 0.0004 : len(rng);   // long pauses, sub-ms phonemes
    phones.push_back({symbols[pick(rng)], t, t + d});
    t += d + (i % 13 == 0 ? 0.2 : 0.0);              // and gaps
  }
  facet::Trajectory tr;
  ASSERT_TRUE(facet::plan_trajectory(avatar, phones, {}, &tr).ok());
  std::vector<int32_t> cls;
  for (const auto& p : phones) cls.push_back(avatar.phoneme_class(p.symbol.c_str()));
  const double end_s = (tr.frame_count() - 1) / 25.0;
  const std::vector<facet::DominanceSegment> segs = facet::dominance_segments(phones, cls, avatar.silence_class(), end_s);
  const auto& pm = asset.phonemes;
  const uint32_t D = avatar.parameter_count();
  std::vector<double> row(D), scratch(D);
  for (uint32_t f = 0; f < tr.frame_count(); f += 7) {
    ASSERT_EQ(facet::evaluate_dominance(segs, static_cast<uint32_t>(pm.class_names.size()), D, pm.dominance_targets,
                                        pm.dominance_weights, pm.dominance_timing, f / 25.0, scratch, row),
              facet::Status::kOk);
    for (uint32_t k = 0; k < D; ++k) ASSERT_EQ(tr.frame(f)[k], static_cast<float>(row[k])) << "frame " << f << " dim " << k;
  }
}

// A long phoneme holds its target over its plateau; a dominant short consonant between two vowels
// gets nearer its own target than it would with weight 1.
TEST(Dominance, LongPhonemesReachTheirTargetsAndDominanceWins) {
  const facet::format::Asset asset = dominance_asset();
  facet::Avatar avatar;
  ASSERT_TRUE(facet::Avatar::create(asset, &avatar).ok());
  const uint32_t aa = static_cast<uint32_t>(avatar.phoneme_class("a"));
  const uint32_t m = static_cast<uint32_t>(avatar.phoneme_class("m"));
  facet::Trajectory tr;
  ASSERT_TRUE(facet::plan_trajectory(avatar, {{"sil", 0.0, 0.4}, {"a", 0.4, 1.6}, {"sil", 1.6, 2.0}}, {}, &tr).ok());
  // Mid-phoneme (1.0 s) the silences pull with exp(-x) = exp(-4 * 0.68 / 0.48) each: under 1 % of
  // the step between the two targets.
  const auto target_aa = avatar.dominance_target(aa), target_sil = avatar.dominance_target(avatar.silence_class());
  for (uint32_t k = 0; k < avatar.parameter_count(); ++k)
    EXPECT_NEAR(tr.frame(25)[k], target_aa[k], 0.01 * std::fabs(target_aa[k] - target_sil[k]) + 1e-6) << k;
  // "m" (weight 4 on the shape) between two "a": its frame's jaw mode against the same with weight 1.
  facet::format::Asset flat = asset;
  std::fill(flat.phonemes.dominance_weights.begin(), flat.phonemes.dominance_weights.end(), 1.0f);
  facet::Avatar flat_avatar;
  ASSERT_TRUE(facet::Avatar::create(flat, &flat_avatar).ok());
  const std::vector<facet::TimedPhoneme> ama = {{"a", 0.0, 0.3}, {"m", 0.3, 0.38}, {"a", 0.38, 0.7}};
  facet::Trajectory strong, weak;
  ASSERT_TRUE(facet::plan_trajectory(avatar, ama, {}, &strong).ok());
  ASSERT_TRUE(facet::plan_trajectory(flat_avatar, ama, {}, &weak).ok());
  const float jaw_m = avatar.dominance_target(m)[0], jaw_a = target_aa[0];
  ASSERT_GT(std::fabs(jaw_m - jaw_a), 1.0f);
  const uint32_t f = 8;   // 0.32 s, inside "m"
  EXPECT_LT(std::fabs(strong.frame(f)[0] - jaw_m), 0.8 * std::fabs(weak.frame(f)[0] - jaw_m));
}

// kAuto plans with the dominance model where the asset has one; kGaussian gives exactly what the
// asset without it plans; kDominance without one, or an invalid planner, is refused.
TEST(Dominance, PlannerChoice) {
  facet::Avatar with, without;
  ASSERT_TRUE(facet::Avatar::create(dominance_asset(), &with).ok());
  ASSERT_TRUE(facet::Avatar::create(facet_test::small_asset(), &without).ok());
  EXPECT_FALSE(without.has_dominance_model());
  EXPECT_EQ(without.dominance_target(0).size, 0u);
  EXPECT_EQ(with.dominance_timing(0).size, 3u);
  const std::vector<facet::TimedPhoneme> phones = {{"sil", 0.0, 0.2}, {"a", 0.2, 0.32}, {"m", 0.32, 0.4}, {"i:", 0.4, 0.7}};
  facet::Trajectory auto_with, gauss_with, dom_with, gauss_without;
  facet::PlanOptions po;
  ASSERT_TRUE(facet::plan_trajectory(with, phones, po, &auto_with).ok());
  po.planner = facet::Planner::kDominance;
  ASSERT_TRUE(facet::plan_trajectory(with, phones, po, &dom_with).ok());
  po.planner = facet::Planner::kGaussian;
  ASSERT_TRUE(facet::plan_trajectory(with, phones, po, &gauss_with).ok());
  ASSERT_TRUE(facet::plan_trajectory(without, phones, {}, &gauss_without).ok());
  ASSERT_EQ(auto_with.frame_count(), gauss_without.frame_count());
  double differ = 0;
  for (uint32_t f = 0; f < auto_with.frame_count(); ++f)
    for (uint32_t k = 0; k < with.parameter_count(); ++k) {
      EXPECT_EQ(auto_with.frame(f)[k], dom_with.frame(f)[k]);
      EXPECT_EQ(gauss_with.frame(f)[k], gauss_without.frame(f)[k]);
      differ = std::max(differ, static_cast<double>(std::fabs(auto_with.frame(f)[k] - gauss_with.frame(f)[k])));
    }
  EXPECT_GT(differ, 0.05);
  po.planner = facet::Planner::kDominance;
  facet::Trajectory t;
  facet::Error e = facet::plan_trajectory(without, phones, po, &t);
  EXPECT_EQ(e.status, facet::Status::kInvalidArgument);
  EXPECT_NE(e.message.find("no dominance model"), std::string::npos) << e.message;
  po.planner = static_cast<facet::Planner>(7);
  e = facet::plan_trajectory(with, phones, po, &t);
  EXPECT_EQ(e.status, facet::Status::kInvalidArgument);
}

TEST(Dominance, EvaluateRejectsBadArguments) {
  const std::vector<float> T(2 * 3, 0.5f), A(2 * 3, 1.0f), G = {0.3f, 4, 4, 0.3f, 4, 4};
  const std::vector<facet::DominanceSegment> segs = {{0, 0.0, 0.2}, {1, 0.2, 0.4}};
  std::vector<double> out(3), scratch(3);
  EXPECT_EQ(facet::evaluate_dominance(segs, 2, 3, T, A, G, 0.1, scratch, out), facet::Status::kOk);
  for (double v : out) EXPECT_NEAR(v, 0.5, 1e-12);
  std::vector<double> small(2);
  EXPECT_EQ(facet::evaluate_dominance(segs, 2, 3, T, A, G, 0.1, scratch, small), facet::Status::kBufferSize);
  EXPECT_EQ(facet::evaluate_dominance(segs, 2, 3, T, A, G, 0.1, small, out), facet::Status::kBufferSize);
  EXPECT_EQ(facet::evaluate_dominance(segs, 3, 3, T, A, G, 0.1, scratch, out), facet::Status::kBufferSize);
  EXPECT_EQ(facet::evaluate_dominance({}, 2, 3, T, A, G, 0.1, scratch, out), facet::Status::kInvalidArgument);
  const std::vector<facet::DominanceSegment> bad = {{2, 0.0, 0.2}};
  EXPECT_EQ(facet::evaluate_dominance(bad, 2, 3, T, A, G, 0.1, scratch, out), facet::Status::kInvalidArgument);
  EXPECT_EQ(facet::evaluate_dominance(segs, 2, 3, T, A, G, NAN, scratch, out), facet::Status::kNonFinite);
  const std::vector<facet::DominanceSegment> nan_seg = {{0, 0.0, NAN}};
  EXPECT_EQ(facet::evaluate_dominance(nan_seg, 2, 3, T, A, G, 0.1, scratch, out), facet::Status::kNonFinite);
  const std::vector<float> zero(2 * 3, 0.0f);
  EXPECT_EQ(facet::evaluate_dominance(segs, 2, 3, T, zero, G, 0.1, scratch, out), facet::Status::kInvalidArgument);
}

// The segments: the lead, gaps and tail are silence; unknown classes (-1) too.
TEST(Dominance, SegmentsCoverTheUtterance) {
  const std::vector<facet::TimedPhoneme> phones = {{"a", 0.1, 0.2}, {"b", 0.2, 0.3}, {"c", 0.5, 0.6}};
  const std::vector<int32_t> cls = {3, -1, 2};
  const std::vector<facet::DominanceSegment> s = facet::dominance_segments(phones, cls, 0, 0.8);
  ASSERT_EQ(s.size(), 6u);
  const uint32_t want_cls[6] = {0, 3, 0, 0, 2, 0};
  const double want_start[6] = {0.0, 0.1, 0.2, 0.3, 0.5, 0.6}, want_end[6] = {0.1, 0.2, 0.3, 0.5, 0.6, 0.8};
  for (size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(s[i].class_index, want_cls[i]) << i;
    EXPECT_DOUBLE_EQ(s[i].start_s, want_start[i]) << i;
    EXPECT_DOUBLE_EQ(s[i].end_s, want_end[i]) << i;
  }
}

// Assets with a broken dominance model are refused at load.
TEST(Dominance, BadModelsAreRefused) {
  const facet::format::Asset good = dominance_asset();
  facet::Avatar a;
  facet::format::Asset bad = good;
  bad.phonemes.dominance_weights[2] = 0.0f;
  EXPECT_EQ(facet::Avatar::create(bad, &a).status, facet::Status::kInvalidAsset);
  bad = good;
  bad.phonemes.dominance_timing[0] = 0.7f;
  EXPECT_EQ(facet::Avatar::create(bad, &a).status, facet::Status::kInvalidAsset);
  bad = good;
  bad.phonemes.dominance_timing.pop_back();
  EXPECT_EQ(facet::Avatar::create(bad, &a).status, facet::Status::kInvalidAsset);
  EXPECT_TRUE(facet::Avatar::create(good, &a).ok());
}

}  // namespace
