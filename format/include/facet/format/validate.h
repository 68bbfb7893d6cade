// facet/format/validate.h — semantic validation of an Asset, with a report in the shape of the
// Khronos glTF-Validator's.
//
// read_glb already guarantees structure (types, byte ranges, array sizes it needs); validate()
// checks meaning: counts agree, indices are in range, modes are orthonormal, eigenvalues are
// positive and sorted, each view's texture layout is complete, variances are positive, the phoneme
// table is complete, images decode to their declared size, numbers are finite, the version is
// supported.
//
//   facet::format::ValidationReport report = facet::format::validate(asset);
//   if (report.num_errors() > 0) std::puts(report.to_text().c_str());
//   std::string json = report.to_json();   // {"issues":{"numErrors":..., "messages":[...]}}
//
// Issue codes (stable, see the spec's "Validation" section): FACET_VERSION_UNSUPPORTED,
// FACET_VERSION_BELOW_CONTENT,
// FACET_EMPTY, FACET_COUNT_MISMATCH, FACET_INDEX_OUT_OF_RANGE, FACET_NON_FINITE,
// FACET_MODES_NOT_ORTHONORMAL, FACET_EIGENVALUE_NOT_POSITIVE, FACET_EIGENVALUES_NOT_SORTED,
// FACET_LAYOUT_INCOMPLETE, FACET_LAYOUT_OUT_OF_BOUNDS, FACET_VARIANCE_NOT_POSITIVE,
// FACET_PHONEME_TABLE_INCOMPLETE, FACET_IMAGE_UNDECODABLE, FACET_IMAGE_SIZE_MISMATCH,
// FACET_CAMERA_INVALID, FACET_VALUE_INVALID, FACET_TEXTURE_WEIGHTS_NOT_NORMALIZED,
// FACET_LANDMARK_ID_INVALID, FACET_TRIANGLE_DEGENERATE; and for files that cannot be read,
// the ErrorCode name (e.g. TRUNCATED, NOT_FACET_ASSET) — see report_from_read_error().
//
// Thread safe: validate() only reads the asset.
#pragma once

#include <string>
#include <vector>

#include "facet/format/asset.h"
#include "facet/format/error.h"

namespace facet::format {

// Same numbering as glTF-Validator's JSON report.
enum class Severity : int { kError = 0, kWarning = 1, kInfo = 2, kHint = 3 };

const char* severity_name(Severity severity);  // "Error", "Warning", "Information", "Hint"

struct ValidationMessage {
  std::string code;       // e.g. "FACET_EIGENVALUES_NOT_SORTED"
  Severity severity = Severity::kError;
  std::string pointer;    // JSON pointer into the .glb's JSON, e.g.
                          // "/extensions/FACET_talking_head/shape/eigenvalues"
  std::string message;    // what is wrong, with the element index where it applies
};

struct ValidationReport {
  std::vector<ValidationMessage> messages;

  int num_errors() const;
  int num_warnings() const;
  int num_infos() const;
  int num_hints() const;
  bool valid() const { return num_errors() == 0; }

  void add(std::string code, Severity severity, std::string pointer, std::string message);

  // {"issues":{"numErrors":E,"numWarnings":W,"numInfos":I,"numHints":H,"truncated":false,
  //  "messages":[{"code":..,"severity":0,"pointer":..,"message":..}]}} (glTF-Validator shape).
  // `uri` (optional) becomes the top-level "uri" member.
  std::string to_json(const std::string& uri = {}) const;
  // One line per message: "Error FACET_X at /pointer: message", then a summary line.
  std::string to_text() const;
};

// Checks the asset's meaning (see the header comment for the list). Never fails; all findings
// are in the report. Decodes every image once (cost: all pixels of the asset).
ValidationReport validate(const Asset& asset);

// A report with one error message for a file that read_glb rejected (code = error_code_name).
ValidationReport report_from_read_error(const Error& error);

// For an asset read from a file: adds FACET_VERSION_BELOW_CONTENT (warning) when its declared
// version is lower than what it carries needs (content_minor_version), since a reader of the
// declared version may ignore those properties. Not part of validate(): an asset built in memory
// declares the base version and the writer raises it (facet-validate calls both).
void check_declared_version(const Asset& asset, ValidationReport* report);

}  // namespace facet::format
