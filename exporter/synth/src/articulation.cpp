// The dominance-function articulation model (articulation.h).
#include "articulation.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace facet::exporter::synth {
namespace {

enum Ch { kJaw = 0, kRound, kSpread, kClosure, kTongueHeight, kTongueProtrusion, kTeeth };

// Vowel: jaw, round, spread, tongue height; dominance of the lip/jaw channels strong, others weak.
ArticulatoryTarget vowel(float jaw, float round, float spread, float tongue = 0.1f) {
  ArticulatoryTarget t;
  const float v[kChannels] = {jaw, round, spread, 0.0f, tongue, 0.0f, 0.0f};
  const float d[kChannels] = {1.0f, 1.0f, 1.0f, 1.2f, 0.5f, 0.6f, 0.5f};
  std::copy(v, v + kChannels, t.value);
  std::copy(d, d + kChannels, t.dominance);
  return t;
}

// Consonant: the channels it defines get high dominance, the rest low (the neighbours' vowels show
// through: that is the coarticulation).
ArticulatoryTarget consonant(std::initializer_list<std::pair<Ch, float>> defined, float jaw = 0.15f,
                             float jaw_dominance = 0.35f) {
  ArticulatoryTarget t;
  const float low[kChannels] = {0.35f, 0.25f, 0.25f, 0.3f, 0.3f, 0.4f, 0.3f};
  std::copy(low, low + kChannels, t.dominance);
  t.value[kJaw] = jaw;
  t.dominance[kJaw] = jaw_dominance;
  for (const auto& [ch, value] : defined) {
    t.value[ch] = value;
    t.dominance[ch] = ch == kClosure ? 4.0f : 2.5f;
  }
  return t;
}

const std::map<std::string, std::vector<ArticulatoryTarget>>& table() {
  static const std::map<std::string, std::vector<ArticulatoryTarget>> t = [] {
    std::map<std::string, std::vector<ArticulatoryTarget>> m;
    const ArticulatoryTarget a = vowel(0.75f, 0.0f, 0.25f), aa = vowel(0.9f, 0.0f, 0.05f);
    const ArticulatoryTarget o_open = vowel(0.7f, 0.35f, 0.0f), o = vowel(0.5f, 0.7f, 0.0f);
    const ArticulatoryTarget schwa = vowel(0.35f, 0.0f, 0.05f), v = vowel(0.6f, 0.0f, 0.1f);
    const ArticulatoryTarget e = vowel(0.5f, 0.0f, 0.45f, 0.25f), ih = vowel(0.25f, 0.0f, 0.6f, 0.3f);
    const ArticulatoryTarget ii = vowel(0.15f, 0.0f, 0.85f, 0.4f), uh = vowel(0.3f, 0.6f, 0.0f);
    const ArticulatoryTarget uu = vowel(0.2f, 0.95f, 0.0f), yy = vowel(0.2f, 0.85f, 0.0f, 0.35f);
    const ArticulatoryTarget er = vowel(0.35f, 0.3f, 0.0f, 0.3f), apical = vowel(0.2f, 0.0f, 0.3f, 0.55f);
    for (const char* s : {"a", "a#"}) m[s] = {a};
    for (const char* s : {"aa", "A:", "A@", "A"}) m[s] = {aa};
    m["0"] = {o_open};
    for (const char* s : {"O:", "O@", "O", "o@", "o", "o-"}) m[s] = {o};
    for (const char* s : {"@", "@2", "@5", "3", "@r"}) m[s] = {schwa};
    m["V"] = {v};
    m["3:"] = {er};
    for (const char* s : {"E", "e"}) m[s] = {e};
    for (const char* s : {"I", "I#", "I2", "i"}) m[s] = {ih};
    for (const char* s : {"i:"}) m[s] = {ii};
    for (const char* s : {"i.", "i["}) m[s] = {apical};
    for (const char* s : {"U"}) m[s] = {uh};
    for (const char* s : {"u:", "u"}) m[s] = {uu};
    for (const char* s : {"y", "y&", "yu"}) m[s] = {yy};
    m["@L"] = {vowel(0.3f, 0.0f, 0.0f, 0.8f)};
    // Diphthongs and Mandarin compound finals: sub-targets in order.
    m["aI"] = {a, ih};
    m["aI@"] = {a, ih, schwa};
    m["aI3"] = {a, ih, schwa};
    m["aU"] = {a, uh};
    m["aU@"] = {a, uh, schwa};
    m["oU"] = {vowel(0.45f, 0.55f, 0.0f), uh};
    m["eI"] = {e, ih};
    m["OI"] = {o, ih};
    m["i@"] = {ii, schwa};
    m["i@3"] = {ii, schwa};
    m["e@"] = {e, schwa};
    m["U@"] = {uh, schwa};
    m["ai"] = {a, ih};
    m["ei"] = {e, ih};
    m["Au"] = {aa, uh};
    m["ou"] = {o, uh};
    m["u@"] = {uu, schwa};
    m["ua"] = {uu, a};
    m["uo"] = {uu, o};
    m["uai"] = {uu, a, ih};
    m["uei"] = {uu, e, ih};
    m["iA"] = {ii, aa};
    m["iE"] = {ii, e};
    m["io"] = {ii, o};
    m["iou"] = {ii, o, uh};
    m["yE"] = {yy, e};
    m["y@"] = {yy, schwa};
    m["ong"] = {uh, vowel(0.25f, 0.4f, 0.0f)};
    // Consonants.
    // Bilabials and labiodentals raise the jaw as well (the lips meet / touch the upper teeth).
    for (const char* s : {"p", "b", "m", "ph", "m-"}) m[s] = {consonant({{kClosure, 1.0f}}, 0.08f, 1.0f)};
    for (const char* s : {"f", "v"}) m[s] = {consonant({{kTeeth, 0.9f}, {kClosure, 0.35f}}, 0.1f, 0.9f)};
    for (const char* s : {"T", "D"}) m[s] = {consonant({{kTongueProtrusion, 1.0f}, {kTeeth, 0.5f}}, 0.22f)};
    for (const char* s : {"t", "d", "n", "l", "t#", "th", "n-", "l-"}) m[s] = {consonant({{kTongueHeight, 1.0f}}, 0.15f)};
    for (const char* s : {"s", "z", "ts", "tsh"})
      m[s] = {consonant({{kTongueHeight, 0.9f}, {kTeeth, 0.6f}}, 0.08f, 0.8f)};
    for (const char* s : {"S", "Z", "tS", "dZ", "S;", "tS;", "tS;h", "s.", "ts.", "ts.h", "z."})
      m[s] = {consonant({{kRound, 0.55f}, {kTeeth, 0.6f}, {kTongueHeight, 0.6f}}, 0.12f)};
    for (const char* s : {"k", "g", "N", "x", "X", "kh"}) m[s] = {consonant({{kTongueHeight, 0.1f}}, 0.25f)};
    m["h"] = {consonant({}, 0.3f)};
    for (const char* s : {"r", "r-"}) m[s] = {consonant({{kRound, 0.45f}}, 0.2f)};
    m["w"] = {consonant({{kRound, 1.0f}}, 0.1f)};
    for (const char* s : {"j", ";"}) m[s] = {consonant({{kSpread, 0.5f}, {kTongueHeight, 0.4f}}, 0.15f)};
    m["?"] = {consonant({}, 0.15f)};
    // Silence: mouth closed and relaxed.
    ArticulatoryTarget sil;
    const float sv[kChannels] = {0.02f, 0.0f, 0.0f, 0.6f, 0.0f, 0.0f, 0.0f};
    const float sd[kChannels] = {1.5f, 1.2f, 1.2f, 1.5f, 1.2f, 1.2f, 1.2f};
    std::copy(sv, sv + kChannels, sil.value);
    std::copy(sd, sd + kChannels, sil.dominance);
    m[kSilenceSymbol] = {sil};
    return m;
  }();
  return t;
}

}  // namespace

