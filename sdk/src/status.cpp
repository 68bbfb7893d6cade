// Names of facet::Status codes.
#include "facet/status.hpp"

namespace facet {

const char* status_name(Status status) {
  switch (status) {
    case Status::kOk: return "OK";
    case Status::kInvalidArgument: return "INVALID_ARGUMENT";
    case Status::kBufferSize: return "BUFFER_SIZE";
    case Status::kNonFinite: return "NON_FINITE";
    case Status::kInvalidAsset: return "INVALID_ASSET";
    case Status::kIoError: return "IO_ERROR";
    case Status::kParseError: return "PARSE_ERROR";
    case Status::kUnknownPhoneme: return "UNKNOWN_PHONEME";
    case Status::kOutOfRange: return "OUT_OF_RANGE";
    case Status::kWorkspaceTooSmall: return "WORKSPACE_TOO_SMALL";
    case Status::kInternal: return "INTERNAL";
  }
  return "UNKNOWN_STATUS";
}

}  // namespace facet
