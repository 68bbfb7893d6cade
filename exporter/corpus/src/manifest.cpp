// Corpus::open: manifest.json and the utterance list (docs/corpus-format.md).
#include <sys/stat.h>

#include <algorithm>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "facet/exporter/corpus.h"
#include "corpus_files.h"

namespace facet::exporter {
namespace {

using format::Error;
using format::ErrorCode;
using nlohmann::json;

Error missing(const std::string& file, const std::string& key) {
  return Error::make(ErrorCode::kMissingProperty, "missing property '" + key + "'", file);
}
Error invalid(const std::string& file, const std::string& key, const std::string& what) {
  return Error::make(ErrorCode::kInvalidValue, "property '" + key + "' " + what, file);
}

// Levenshtein distance of two short keys.
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// A key this format version does not define is a mistake (a misspelt optional key would
// otherwise be ignored, and its default used without a word): kInvalidValue naming it, with the
// nearest known key when one is close.
Error refuse_unknown_keys(const json& j, const std::string& where, std::initializer_list<const char*> known) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool ok = false;
    std::string nearest;
    size_t best = 3;   // suggest only within two edits
    for (const char* k : known) {
      if (it.key() == k) ok = true;
      const size_t d = edit_distance(it.key(), k);
      if (d < best) best = d, nearest = k;
    }
    if (ok) continue;
    return Error::make(ErrorCode::kInvalidValue,
                       "unknown property '" + it.key() + "'" + (nearest.empty() ? "" : " (did you mean '" + nearest + "'?)"),
                       where);
  }
  return Error{};
}

Error get_string(const json& j, const std::string& file, const char* key, bool required,
                 std::string* out) {
  auto it = j.find(key);
  if (it == j.end()) return required ? missing(file, key) : Error{};
  if (!it->is_string()) return invalid(file, key, "must be a string");
  *out = it->get<std::string>();
  return Error{};
}

Error get_number(const json& j, const std::string& file, const char* key, double* out) {
  auto it = j.find(key);
  if (it == j.end()) return missing(file, key);
  if (!it->is_number()) return invalid(file, key, "must be a number");
  *out = it->get<double>();
  return Error{};
}

Error get_uint(const json& j, const std::string& file, const char* key, uint32_t* out) {
  auto it = j.find(key);
  if (it == j.end()) return missing(file, key);
  if (!it->is_number_unsigned() && !(it->is_number_integer() && it->get<int64_t>() >= 0))
    return invalid(file, key, "must be a non-negative integer");
  const uint64_t v = it->get<uint64_t>();
  if (v > 0xffffffffull) return invalid(file, key, "is too large");
  *out = static_cast<uint32_t>(v);
  return Error{};
}

bool valid_id(const std::string& id) {
  if (id.empty() || id.size() > 128) return false;
  for (char c : id)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-'))
      return false;
  return true;
}

bool parse_uint_field(const std::string& s, uint32_t* out) {
  if (s.empty() || s.size() > 10) return false;
  uint64_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<uint64_t>(c - '0');
  }
  if (v > 0xffffffffull) return false;
  *out = static_cast<uint32_t>(v);
  return true;
}

}  // namespace

