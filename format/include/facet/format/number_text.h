// facet/format/number_text.h — a command-line value as a whole number, strictly: decimal digits
// only (no sign, blank, fraction or exponent), within [lo, hi]. The tools refuse "-1", "1.5",
// "12abc" and values out of range with this instead of reading them as something else.
#pragma once

#include <cstdint>
#include <string_view>

namespace facet::format {

inline bool parse_whole_number(std::string_view text, uint64_t lo, uint64_t hi, uint64_t* out) {
  if (text.empty() || text.size() > 19) return false;   // 19 digits cannot overflow 64 bits
  uint64_t v = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return false;
    v = 10 * v + static_cast<uint64_t>(c - '0');
  }
  if (v < lo || v > hi) return false;
  *out = v;
  return true;
}

}  // namespace facet::format
