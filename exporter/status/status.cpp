#include "facet/exporter/status.h"

namespace facet::exporter {

std::string Status::to_string() const {
  if (!failed) return "ok";
  std::string s = step.empty() ? message : step + ": " + message;
  if (frame >= 0) s += " (frame " + std::to_string(frame) + ")";
  return s;
}

}  // namespace facet::exporter
