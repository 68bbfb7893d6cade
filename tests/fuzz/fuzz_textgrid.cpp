// libFuzzer harness for the Praat TextGrid parser (facet::parse_textgrid, sdk/alignment.h),
// "phones" tier and another tier name.
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "facet/alignment.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::vector<facet::TimedPhoneme> phones;
  std::vector<uint32_t> lines;
  facet::format::Error err = facet::parse_textgrid(text, "fuzz.TextGrid", &phones, "phones", &lines);
  if (err.ok()) {
    if (lines.size() != phones.size()) __builtin_trap();
    for (const facet::TimedPhoneme& p : phones)
      if (!(p.start_s <= p.end_s)) __builtin_trap();  // the parser promises ordered intervals
  } else {
    (void)err.to_string();
  }
  err = facet::parse_textgrid(text, "fuzz.TextGrid", &phones, "words", nullptr);
  (void)err;
  return 0;
}
