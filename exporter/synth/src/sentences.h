// Internal: the built-in sentences the synthetic subject speaks (written for Facet; phonetically
// varied English, and Mandarin in tone-numbered pinyin for the voice cmn-latn-pinyin).
#pragma once

#include <string>
#include <vector>

namespace facet::exporter::synth {

const std::vector<std::string>& english_sentences();
const std::vector<std::string>& mandarin_sentences();

}  // namespace facet::exporter::synth
