// Checked JSON member access (see json_fields.h).
#include "json_fields.h"

#include <cmath>

namespace facet::format::detail {

const Json* member(const Json& obj, const char* key) {
  if (!obj.is_object()) return nullptr;
  auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

namespace {
Error missing(const std::string& ptr, const char* key) {
  return Error::make(ErrorCode::kMissingProperty, std::string("required property '") + key + "' is missing", ptr);
}
std::string child(const std::string& ptr, const char* key) { return ptr + "/" + key; }
}  // namespace

Error get_uint(const Json& obj, const char* key, const std::string& ptr, uint64_t max, uint64_t* out, bool required,
               uint64_t fallback, ErrorCode above_max) {
  const Json* m = member(obj, key);
  if (m == nullptr) {
    if (required) return missing(ptr, key);
    *out = fallback;
    return {};
  }
  uint64_t v = 0;
  if (m->is_number_unsigned()) {
    v = m->get<uint64_t>();
  } else if (m->is_number_integer()) {
    return Error::make(ErrorCode::kInvalidValue, "must be >= 0, is " + m->dump(), child(ptr, key));
  } else if (m->is_number_float()) {
    const double d = m->get<double>();
    if (!std::isfinite(d) || d < 0 || d != std::floor(d) || d > 9.0e15)
      return Error::make(ErrorCode::kInvalidValue, "must be a non-negative integer, is " + m->dump(), child(ptr, key));
    v = static_cast<uint64_t>(d);
  } else {
    return Error::make(ErrorCode::kInvalidValue, "must be an integer, is " + std::string(m->type_name()), child(ptr, key));
  }
  if (v > max)
    return Error::make(above_max, "value " + std::to_string(v) + " is above the maximum " + std::to_string(max), child(ptr, key));
  *out = v;
  return {};
}

Error get_u32(const Json& obj, const char* key, const std::string& ptr, uint64_t max, uint32_t* out, bool required,
              uint32_t fallback, ErrorCode above_max) {
  uint64_t v = 0;
  Error e = get_uint(obj, key, ptr, max < 0xFFFFFFFFull ? max : 0xFFFFFFFFull, &v, required, fallback, above_max);
  if (e.ok()) *out = static_cast<uint32_t>(v);
  return e;
}

Error get_number(const Json& obj, const char* key, const std::string& ptr, double* out, bool required, double fallback) {
  const Json* m = member(obj, key);
  if (m == nullptr) {
    if (required) return missing(ptr, key);
    *out = fallback;
    return {};
  }
  if (!m->is_number()) return Error::make(ErrorCode::kInvalidValue, "must be a number", child(ptr, key));
  const double d = m->get<double>();
  if (!std::isfinite(d)) return Error::make(ErrorCode::kNonFinite, "number is not finite", child(ptr, key));
  *out = d;
  return {};
}

Error get_string(const Json& obj, const char* key, const std::string& ptr, std::string* out, bool required) {
  const Json* m = member(obj, key);
  if (m == nullptr) {
    if (required) return missing(ptr, key);
    out->clear();
    return {};
  }
  if (!m->is_string()) return Error::make(ErrorCode::kInvalidValue, "must be a string", child(ptr, key));
  *out = m->get<std::string>();
  return {};
}

Error get_array(const Json& obj, const char* key, const std::string& ptr, const Json** out, bool required) {
  static const Json kEmpty = Json::array();
  const Json* m = member(obj, key);
  if (m == nullptr) {
    if (required) return missing(ptr, key);
    *out = &kEmpty;
    return {};
  }
  if (!m->is_array()) return Error::make(ErrorCode::kInvalidValue, "must be an array", child(ptr, key));
  *out = m;
  return {};
}

Error get_object(const Json& obj, const char* key, const std::string& ptr, const Json** out, bool required) {
  static const Json kEmpty = Json::object();
  const Json* m = member(obj, key);
  if (m == nullptr) {
    if (required) return missing(ptr, key);
    *out = &kEmpty;
    return {};
  }
  if (!m->is_object()) return Error::make(ErrorCode::kInvalidValue, "must be an object", child(ptr, key));
  *out = m;
  return {};
}

Error get_numbers(const Json& obj, const char* key, const std::string& ptr, size_t n, double* out) {
  const Json* a = nullptr;
  Error e = get_array(obj, key, ptr, &a);
  if (!e.ok()) return e;
  if (a->size() != n)
    return Error::make(ErrorCode::kCountMismatch, "must hold " + std::to_string(n) + " numbers, holds " + std::to_string(a->size()),
                       child(ptr, key));
  for (size_t i = 0; i < n; ++i) {
    const Json& v = (*a)[i];
    if (!v.is_number()) return Error::make(ErrorCode::kInvalidValue, "must be a number", child(ptr, key) + "/" + std::to_string(i));
    out[i] = v.get<double>();
    if (!std::isfinite(out[i])) return Error::make(ErrorCode::kNonFinite, "number is not finite", child(ptr, key) + "/" + std::to_string(i));
  }
  return {};
}

Error get_sizes(const Json& obj, const char* key, const std::string& ptr, size_t n, uint64_t max, uint32_t* out) {
  const Json* a = nullptr;
  Error e = get_array(obj, key, ptr, &a);
  if (!e.ok()) return e;
  if (a->size() != n)
    return Error::make(ErrorCode::kCountMismatch, "must hold " + std::to_string(n) + " integers, holds " + std::to_string(a->size()),
                       child(ptr, key));
  for (size_t i = 0; i < n; ++i) {
    const Json& v = (*a)[i];
    const std::string p = child(ptr, key) + "/" + std::to_string(i);
    if (!v.is_number_unsigned()) return Error::make(ErrorCode::kInvalidValue, "must be a positive integer", p);
    const uint64_t u = v.get<uint64_t>();
    if (u == 0) return Error::make(ErrorCode::kInvalidValue, "must be >= 1", p);
    if (u > max) return Error::make(ErrorCode::kLimitExceeded, std::to_string(u) + " is above the limit " + std::to_string(max), p);
    out[i] = static_cast<uint32_t>(u);
  }
  return {};
}

namespace {

// A SAX consumer that accepts every value and keeps the first syntax error.
struct SyntaxErrorFinder {
  std::size_t byte = 0;
  std::string what;
  bool failed = false;
  bool null() { return true; }
  bool boolean(bool) { return true; }
  bool number_integer(Json::number_integer_t) { return true; }
  bool number_unsigned(Json::number_unsigned_t) { return true; }
  bool number_float(Json::number_float_t, const Json::string_t&) { return true; }
  bool string(Json::string_t&) { return true; }
  bool binary(Json::binary_t&) { return true; }
  bool start_object(std::size_t) { return true; }
  bool key(Json::string_t&) { return true; }
  bool end_object() { return true; }
  bool start_array(std::size_t) { return true; }
  bool end_array() { return true; }
  bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception& ex) {
    failed = true;
    byte = position;
    what = ex.what();
    return false;
  }
};

}  // namespace

std::string json_syntax_error(const char* text, size_t size) {
  SyntaxErrorFinder finder;
  Json::sax_parse(text, text + size, &finder, nlohmann::detail::input_format_t::json, true);   // strict: trailing bytes too
  if (!finder.failed) return "the parser gives no position";
  // The library's text is "[json.exception.parse_error.101] parse error at line 1, column 9:
  // syntax error while parsing ...": keep what follows its tag, and add the byte offset.
  std::string w = finder.what;
  const size_t tag = w.find("] ");
  if (tag != std::string::npos) w = w.substr(tag + 2);
  const std::string prefix = "parse error at ";
  if (w.compare(0, prefix.size(), prefix) == 0) w = w.substr(prefix.size());
  const size_t colon = w.find(": ");
  const std::string at = " (byte " + std::to_string(finder.byte > 0 ? finder.byte - 1 : 0) + ")";
  if (colon != std::string::npos) return w.substr(0, colon) + at + w.substr(colon);
  return w + at;
}

size_t json_nesting_depth(const char* text, size_t size) {
  size_t depth = 0, max_depth = 0;
  bool in_string = false, escape = false;
  for (size_t i = 0; i < size; ++i) {
    const char c = text[i];
    if (in_string) {
      if (escape) escape = false;
      else if (c == '\\') escape = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') max_depth = std::max(max_depth, ++depth);
    else if ((c == ']' || c == '}') && depth > 0) --depth;
  }
  return max_depth;
}

}  // namespace facet::format::detail