Error parse_manifest(const std::string& text, const std::string& file, CorpusManifest* m) {
  *m = CorpusManifest{};
  // nlohmann's exception stays inside this function; the API returns an Error.
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& ex) {
    size_t line = 1;
    for (size_t i = 0; i + 1 < ex.byte && i < text.size(); ++i)
      if (text[i] == '\n') ++line;
    return Error::make(ErrorCode::kJsonParse, std::string("manifest is not valid JSON: ") + ex.what(),
                       file + ":" + std::to_string(line));
  } catch (const json::exception& ex) {  // e.g. out_of_range.406: a number that overflows
    return Error::make(ErrorCode::kJsonParse, std::string("manifest is not valid JSON: ") + ex.what(), file);
  }
  if (!j.is_object()) return Error::make(ErrorCode::kJsonParse, "manifest must be a JSON object", file);
  Error e;
  std::string fmt;
  if (!(e = get_string(j, file, "format", true, &fmt)).ok()) return e;
  if (fmt != "facet-corpus") return invalid(file, "format", "must be \"facet-corpus\"");
  if (!(e = get_uint(j, file, "format_version", &m->format_version)).ok()) return e;
  if (m->format_version != kCorpusFormatVersion)
    return Error::make(ErrorCode::kUnsupportedVersion,
                       "corpus format_version " + std::to_string(m->format_version) +
                           " is not supported (this reader reads version " +
                           std::to_string(kCorpusFormatVersion) + ")",
                       file);
  if (!(e = refuse_unknown_keys(j, file, {"format", "format_version", "subject", "generator", "frame_rate_hz",
                                          "frame_count", "image_format", "language", "landmark_markup",
                                          "phoneme_set", "views", "calibration", "chessboard", "utterances",
                                          "alignments", "truth"})).ok())
    return e;
  if (!(e = get_string(j, file, "subject", true, &m->subject)).ok()) return e;
  if (!(e = get_string(j, file, "generator", false, &m->generator)).ok()) return e;
  if (!(e = get_number(j, file, "frame_rate_hz", &m->frame_rate_hz)).ok()) return e;
  if (!(m->frame_rate_hz > 0 && m->frame_rate_hz <= 1000)) return invalid(file, "frame_rate_hz", "must be in (0, 1000]");
  if (!(e = get_uint(j, file, "frame_count", &m->frame_count)).ok()) return e;
  m->image_format = "png";
  if (!(e = get_string(j, file, "image_format", false, &m->image_format)).ok()) return e;
  if (m->image_format != "png" && m->image_format != "jpg")
    return invalid(file, "image_format", "must be \"png\" or \"jpg\"");
  if (!(e = get_string(j, file, "language", true, &m->language)).ok()) return e;
  // The languages with a phoneme inventory (the checker's symbols, the exporter's classes, the
  // asset's phonemes.language): anything else would pass as English and fail symbol by symbol.
  if (m->language != "en" && m->language != "cmn")
    return invalid(file, "language", "must be \"en\" or \"cmn\", not \"" + m->language + "\"");
  m->landmark_markup = "ibug68";
  if (!(e = get_string(j, file, "landmark_markup", false, &m->landmark_markup)).ok()) return e;
  if (m->landmark_markup != "ibug68") return invalid(file, "landmark_markup", "must be \"ibug68\"");
  std::string set = "espeak-ng";
  if (!(e = get_string(j, file, "phoneme_set", false, &set)).ok()) return e;
  if (set == "espeak-ng") m->phoneme_set = PhonemeSet::kEspeakNg;
  else if (set == "arpabet") m->phoneme_set = PhonemeSet::kArpabet;
  else return invalid(file, "phoneme_set", "must be \"espeak-ng\" or \"arpabet\"");

  auto views = j.find("views");
  if (views == j.end()) return missing(file, "views");
  if (!views->is_array() || views->size() != 2) return invalid(file, "views", "must be an array of exactly 2 views");
  for (size_t v = 0; v < 2; ++v) {
    const json& jv = (*views)[v];
    const std::string where = file + " views[" + std::to_string(v) + "]";
    if (!jv.is_object()) return invalid(where, "views", "entries must be objects");
    CorpusView view;
    if (!(e = refuse_unknown_keys(jv, where, {"name", "frames", "landmarks", "width_px", "height_px", "yaw_deg"})).ok())
      return e;
    if (!(e = get_string(jv, where, "name", true, &view.name)).ok()) return e;
    if (!(e = get_string(jv, where, "frames", true, &view.frames_dir)).ok()) return e;
    if (!(e = get_string(jv, where, "landmarks", true, &view.landmarks_dir)).ok()) return e;
    if (!(e = get_uint(jv, where, "width_px", &view.width_px)).ok()) return e;
    if (!(e = get_uint(jv, where, "height_px", &view.height_px)).ok()) return e;
    if (view.width_px == 0 || view.height_px == 0 || view.width_px > 16384 || view.height_px > 16384)
      return invalid(where, "width_px/height_px", "must be in 1..16384");
    if (jv.contains("yaw_deg") && !(e = get_number(jv, where, "yaw_deg", &view.yaw_deg)).ok()) return e;
    if (!is_safe_relative_path(view.frames_dir) || !is_safe_relative_path(view.landmarks_dir))
      return invalid(where, "frames/landmarks", "must be relative paths inside the corpus");
    m->views.push_back(view);
  }
  if (!(e = get_string(j, file, "calibration", false, &m->calibration_file)).ok()) return e;
  auto cb = j.find("chessboard");
  if (cb != j.end()) {
    const std::string where = file + " chessboard";
    if (!cb->is_object()) return invalid(file, "chessboard", "must be an object");
    if (!(e = refuse_unknown_keys(*cb, where, {"dir", "inner_corners", "square_m"})).ok()) return e;
    if (!(e = get_string(*cb, where, "dir", true, &m->chessboard.dir)).ok()) return e;
    auto ic = cb->find("inner_corners");
    if (ic == cb->end()) return missing(where, "inner_corners");
    if (!ic->is_array() || ic->size() != 2 || !(*ic)[0].is_number_unsigned() || !(*ic)[1].is_number_unsigned())
      return invalid(where, "inner_corners", "must be [columns, rows]");
    m->chessboard.inner_cols = (*ic)[0].get<uint32_t>();
    m->chessboard.inner_rows = (*ic)[1].get<uint32_t>();
    if (!(e = get_number(*cb, where, "square_m", &m->chessboard.square_m)).ok()) return e;
    if (!(m->chessboard.square_m > 0)) return invalid(where, "square_m", "must be positive");
    if (m->chessboard.square_m > 1.0)
      return invalid(where, "square_m", "is the square's side in metres, at most 1 (a size in millimetres?)");
  }
  m->utterances_file = "utterances.tsv";
  if (!(e = get_string(j, file, "utterances", false, &m->utterances_file)).ok()) return e;
  m->alignments_dir = "alignments";
  if (!(e = get_string(j, file, "alignments", false, &m->alignments_dir)).ok()) return e;
  if (!(e = get_string(j, file, "truth", false, &m->truth_dir)).ok()) return e;
  for (const std::string* p : {&m->calibration_file, &m->chessboard.dir, &m->utterances_file,
                               &m->alignments_dir, &m->truth_dir})
    if (!p->empty() && !is_safe_relative_path(*p))
      return Error::make(ErrorCode::kInvalidValue, "path '" + *p + "' must be relative and inside the corpus", file);
  return Error{};
}

