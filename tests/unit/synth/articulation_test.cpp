// The synthetic subject's articulation model: phoneme targets, coarticulation, smoothness.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "articulation.h"

namespace facet::exporter::synth {
namespace {

std::vector<TimedPhoneme> seq(const std::vector<std::pair<const char*, double>>& phones) {
  std::vector<TimedPhoneme> out;
  double t = 0;
  for (const auto& [s, d] : phones) {
    out.push_back(TimedPhoneme{s, t, t + d});
    t += d;
  }
  return out;
}

TEST(Articulation, TargetsOfBilabialsAndOpenVowels) {
  // "sil a p a sil": the lips close on p, the jaw opens on a.
  const ArticulationTrack track(seq({{"sil", 0.2}, {"a", 0.15}, {"p", 0.09}, {"a", 0.15}, {"sil", 0.2}}), 1.0);
  const Articulation on_p = track.at(0.2 + 0.15 + 0.045);
  const Articulation on_a = track.at(0.2 + 0.075);
  EXPECT_GT(on_p.lip_closure, 0.8f);
  EXPECT_LT(on_a.lip_closure, 0.4f);
  EXPECT_GT(on_a.jaw_open, 0.5f);
  EXPECT_LT(on_p.jaw_open, on_a.jaw_open - 0.2f);
  const Articulation rest = track.at(0.02);
  EXPECT_LT(rest.jaw_open, 0.1f);
}

TEST(Articulation, NeighboursShowThroughAConsonant) {
  // The same s before a rounded and before a spread vowel: anticipatory coarticulation.
  const ArticulationTrack before_u(seq({{"sil", 0.2}, {"s", 0.1}, {"u:", 0.2}, {"sil", 0.2}}), 1.0);
  const ArticulationTrack before_i(seq({{"sil", 0.2}, {"s", 0.1}, {"i:", 0.2}, {"sil", 0.2}}), 1.0);
  const double centre_s = 0.25;
  EXPECT_GT(before_u.at(centre_s).lip_round, before_i.at(centre_s).lip_round + 0.1f);
  EXPECT_GT(before_i.at(centre_s).lip_spread, before_u.at(centre_s).lip_spread + 0.1f);
  // The vowels themselves reach their own targets.
  EXPECT_GT(before_u.at(0.4).lip_round, 0.7f);
  EXPECT_GT(before_i.at(0.4).lip_spread, 0.6f);
  // Dental fricative: the tongue tip between the teeth; labiodental: teeth showing.
  const ArticulationTrack th(seq({{"sil", 0.2}, {"T", 0.12}, {"i:", 0.2}}), 1.0);
  EXPECT_GT(th.at(0.26).tongue_protrusion, 0.6f);
  const ArticulationTrack f(seq({{"sil", 0.2}, {"f", 0.12}, {"a", 0.2}}), 1.0);
  EXPECT_GT(f.at(0.26).teeth_show, 0.6f);
}

TEST(Articulation, DiphthongsMoveWithinTheirInterval) {
  const ArticulationTrack track(seq({{"sil", 0.2}, {"aI", 0.3}, {"sil", 0.2}}), 1.0);
  const Articulation start = track.at(0.2 + 0.06), end = track.at(0.2 + 0.26);
  EXPECT_GT(start.jaw_open, end.jaw_open + 0.15f);
  EXPECT_GT(end.lip_spread, start.lip_spread + 0.1f);
}

TEST(Articulation, ChannelsAreBoundedAndSmooth) {
  const ArticulationTrack track(
      seq({{"sil", 0.2}, {"h", 0.05}, {"@", 0.06}, {"l", 0.05}, {"oU", 0.2}, {"w", 0.06}, {"3:", 0.15},
           {"l", 0.05}, {"d", 0.06}, {"sil", 0.3}}),
      1.1);
  Articulation prev = track.at(0);
  for (double t = 0.001; t < 1.2; t += 0.001) {
    const Articulation a = track.at(t);
    const float now[7] = {a.jaw_open, a.lip_round, a.lip_spread, a.lip_closure, a.tongue_height,
                          a.tongue_protrusion, a.teeth_show};
    const float before[7] = {prev.jaw_open, prev.lip_round, prev.lip_spread, prev.lip_closure,
                             prev.tongue_height, prev.tongue_protrusion, prev.teeth_show};
    for (int c = 0; c < 7; ++c) {
      EXPECT_GE(now[c], 0.0f);
      EXPECT_LE(now[c], 1.0f);
      EXPECT_LT(std::abs(now[c] - before[c]), 0.05f) << "channel " << c << " at " << t;
    }
    prev = a;
  }
}

TEST(Articulation, UnknownSymbolsStillHaveTargets) {
  EXPECT_FALSE(phoneme_targets("zz-unknown").empty());
  EXPECT_EQ(phoneme_targets("aI").size(), 2u);
  EXPECT_EQ(phoneme_targets("uai").size(), 3u);
}

}  // namespace
}  // namespace facet::exporter::synth
