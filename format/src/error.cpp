// Names and text of format errors.
#include "facet/format/error.h"

namespace facet::format {

const char* error_code_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::kOk: return "OK";
    case ErrorCode::kIoError: return "IO_ERROR";
    case ErrorCode::kNotGlb: return "NOT_GLB";
    case ErrorCode::kTruncated: return "TRUNCATED";
    case ErrorCode::kJsonParse: return "JSON_PARSE";
    case ErrorCode::kNotGltf: return "NOT_GLTF";
    case ErrorCode::kNotFacetAsset: return "NOT_FACET_ASSET";
    case ErrorCode::kUnsupportedVersion: return "UNSUPPORTED_VERSION";
    case ErrorCode::kMissingProperty: return "MISSING_PROPERTY";
    case ErrorCode::kInvalidValue: return "INVALID_VALUE";
    case ErrorCode::kIndexOutOfRange: return "INDEX_OUT_OF_RANGE";
    case ErrorCode::kCountMismatch: return "COUNT_MISMATCH";
    case ErrorCode::kLimitExceeded: return "LIMIT_EXCEEDED";
    case ErrorCode::kImageDecode: return "IMAGE_DECODE";
    case ErrorCode::kImageSize: return "IMAGE_SIZE";
    case ErrorCode::kDracoDecode: return "DRACO_DECODE";
    case ErrorCode::kNonFinite: return "NON_FINITE";
    case ErrorCode::kInvalidArgument: return "INVALID_ARGUMENT";
    case ErrorCode::kInvalidAsset: return "INVALID_ASSET";
    case ErrorCode::kInternal: return "INTERNAL";
  }
  return "UNKNOWN";
}

std::string Error::to_string() const {
  std::string s = error_code_name(code);
  if (!pointer.empty()) s += " at " + pointer;
  if (!message.empty()) s += ": " + message;
  return s;
}

}  // namespace facet::format
