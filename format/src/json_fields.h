// Typed, checked access to JSON members with JSON-pointer error messages. These functions are
// the executable form of the FACET_talking_head schema rules (required members, types, ranges):
// the reader applies them to every member it uses. Internal to facet_format.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "facet/format/error.h"

namespace facet::format::detail {

using Json = nlohmann::json;

// `obj[key]` when obj is an object holding key, else nullptr.
const Json* member(const Json& obj, const char* key);

// Unsigned integer member in [0, max]. Missing: error when required, else *out = fallback.
// Wrong type: kInvalidValue; above max: `above_max` (kIndexOutOfRange for indices,
// kLimitExceeded for sizes).
Error get_uint(const Json& obj, const char* key, const std::string& ptr, uint64_t max, uint64_t* out,
               bool required = true, uint64_t fallback = 0, ErrorCode above_max = ErrorCode::kIndexOutOfRange);
Error get_u32(const Json& obj, const char* key, const std::string& ptr, uint64_t max, uint32_t* out,
              bool required = true, uint32_t fallback = 0, ErrorCode above_max = ErrorCode::kIndexOutOfRange);
// Finite number member.
Error get_number(const Json& obj, const char* key, const std::string& ptr, double* out, bool required = true,
                 double fallback = 0.0);
Error get_string(const Json& obj, const char* key, const std::string& ptr, std::string* out, bool required = true);
Error get_array(const Json& obj, const char* key, const std::string& ptr, const Json** out, bool required = true);
Error get_object(const Json& obj, const char* key, const std::string& ptr, const Json** out, bool required = true);
// Array member of exactly n finite numbers.
Error get_numbers(const Json& obj, const char* key, const std::string& ptr, size_t n, double* out);
// Array member of exactly n unsigned integers each in [1, max].
Error get_sizes(const Json& obj, const char* key, const std::string& ptr, size_t n, uint64_t max, uint32_t* out);

// Where and why a JSON text that does not parse fails: "line L, column C (byte B): what the
// parser expected" (B counts from the text's first byte, 0-based), text after the document
// included. Call it only for a text that failed to parse.
std::string json_syntax_error(const char* text, size_t size);

// Largest nesting depth of arrays/objects in a JSON text (strings skipped), computed without
// parsing, so hostile nesting is refused before any recursive code sees it.
size_t json_nesting_depth(const char* text, size_t size);

}  // namespace facet::format::detail
