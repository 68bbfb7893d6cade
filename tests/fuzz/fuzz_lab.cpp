// libFuzzer harness for the HTK .lab alignment parser (facet::parse_htk_lab, sdk/alignment.h).
// What parses is written back with write_htk_lab and parsed again (exercised; gaps become
// extra silence intervals, so counts are not compared).
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "facet/alignment.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::vector<facet::TimedPhoneme> phones;
  std::vector<uint32_t> lines;
  const facet::format::Error err = facet::parse_htk_lab(text, "fuzz.lab", &phones, &lines);
  if (!err.ok()) {
    (void)err.to_string();
    return 0;
  }
  if (lines.size() != phones.size()) __builtin_trap();
  std::vector<facet::TimedPhoneme> back;
  (void)facet::parse_htk_lab(facet::write_htk_lab(phones), "again.lab", &back);
  return 0;
}
