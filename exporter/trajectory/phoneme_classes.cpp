// Step 7a — phoneme classes (paper section 4; Ezzat et al. 2002 train one Gaussian per class).
#include "facet/exporter/phoneme_classes.h"

#include <algorithm>
#include <initializer_list>

namespace facet::exporter {
namespace {

struct ClassDef {
  const char* name;
  const char* neighbour;
  std::initializer_list<const char*> primary;   // espeak-ng mnemonics
  std::initializer_list<const char*> alias;     // ARPAbet (English) or pinyin (Mandarin)
};

// The symbols of the preferred list go in first; the other list's symbols follow unless they
// clash (the same string naming another sound, e.g. espeak-ng "S" = ARPAbet "SH").
PhonemeClassTable build(std::initializer_list<ClassDef> defs, bool alias_first) {
  PhonemeClassTable t;
  for (const ClassDef& d : defs) t.class_names.emplace_back(d.name);
  for (const ClassDef& d : defs) t.neighbour.push_back(t.class_index(d.neighbour));
  t.silence_class = static_cast<uint32_t>(t.class_index("sil"));
  for (int pass = 0; pass < 2; ++pass) {
    uint32_t c = 0;
    for (const ClassDef& d : defs) {
      const bool use_alias = (pass == 0) == alias_first;
      for (const char* s : use_alias ? d.alias : d.primary) {
        const bool dup = std::any_of(t.inventory.begin(), t.inventory.end(),
                                     [s](const auto& e) { return e.first == s; });
        if (!dup) t.inventory.emplace_back(s, c);
      }
      ++c;
    }
  }
  return t;
}

bool is_silence_label(const std::string& s) {
  return s.empty() || s == "sil" || s == "sp" || s == "spn" || s == "SIL" || s == "_" ||
         s == "_:" || s == "_|" || s == "pau" || s == "<eps>";
}

}  // namespace

int PhonemeClassTable::class_index(const std::string& name) const {
  for (size_t i = 0; i < class_names.size(); ++i)
    if (class_names[i] == name) return static_cast<int>(i);
  return -1;
}

int PhonemeClassTable::inventory_entry(const std::string& symbol) const {
  for (size_t i = 0; i < inventory.size(); ++i)
    if (inventory[i].first == symbol) return static_cast<int>(i);
  std::string base = symbol;
  while (!base.empty() && base.back() >= '0' && base.back() <= '2') base.pop_back();
  if (base != symbol)
    for (size_t i = 0; i < inventory.size(); ++i)
      if (inventory[i].first == base) return static_cast<int>(i);
  return -1;
}

int PhonemeClassTable::classify(const std::string& symbol) const {
  if (is_silence_label(symbol)) return static_cast<int>(silence_class);
  const int e = inventory_entry(symbol);
  return e < 0 ? -1 : static_cast<int>(inventory[static_cast<size_t>(e)].second);
}

uint32_t PhonemeClassTable::add_symbol_class(const std::string& symbol, int near) {
  class_names.push_back("extra:" + symbol);
  neighbour.push_back(near >= 0 ? near : static_cast<int>(silence_class));
  const uint32_t c = static_cast<uint32_t>(class_names.size() - 1);
  inventory.emplace_back(symbol, c);
  return c;
}

PhonemeClassTable english_phoneme_classes(bool arpabet_first) {
  return build(
      {
          {"sil", "sil", {"sil", ";"}, {}},
          {"bilabial", "labiodental", {"p", "b", "m", "m-"}, {"P", "B", "M"}},
          {"labiodental", "bilabial", {"f", "v"}, {"F", "V"}},
          {"dental", "alveolar", {"T", "D"}, {"TH", "DH"}},
          {"alveolar", "dental", {"t", "d", "n", "t#", "n-"}, {"T", "D", "N"}},
          {"lateral", "alveolar", {"l", "l-", "@L"}, {"L"}},
          {"sibilant", "postalveolar", {"s", "z"}, {"S", "Z"}},
          {"postalveolar", "sibilant", {"S", "Z", "tS", "dZ"}, {"SH", "ZH", "CH", "JH"}},
          {"velar", "glottal", {"k", "g", "N", "x"}, {"K", "G", "NG"}},
          {"glottal", "vowel_mid_central", {"h", "?"}, {"HH"}},
          {"rhotic", "vowel_mid_central", {"r", "r-", "3", "3:", "@r"}, {"R", "ER"}},
          {"approximant_w", "vowel_close_rounded", {"w"}, {"W"}},
          {"approximant_j", "vowel_close_front", {"j"}, {"Y"}},
          {"vowel_open", "vowel_mid_front",
           {"a", "a#", "aa", "A:", "A@", "aI", "aI@", "aI3", "aU", "aU@", "V"}, {"AA", "AE", "AW", "AY"}},
          {"vowel_mid_front", "vowel_close_front", {"E", "e", "e@", "eI"}, {"EH", "EY"}},
          {"vowel_close_front", "vowel_mid_front", {"i", "i:", "i@", "i@3", "I", "I#", "I2"}, {"IH", "IY"}},
          {"vowel_mid_central", "vowel_open", {"@", "@2", "@5"}, {"AH"}},
          {"vowel_back_rounded", "vowel_close_rounded", {"0", "O:", "O@", "OI", "o@", "oU"},
           {"AO", "OW", "OY"}},
          {"vowel_close_rounded", "vowel_back_rounded", {"u:", "U", "U@"}, {"UH", "UW"}},
      },
      arpabet_first);
}

PhonemeClassTable mandarin_phoneme_classes() {
  // The 29 classes; espeak-ng cmn-latn-pinyin mnemonics first, then pinyin spellings (skipped
  // where they would clash with an espeak-ng symbol, e.g. pinyin "j" vs espeak-ng's glide "j").
  return build(
      {
          {"sil", "sil", {"sil", ";"}, {}},
          {"b_p_m", "f", {"p", "ph", "m"}, {"b"}},
          {"f", "b_p_m", {"f"}, {}},
          {"d_t", "n_l", {"t", "th"}, {"d"}},
          {"n_l", "d_t", {"n", "l"}, {}},
          {"g_k_h", "sil", {"k", "kh", "X"}, {"g", "h"}},
          {"j_q_x", "z_c_s", {"tS;", "tS;h", "S;"}, {"j", "q", "x"}},
          {"zh_ch_sh_r", "z_c_s", {"ts.", "ts.h", "s.", "z."}, {"zh", "ch", "sh", "r"}},
          {"z_c_s", "j_q_x", {"ts", "tsh", "s"}, {"z", "c"}},
          {"a", "ai", {"a", "A"}, {}},
          {"o", "ou", {"o", "o-"}, {}},
          {"e", "er", {"@"}, {"e"}},
          {"i", "i_medial", {"i"}, {}},
          {"u", "u_medial", {"u", "w"}, {}},
          {"v", "v_medial", {"y", "v"}, {"\xc3\xbc"}},
          {"ai", "a", {"ai"}, {}},
          {"ei", "e", {"ei"}, {}},
          {"ao", "a", {"Au"}, {"ao"}},
          {"ou", "o", {"ou"}, {}},
          {"an", "a", {}, {"an"}},
          {"en", "e", {}, {"en"}},
          {"ang", "a", {}, {"ang"}},
          {"eng_ng", "e", {"N"}, {"eng"}},
          {"ong", "ou", {"ong"}, {}},
          {"er", "e", {"@r"}, {"er"}},
          {"i_medial", "i", {"iA", "iE", "io", "iou", "j"},
           {"ia", "ie", "iao", "iu", "ian", "in", "iang", "ing", "iong"}},
          {"u_medial", "u", {"ua", "uai", "uei", "uo", "u@"}, {"uan", "un", "uang", "ui"}},
          {"v_medial", "v", {"yE", "y&", "y@", "yu"}, {"ue", "van", "vn"}},
          {"apical_i", "i", {"i.", "i["}, {}},
      },
      false);
}

void add_cross_language_symbols(const PhonemeClassTable& from,
                                const std::vector<std::pair<const char*, const char*>>& class_map,
                                PhonemeClassTable* to) {
  for (const auto& entry : from.inventory) {
    const std::string& symbol = entry.first;
    const uint32_t from_class = entry.second;
    const bool present = std::any_of(to->inventory.begin(), to->inventory.end(),
                                     [&](const auto& e) { return e.first == symbol; });
    if (present) continue;
    const std::string& name = from.class_names[from_class];
    for (const auto& [src, dst] : class_map) {
      if (name != src) continue;
      const int c = to->class_index(dst);
      if (c >= 0) to->inventory.emplace_back(symbol, static_cast<uint32_t>(c));
      break;
    }
  }
}

PhonemeClassTable english_with_mandarin_symbols(bool arpabet) {
  PhonemeClassTable t = english_phoneme_classes(arpabet);
  // Each Mandarin class -> the English class of the most similar mouth shape, so that a subject
  // recorded speaking English can say Mandarin (docs/exporter-decisions.md). Symbols the English
  // table already has keep their English class.
  add_cross_language_symbols(mandarin_phoneme_classes(),
                             {{"b_p_m", "bilabial"},
                              {"f", "labiodental"},
                              {"d_t", "alveolar"},
                              {"n_l", "alveolar"},
                              {"g_k_h", "velar"},
                              {"j_q_x", "postalveolar"},
                              {"zh_ch_sh_r", "postalveolar"},
                              {"z_c_s", "sibilant"},
                              {"a", "vowel_open"},
                              {"o", "vowel_back_rounded"},
                              {"e", "vowel_mid_central"},
                              {"i", "vowel_close_front"},
                              {"u", "vowel_close_rounded"},
                              {"v", "vowel_close_rounded"},
                              {"ai", "vowel_open"},
                              {"ei", "vowel_mid_front"},
                              {"ao", "vowel_open"},
                              {"ou", "vowel_back_rounded"},
                              {"an", "vowel_open"},
                              {"en", "vowel_mid_central"},
                              {"ang", "vowel_open"},
                              {"eng_ng", "velar"},
                              {"ong", "vowel_back_rounded"},
                              {"er", "rhotic"},
                              {"i_medial", "approximant_j"},
                              {"u_medial", "approximant_w"},
                              {"v_medial", "vowel_close_rounded"},
                              {"apical_i", "vowel_close_front"}},
                             &t);
  return t;
}

PhonemeClassTable phoneme_classes_for_language(const std::string& language, bool arpabet) {
  if (language == "cmn" || language == "zh" || language.rfind("cmn", 0) == 0 || language.rfind("zh", 0) == 0)
    return mandarin_phoneme_classes();
  return english_with_mandarin_symbols(arpabet);
}

}  // namespace facet::exporter
