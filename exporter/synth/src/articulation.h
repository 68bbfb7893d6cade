// Internal: the synthetic subject's articulation model — per phoneme a target and a dominance for
// each articulation channel, blended over time with the dominance functions of Cohen & Massaro
// (1993, "Modeling coarticulation in synthetic visual speech"):
//   D_i(t) = alpha_i * exp(-theta_i * max(0, |t - c_i| - plateau_i)),
//   z(t) = sum_i D_i(t) T_i / sum_i D_i(t),
// with separate anticipatory (before the centre) and carry-over rates. This is deliberately not
// the Gaussian-trajectory model of the paper (Ezzat et al.), so the exporter learns something it
// was not handed. The exporter's optional dominance model (FACET_talking_head 1.3) is of this
// family, over PDM modes and texture weights instead of these channels: docs/synth-decisions.md #4.
#pragma once

#include <string>
#include <vector>

#include "facet/alignment.h"
#include "facet/exporter/corpus.h"

namespace facet::exporter::synth {

constexpr int kChannels = 7;   // order as facet::exporter::Articulation

struct ArticulatoryTarget {
  float value[kChannels] = {};
  float dominance[kChannels] = {};
};

// The targets of one espeak-ng phoneme (English or Mandarin); a diphthong yields several sub-targets
// spread evenly over its interval. Unknown symbols are classified by their letters.
std::vector<ArticulatoryTarget> phoneme_targets(const std::string& symbol);

class ArticulationTrack {
 public:
  // `jaw_scale` scales the jaw channel (speaker/utterance variation, about 0.9..1.1).
  ArticulationTrack(const std::vector<TimedPhoneme>& phonemes, double jaw_scale);
  Articulation at(double t_s) const;

 private:
  struct Segment {
    double centre, plateau, rate_before, rate_after;
    double rate_scale[kChannels];
    ArticulatoryTarget target;
  };
  std::vector<Segment> segments_;
  double jaw_scale_;
};

}  // namespace facet::exporter::synth
