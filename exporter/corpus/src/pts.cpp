// iBUG .pts landmark files (docs/corpus-format.md), with Facet's optional visibility column.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "facet/exporter/corpus.h"

namespace facet::exporter {
namespace {

using format::Error;
using format::ErrorCode;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view s) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

bool to_float(std::string_view t, float* v) {
  if (t.empty() || t.size() > 40) return false;
  char buf[41];
  t.copy(buf, t.size());
  buf[t.size()] = 0;
  char* end = nullptr;
  errno = 0;
  const double d = std::strtod(buf, &end);
  if (end != buf + t.size() || errno == ERANGE || !std::isfinite(d)) return false;
  *v = static_cast<float>(d);
  return true;
}

}  // namespace

Error parse_pts(std::string_view text, std::string_view source_name, FrameLandmarks* out) {
  out->points.clear();
  const std::string src(source_name);
  auto fail = [&src](size_t line, const std::string& msg) {
    return Error::make(ErrorCode::kInvalidValue, msg, src + ":" + std::to_string(line));
  };
  std::vector<std::string_view> lines;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    lines.push_back(trim(text.substr(pos, eol - pos)));
    pos = eol + 1;
  }
  size_t i = 0;
  auto next = [&]() {
    while (i < lines.size() && lines[i].empty()) ++i;
    return i < lines.size();
  };
  if (!next() || split(lines[i]).size() != 2 || split(lines[i])[0] != "version:")
    return fail(i + 1, "expected 'version: 1'");
  if (split(lines[i])[1] != "1") return fail(i + 1, "unsupported .pts version '" + std::string(split(lines[i])[1]) + "'");
  ++i;
  if (!next() || split(lines[i]).size() != 2 || split(lines[i])[0] != "n_points:")
    return fail(i + 1, "expected 'n_points: 68'");
  const std::string_view n = split(lines[i])[1];
  if (n != "68") return fail(i + 1, "n_points is " + std::string(n) + ", the ibug68 markup has 68");
  ++i;
  if (!next() || lines[i] != "{") return fail(i + 1, "expected '{'");
  ++i;
  FrameLandmarks lm;
  while (true) {
    if (!next()) return fail(lines.size(), "file ends before '}'");
    if (lines[i] == "}") break;
    const auto f = split(lines[i]);
    LandmarkPoint p;
    if (f.size() != 2 && f.size() != 3)
      return fail(i + 1, "expected 'x y' or 'x y visible', found " + std::to_string(f.size()) + " field(s)");
    if (!to_float(f[0], &p.x_px) || !to_float(f[1], &p.y_px)) return fail(i + 1, "malformed coordinate");
    if (f.size() == 3) {
      if (f[2] == "1") p.visible = true;
      else if (f[2] == "0") p.visible = false;
      else return fail(i + 1, "visibility must be 0 or 1, found '" + std::string(f[2]) + "'");
    }
    if (lm.points.size() == kIbugLandmarkCount) return fail(i + 1, "more than 68 points");
    lm.points.push_back(p);
    ++i;
  }
  if (lm.points.size() != kIbugLandmarkCount)
    return fail(i + 1, "found " + std::to_string(lm.points.size()) + " points, expected 68");
  ++i;
  if (next()) return fail(i + 1, "unexpected text after '}'");
  *out = std::move(lm);
  return Error{};
}

std::string write_pts(const FrameLandmarks& landmarks) {
  std::string s = "version: 1\nn_points:  " + std::to_string(landmarks.points.size()) + "\n{\n";
  char buf[64];
  for (const LandmarkPoint& p : landmarks.points) {
    std::snprintf(buf, sizeof buf, "%.3f %.3f %d\n", p.x_px, p.y_px, p.visible ? 1 : 0);
    s += buf;
  }
  return s + "}\n";
}

}  // namespace facet::exporter
