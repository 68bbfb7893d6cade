// Phoneme classes (step 7a): the English table maps the Mandarin symbols in by mouth shape.
#include <gtest/gtest.h>

#include "facet/exporter/phoneme_classes.h"

namespace facet::exporter {
namespace {

std::string class_of(const PhonemeClassTable& t, const std::string& symbol) {
  const int c = t.classify(symbol);
  return c < 0 ? std::string("<unknown>") : t.class_names[static_cast<size_t>(c)];
}

TEST(PhonemeClasses, EnglishSubjectUnderstandsMandarinSymbols) {
  const PhonemeClassTable plain = english_phoneme_classes();
  const PhonemeClassTable t = phoneme_classes_for_language("en");
  EXPECT_EQ(t.class_names, plain.class_names);   // no new classes, only new symbols
  EXPECT_GT(t.inventory.size(), plain.inventory.size());
  EXPECT_EQ(plain.classify("o"), -1);
  EXPECT_EQ(class_of(t, "o"), "vowel_back_rounded");
  EXPECT_EQ(class_of(t, "ts.h"), "postalveolar");
  EXPECT_EQ(class_of(t, "iou"), "approximant_j");
  EXPECT_EQ(class_of(t, "uo"), "approximant_w");
  // English symbols keep their English class.
  EXPECT_EQ(class_of(t, "S"), class_of(plain, "S"));
  EXPECT_EQ(class_of(t, "i:"), "vowel_close_front");
}

TEST(PhonemeClasses, EveryMandarinSymbolHasAnEnglishClass) {
  const PhonemeClassTable cmn = mandarin_phoneme_classes();
  const PhonemeClassTable t = phoneme_classes_for_language("en");
  for (const auto& [symbol, c] : cmn.inventory) {
    (void)c;
    EXPECT_GE(t.classify(symbol), 0) << symbol;
  }
  // Symbols stay unique.
  for (size_t i = 0; i < t.inventory.size(); ++i)
    for (size_t j = i + 1; j < t.inventory.size(); ++j) EXPECT_NE(t.inventory[i].first, t.inventory[j].first);
}

TEST(PhonemeClasses, MandarinCorpusKeepsThePapersClasses) {
  EXPECT_EQ(phoneme_classes_for_language("cmn").class_names.size(), 29u);
}

}  // namespace
}  // namespace facet::exporter