std::vector<ArticulatoryTarget> phoneme_targets(const std::string& symbol) {
  const auto& t = table();
  auto it = t.find(symbol);
  if (it != t.end()) return it->second;
  // Unknown: classify by the first letter.
  const char c = symbol.empty() ? '_' : symbol[0];
  const std::string key = std::string(1, c);
  it = t.find(key);
  if (it != t.end()) return it->second;
  return t.at("@");
}

ArticulationTrack::ArticulationTrack(const std::vector<TimedPhoneme>& phonemes, double jaw_scale)
    : jaw_scale_(jaw_scale) {
  for (const TimedPhoneme& p : phonemes) {
    const std::vector<ArticulatoryTarget> targets = phoneme_targets(p.symbol);
    const double dur = std::max(1e-3, p.end_s - p.start_s);
    const double part = dur / static_cast<double>(targets.size());
    const bool pause = p.symbol == kSilenceSymbol;
    for (size_t k = 0; k < targets.size(); ++k) {
      Segment s;
      s.centre = p.start_s + part * (static_cast<double>(k) + 0.5);
      // A pause holds its posture over its whole interval (less 60 ms for the transitions).
      s.plateau = pause ? std::max(0.3 * part, 0.5 * part - 0.06) : 0.3 * part;
      // Anticipation reaches a little further than carry-over; both scale with the phone's length.
      s.rate_before = 1.0 / (0.25 * part + 0.02);
      s.rate_after = 1.0 / (0.22 * part + 0.018);
      s.target = targets[k];
      // A strongly dominant channel (a consonant's constriction) falls off faster: it is reached
      // and released quickly, and does not drag its neighbours towards it.
      for (int c = 0; c < kChannels; ++c) s.rate_scale[c] = s.target.dominance[c] >= 2.0f ? 1.8 : 1.0;
      segments_.push_back(s);
    }
  }
}

Articulation ArticulationTrack::at(double t) const {
  double num[kChannels] = {}, den[kChannels] = {};
  for (const Segment& s : segments_) {
    const double tau = t - s.centre;
    const double far = std::max(0.0, std::abs(tau) - s.plateau);
    const double rate = tau < 0 ? s.rate_before : s.rate_after;
    if (far * rate > 12.0) continue;
    for (int c = 0; c < kChannels; ++c) {
      const double d = s.target.dominance[c] * std::exp(-rate * s.rate_scale[c] * far);
      num[c] += d * s.target.value[c];
      den[c] += d;
    }
  }
  float out[kChannels];
  for (int c = 0; c < kChannels; ++c) {
    // A faint rest posture keeps the blend defined far from every segment.
    const double rest = c == kClosure ? 0.6 : (c == kJaw ? 0.02 : 0.0);
    out[c] = static_cast<float>(std::clamp((num[c] + 1e-4 * rest) / (den[c] + 1e-4), 0.0, 1.0));
  }
  Articulation a;
  a.jaw_open = std::min(1.0f, static_cast<float>(out[kJaw] * jaw_scale_));
  a.lip_round = out[kRound];
  a.lip_spread = out[kSpread];
  a.lip_closure = out[kClosure];
  a.tongue_height = out[kTongueHeight];
  a.tongue_protrusion = out[kTongueProtrusion];
  a.teeth_show = out[kTeeth];
  return a;
}

}  // namespace facet::exporter::synth
