// facet/status.hpp — how the Facet runtime reports failure: a Status code plus a message.
//
// Nothing in facet::sdk throws. Functions that may allocate (loading, planning) return an Error
// (code + human-readable message that says where: JSON pointer, file:line, phoneme index).
// Per-frame jobs (evaluate, synthesize, trajectory sampling) never allocate, so they return a bare
// Status and keep a pointer to a static description of the first failed check.
//
//   facet::Avatar avatar;
//   facet::Error err = facet::Avatar::load_file("subject.glb", &avatar);
//   if (!err.ok()) std::fprintf(stderr, "%s: %s\n", facet::status_name(err.status),
//                               err.message.c_str());
//
//   facet::Status s = job.Run();
//   if (s != facet::Status::kOk) std::fprintf(stderr, "%s\n", job.error);
#pragma once

#include <cstdint>
#include <string>

namespace facet {

// Stable codes; the numeric values are part of the API and equal the C API's FACET_STATUS_* values.
enum class Status : int32_t {
  kOk = 0,
  kInvalidArgument = 1,   // a null pointer, an empty avatar, a wrong enum or count
  kBufferSize = 2,        // a caller-owned input or output span has the wrong size
  kNonFinite = 3,         // NaN or infinity in an input (parameters, pose, camera, times)
  kInvalidAsset = 4,      // the asset was refused; the message carries the validator's findings
  kIoError = 5,           // a file cannot be opened or read
  kParseError = 6,        // bytes or text do not parse (glb, .lab, TextGrid)
  kUnknownPhoneme = 7,    // a phoneme outside the inventory while PlanOptions asks for strictness
  kOutOfRange = 8,        // an index (view, prototype, frame) outside its range
  kWorkspaceTooSmall = 9, // the workspace span is smaller than Avatar::workspace_bytes()
  kInternal = 10,         // a bug in Facet; please report it
};

// Upper-case name of a status, e.g. "BUFFER_SIZE". Never null. Thread safety: pure.
const char* status_name(Status status);

// Outcome of an operation that may allocate (load, plan). `message` is empty when ok().
struct Error {
  Status status = Status::kOk;
  std::string message;

  bool ok() const { return status == Status::kOk; }
  static Error make(Status s, std::string msg) {
    Error e;
    e.status = s;
    e.message = std::move(msg);
    return e;
  }
};

}  // namespace facet