Error parse_utterances(const std::string& text, const std::string& file, std::vector<Utterance>* out,
                       std::vector<CorpusProblem>* problems) {
  out->clear();
  std::istringstream in(text);
  std::string line;
  uint32_t line_no = 0;
  bool header_seen = false;
  std::set<std::string> ids;
  Error first;
  auto report = [&](uint32_t l, const std::string& msg) {
    if (first.ok()) first = Error::make(ErrorCode::kInvalidValue, msg, file + ":" + std::to_string(l));
    if (problems) problems->push_back(CorpusProblem{file, l, msg});
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line_no == 1 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);   // a UTF-8 byte order mark
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    size_t pos = 0;
    while (true) {
      size_t tab = line.find('\t', pos);
      if (tab == std::string::npos || f.size() == 4) {
        f.push_back(line.substr(pos));
        break;
      }
      f.push_back(line.substr(pos, tab - pos));
      pos = tab + 1;
    }
    if (!header_seen) {
      header_seen = true;
      if (f.size() == 5 && f[0] == "id" && f[1] == "first_frame") continue;
      report(line_no, "expected the header line 'id<TAB>first_frame<TAB>last_frame<TAB>audio<TAB>text'");
      continue;
    }
    if (f.size() != 5) {
      report(line_no, "expected 5 tab-separated fields (id, first_frame, last_frame, audio, text), found " +
                          std::to_string(f.size()));
      continue;
    }
    Utterance u;
    u.id = f[0];
    u.line = line_no;
    if (!valid_id(u.id)) {
      report(line_no, "utterance id '" + u.id + "' must be 1-128 characters of [A-Za-z0-9_-]");
      continue;
    }
    if (!ids.insert(u.id).second) {
      report(line_no, "duplicate utterance id '" + u.id + "'");
      continue;
    }
    if (!parse_uint_field(f[1], &u.first_frame) || !parse_uint_field(f[2], &u.last_frame)) {
      report(line_no, "first_frame and last_frame must be non-negative integers");
      continue;
    }
    if (u.last_frame < u.first_frame) {
      report(line_no, "last_frame " + f[2] + " is before first_frame " + f[1]);
      continue;
    }
    if (f[3] != "-" && !f[3].empty()) {
      if (!is_safe_relative_path(f[3])) {
        report(line_no, "audio path '" + f[3] + "' must be relative and inside the corpus");
        continue;
      }
      u.audio_path = f[3];
    }
    u.text = f[4];
    out->push_back(std::move(u));
  }
  if (!header_seen) report(1, "utterance list is empty");
  return first;
}

Error Corpus::open(const std::string& dir, Corpus* out) {
  *out = Corpus{};
  out->root_ = dir.empty() ? "." : dir;
  const std::string manifest_path = join_path(out->root_, "manifest.json");
  std::string text;
  if (!read_text_file(manifest_path, &text))
    return Error::make(ErrorCode::kIoError, "cannot read the manifest", "manifest.json");
  Error e = parse_manifest(text, "manifest.json", &out->manifest_);
  if (!e.ok()) return e;
  if (!read_text_file(out->path(out->manifest_.utterances_file), &text))
    return Error::make(ErrorCode::kIoError, "cannot read the utterance list", out->manifest_.utterances_file);
  std::vector<Utterance> utterances;
  e = parse_utterances(text, out->manifest_.utterances_file, &utterances, nullptr);
  if (!e.ok()) return e;
  *out = from_parts(out->root_, out->manifest_, std::move(utterances));
  return Error{};
}

Corpus Corpus::from_parts(const std::string& dir, CorpusManifest manifest, std::vector<Utterance> utterances) {
  Corpus c;
  c.root_ = dir.empty() ? "." : dir;
  c.manifest_ = std::move(manifest);
  c.utterances_ = std::move(utterances);
  for (Utterance& u : c.utterances_) {
    const std::string base = join_path(c.manifest_.alignments_dir, u.id);
    if (file_exists(c.path(base + ".lab"))) u.lab_path = base + ".lab";
    if (file_exists(c.path(base + ".TextGrid"))) u.textgrid_path = base + ".TextGrid";
  }
  return c;
}

}  // namespace facet::exporter
