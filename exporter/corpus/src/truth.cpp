// truth/ of a synthetic corpus: frames.csv, the true cameras, the novel-view renders.
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "corpus_files.h"
#include "facet/exporter/corpus.h"

namespace facet::exporter {
namespace {

using format::Error;
using format::ErrorCode;

constexpr size_t kTruthScalarColumns = 14;

std::vector<std::string> split_on(const std::string& s, char sep) {
  std::vector<std::string> f;
  size_t pos = 0;
  while (true) {
    size_t k = s.find(sep, pos);
    if (k == std::string::npos) {
      f.push_back(s.substr(pos));
      break;
    }
    f.push_back(s.substr(pos, k - pos));
    pos = k + 1;
  }
  return f;
}

bool to_double(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  *v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno != ERANGE && std::isfinite(*v);
}

}  // namespace

Error Corpus::load_truth_cameras(std::array<TruthCamera, 2>* out) const {
  if (!has_truth()) return Error::make(ErrorCode::kMissingProperty, "the corpus has no truth/", "manifest.json");
  for (uint32_t v = 0; v < 2; ++v) {
    const std::string rel = join_path(manifest_.truth_dir, "camera_view" + std::to_string(v) + ".yml");
    Error e = parse_truth_camera_yml(path(rel), &(*out)[v]);
    if (!e.ok()) {
      e.pointer = rel;
      return e;
    }
  }
  return Error{};
}

Error Corpus::load_truth_frames(std::vector<TruthFrame>* out) const {
  out->clear();
  if (!has_truth()) return Error::make(ErrorCode::kMissingProperty, "the corpus has no truth/", "manifest.json");
  const std::string rel = join_path(manifest_.truth_dir, "frames.csv");
  std::string text;
  if (!read_text_file(path(rel), &text)) return Error::make(ErrorCode::kIoError, "cannot read", rel);
  std::istringstream in(text);
  std::string line;
  uint32_t line_no = 0;
  std::vector<TruthFrame> frames;
  const size_t columns = kTruthScalarColumns + 3 * kIbugLandmarkCount;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (line_no == 1) {
      if (line.rfind("frame,", 0) != 0)
        return Error::make(ErrorCode::kInvalidValue, "expected the header line 'frame,yaw_rad,...'", rel + ":1");
      continue;
    }
    const auto f = split_on(line, ',');
    if (f.size() != columns)
      return Error::make(ErrorCode::kInvalidValue,
                         "expected " + std::to_string(columns) + " columns, found " + std::to_string(f.size()),
                         rel + ":" + std::to_string(line_no));
    std::vector<double> v(columns);
    for (size_t i = 0; i < columns; ++i)
      if (!to_double(f[i], &v[i]))
        return Error::make(ErrorCode::kInvalidValue, "malformed number in column " + std::to_string(i + 1),
                           rel + ":" + std::to_string(line_no));
    TruthFrame t;
    t.frame = static_cast<uint32_t>(v[0]);
    if (t.frame != frames.size())
      return Error::make(ErrorCode::kInvalidValue,
                         "frame " + f[0] + " out of order (expected " + std::to_string(frames.size()) + ")",
                         rel + ":" + std::to_string(line_no));
    t.yaw_rad = v[1];
    t.pitch_rad = v[2];
    t.roll_rad = v[3];
    t.translation_m = {v[4], v[5], v[6]};
    Articulation& a = t.articulation;
    float* channels[7] = {&a.jaw_open, &a.lip_round, &a.lip_spread, &a.lip_closure,
                          &a.tongue_height, &a.tongue_protrusion, &a.teeth_show};
    for (size_t c = 0; c < 7; ++c) *channels[c] = static_cast<float>(v[7 + c]);
    t.landmarks_m.resize(kIbugLandmarkCount);
    for (size_t k = 0; k < kIbugLandmarkCount; ++k)
      for (size_t d = 0; d < 3; ++d)
        t.landmarks_m[k][d] = static_cast<float>(v[kTruthScalarColumns + 3 * k + d]);
    frames.push_back(std::move(t));
  }
  if (frames.size() != frame_count())
    return Error::make(ErrorCode::kCountMismatch,
                       "has " + std::to_string(frames.size()) + " frames, the manifest says " +
                           std::to_string(frame_count()),
                       rel);
  *out = std::move(frames);
  return Error{};
}

Error Corpus::load_novel_views(std::vector<NovelView>* out) const {
  out->clear();
  if (!has_truth()) return Error::make(ErrorCode::kMissingProperty, "the corpus has no truth/", "manifest.json");
  const std::string rel = join_path(manifest_.truth_dir, "novel_views.tsv");
  std::string text;
  if (!read_text_file(path(rel), &text)) return Error::make(ErrorCode::kIoError, "cannot read", rel);
  std::istringstream in(text);
  std::string line;
  uint32_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line_no == 1) continue;  // header
    const auto f = split_on(line, '\t');
    const std::string where = rel + ":" + std::to_string(line_no);
    double yaw = 0, first = 0, last = 0;
    if (f.size() != 6 || !to_double(f[1], &yaw) || !to_double(f[4], &first) || !to_double(f[5], &last) ||
        first < 0 || last < first || !is_safe_relative_path(f[2]) || !is_safe_relative_path(f[3]))
      return Error::make(ErrorCode::kInvalidValue,
                         "expected 'utterance<TAB>yaw_deg<TAB>camera<TAB>frames<TAB>first_frame<TAB>last_frame'", where);
    NovelView nv;
    nv.utterance_id = f[0];
    nv.frames_dir = f[3];
    nv.first_frame = static_cast<uint32_t>(first);
    nv.last_frame = static_cast<uint32_t>(last);
    Error e = parse_truth_camera_yml(path(f[2]), &nv.camera);
    if (!e.ok()) {
      e.pointer = f[2];
      return e;
    }
    nv.camera.yaw_deg = yaw;
    out->push_back(std::move(nv));
  }
  return Error{};
}

}  // namespace facet::exporter
