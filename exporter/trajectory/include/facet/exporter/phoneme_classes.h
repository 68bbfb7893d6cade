// facet/exporter/phoneme_classes.h — step 7a: phoneme inventory -> viseme classes (paper section
// 4: "The Chinese phonemes can be classified into 29 species ... with the help of a look-up
// table"), for the symbols Facet corpora use.
//
// - English: classes of visually similar phonemes (bilabial, labiodental, dental, ... rounded
//   vowels) over every espeak-ng 1.51 mnemonic of voice en, plus ARPAbet aliases (Montreal Forced
//   Aligner; stress digits are dropped before lookup).
// - Mandarin: the paper's 29 classes (silence, 8 initial groups, the simple and compound finals,
//   the medial groups and the apical vowel) over espeak-ng cmn-latn-pinyin mnemonics plus pinyin
//   spellings where they do not clash with an espeak-ng symbol.
// "sil", "sp", "spn" and "" are silence.
//
//   PhonemeClassTable table = phoneme_classes_for_language("en", /*arpabet=*/false);
//   int c = table.classify("aI");            // index into table.class_names
//
// Thread safety: immutable plain data.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace facet::exporter {

struct PhonemeClassTable {
  std::vector<std::string> class_names;
  std::vector<int> neighbour;        // per class: the class to fall back to when it has no frames
  uint32_t silence_class = 0;
  std::vector<std::pair<std::string, uint32_t>> inventory;   // symbol -> class, unique symbols

  // Exact symbol, else with ARPAbet stress digits dropped; -1 if unknown. Silence labels map to
  // silence_class.
  int classify(const std::string& symbol) const;
  // Index of the inventory entry `symbol` resolves to (exact, else with the stress digits
  // dropped), or -1; silence labels are not special here.
  int inventory_entry(const std::string& symbol) const;
  // Adds a class for a symbol that is not in the table (named after it), neighbouring `near`.
  uint32_t add_symbol_class(const std::string& symbol, int near);
  int class_index(const std::string& name) const;
};

// English classes. `arpabet_first`: ARPAbet symbols take precedence where the two sets spell
// different sounds alike ("S" is /s/ in ARPAbet, /sh/ in espeak-ng; "V" /v/ vs the vowel of "cup").
PhonemeClassTable english_phoneme_classes(bool arpabet_first = false);
PhonemeClassTable mandarin_phoneme_classes();
// The English classes plus every symbol of the Mandarin table that the English one lacks, mapped
// to the English class of the most similar mouth shape (an English-trained subject speaks Mandarin).
PhonemeClassTable english_with_mandarin_symbols(bool arpabet_first = false);
// "cmn", "zh", "cmn-latn-pinyin" -> Mandarin; everything else English with the Mandarin symbols
// mapped in (english_with_mandarin_symbols; ARPAbet-first if `arpabet`).
PhonemeClassTable phoneme_classes_for_language(const std::string& language, bool arpabet = false);

}  // namespace facet::exporter
