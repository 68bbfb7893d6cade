// The phoneme symbols a corpus alignment may use (docs/corpus-format.md, "Phoneme symbols").
//
// The espeak-ng lists are the mnemonics espeak-ng 1.51 names in its phoneme events for the voices
// en and cmn-latn-pinyin (collected from its output over every pinyin syllable and a phonetically
// broad English text, plus the remaining mnemonics of its English phoneme table).
#include <algorithm>
#include <cstring>

#include "facet/exporter/corpus.h"

namespace facet::exporter {
namespace {

constexpr const char* kEspeakEnglish[] = {
    "0", "3", "3:", ";", "@", "@2", "@5", "@L", "@r", "A:", "A@", "D", "E", "I", "I#", "I2", "N", "O:",
    "O@", "OI", "S", "T", "U", "U@", "V", "Z", "a", "a#", "aI", "aI@", "aI3", "aU", "aU@", "aa", "b",
    "d", "dZ", "e", "e@", "eI", "f", "g", "h", "i", "i:", "i@", "i@3", "j", "k", "l", "m", "n", "o@",
    "oU", "p", "r", "r-", "s", "t", "t#", "tS", "u:", "v", "w", "x", "z", "?", "n-", "l-", "m-"};

constexpr const char* kEspeakMandarin[] = {
    ";", "@", "@r", "A", "Au", "N", "S;", "X", "a", "ai", "ei", "f", "i", "i.", "iA", "iE", "i[",
    "io", "iou", "j", "k", "kh", "l", "m", "n", "o", "o-", "ong", "ou", "p", "ph", "s", "s.", "t",
    "tS;", "tS;h", "th", "ts", "ts.", "ts.h", "tsh", "u", "u@", "ua", "uai", "uei", "uo", "v", "w",
    "y", "y&", "y@", "yE", "yu", "z."};

constexpr const char* kArpabetBase[] = {
    "AA", "AE", "AH", "AO", "AW", "AY", "B", "CH", "D", "DH", "EH", "ER", "EY", "F", "G", "HH", "IH",
    "IY", "JH", "K", "L", "M", "N", "NG", "OW", "OY", "P", "R", "S", "SH", "T", "TH", "UH", "UW", "V",
    "W", "Y", "Z", "ZH"};

template <size_t N>
bool contains(const char* const (&list)[N], const std::string& s) {
  return std::any_of(std::begin(list), std::end(list), [&s](const char* x) { return s == x; });
}

}  // namespace

const char* phoneme_set_name(PhonemeSet set) {
  switch (set) {
    case PhonemeSet::kEspeakNg: return "espeak-ng";
    case PhonemeSet::kArpabet: return "arpabet";
    case PhonemeSet::kInvalid: break;
  }
  return "invalid";
}

bool is_known_phoneme(PhonemeSet set, const std::string& language, const std::string& symbol) {
  if (symbol == kSilenceSymbol) return true;
  switch (set) {
    case PhonemeSet::kEspeakNg:
      if (language == "cmn" || language.rfind("cmn", 0) == 0 || language == "zh")
        return contains(kEspeakMandarin, symbol);
      return contains(kEspeakEnglish, symbol);
    case PhonemeSet::kArpabet: {
      std::string base = symbol;
      if (!base.empty() && base.back() >= '0' && base.back() <= '2') base.pop_back();
      return contains(kArpabetBase, base);
    }
    case PhonemeSet::kInvalid: break;
  }
  return false;
}

}  // namespace facet::exporter
