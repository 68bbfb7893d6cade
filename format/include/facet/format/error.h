// facet/format/error.h — error reporting of the format library: a code, a message, and where.
//
//   facet::format::Error err = facet::format::read_glb_file("a.glb", &asset);
//   if (!err.ok()) std::fprintf(stderr, "%s\n", err.to_string().c_str());
//
// No exceptions cross the format API; every fallible function returns an Error.
#pragma once

#include <string>
#include <utility>

namespace facet::format {

// Stable codes; the numeric values are part of the API (docs/errors.md lists them all).
enum class ErrorCode : int {
  kOk = 0,
  kIoError = 1,              // file cannot be opened, read or written
  kNotGlb = 2,               // wrong magic / not a binary glTF
  kTruncated = 3,            // the bytes end before a declared length
  kJsonParse = 4,            // the JSON chunk does not parse
  kNotGltf = 5,              // valid JSON but not a glTF 2.0 document
  kNotFacetAsset = 6,        // a glTF without the FACET_talking_head extension
  kUnsupportedVersion = 7,   // extension version this library does not read
  kMissingProperty = 8,      // a required property is absent
  kInvalidValue = 9,         // a property has a wrong type or value
  kIndexOutOfRange = 10,     // an index points outside its array
  kCountMismatch = 11,       // counts that must agree do not
  kLimitExceeded = 12,       // a declared size is beyond the library's limits
  kImageDecode = 13,         // an image does not decode
  kImageSize = 14,           // an image decodes to another size than declared
  kDracoDecode = 15,         // a Draco-compressed primitive fails to decode
  kNonFinite = 16,           // NaN or infinity in numeric data
  kInvalidArgument = 17,     // the caller passed something unusable
  kInvalidAsset = 18,        // semantic validation found errors (see the report)
  kInternal = 19,
};

// Name of a code, e.g. "NOT_FACET_ASSET".
const char* error_code_name(ErrorCode code);

struct Error {
  ErrorCode code = ErrorCode::kOk;
  std::string message;   // human readable, says what is wrong and what was expected
  std::string pointer;   // JSON pointer (or file:line) of the offending place, may be empty

  bool ok() const { return code == ErrorCode::kOk; }
  std::string to_string() const;
  static Error make(ErrorCode c, std::string msg, std::string ptr = {}) {
    Error e;
    e.code = c;
    e.message = std::move(msg);
    e.pointer = std::move(ptr);
    return e;
  }
};

}  // namespace facet::format
