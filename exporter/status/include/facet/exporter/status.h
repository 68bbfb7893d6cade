// facet/exporter/status.h — the exporter's error value: which step failed, on which frame, and why.
//
// Every exporter step returns a Status instead of throwing; OpenCV and Ceres exceptions are caught
// at the step boundary and turned into one (STYLE.md, "Errors").
//
//   facet::exporter::Status st = facet::exporter::calibrate_stereo(...);
//   if (!st.ok()) std::fprintf(stderr, "%s\n", st.to_string().c_str());
#pragma once

#include <string>

namespace facet::exporter {

// Result of an exporter step. Copyable plain data; not shared between threads while written.
struct Status {
  bool failed = false;
  std::string step;      // e.g. "calibration", "texture_space"
  std::string message;   // what is wrong and what was expected
  long frame = -1;       // corpus frame index the failure belongs to, or -1

  bool ok() const { return !failed; }
  // "step: message (frame N)".
  std::string to_string() const;

  static Status success() { return Status{}; }
  static Status error(std::string step_name, std::string msg, long frame_index = -1) {
    Status s;
    s.failed = true;
    s.step = std::move(step_name);
    s.message = std::move(msg);
    s.frame = frame_index;
    return s;
  }
};

}  // namespace facet::exporter
