// check_corpus: the checks behind `facet-corpus check DIR` (docs/corpus-format.md, "Checks").
// Every problem is collected, none stops the check, except a manifest or utterance list that cannot
// be read at all (exit status 2).
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <set>

#include <opencv2/imgcodecs.hpp>

#include "corpus_files.h"
#include "facet/exporter/corpus.h"

namespace facet::exporter {
namespace {

using format::Error;

class Collector {
 public:
  Collector(std::vector<CorpusProblem>* out, uint32_t max) : out_(out), max_(max) {}
  void add(const std::string& file, uint32_t line, const std::string& message) {
    ++count_;
    if (out_->size() < max_) out_->push_back(CorpusProblem{file, line, message});
  }
  // An Error whose pointer is "file:line" or "file".
  void add(const Error& e, const std::string& fallback_file) {
    std::string file = e.pointer.empty() ? fallback_file : e.pointer;
    uint32_t line = 0;
    const size_t colon = file.rfind(':');
    if (colon != std::string::npos && colon + 1 < file.size() &&
        std::all_of(file.begin() + static_cast<long>(colon) + 1, file.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      line = static_cast<uint32_t>(std::stoul(file.substr(colon + 1)));
      file = file.substr(0, colon);
    }
    add(file, line, e.message);
  }
  size_t count() const { return count_; }

 private:
  std::vector<CorpusProblem>* out_;
  uint32_t max_;
  size_t count_ = 0;
};

// Reports runs of missing frame indices compactly ("frames 10-19 missing").
void report_runs(Collector* c, const std::string& file, const std::vector<uint32_t>& frames, const std::string& what) {
  for (size_t i = 0; i < frames.size();) {
    size_t j = i;
    while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
    if (i == j) c->add(file, 0, "frame " + std::to_string(frames[i]) + " " + what);
    else c->add(file, 0, "frames " + std::to_string(frames[i]) + "-" + std::to_string(frames[j]) + " " + what);
    i = j + 1;
  }
}

bool parse_frame_name(const std::string& name, const std::string& ext, uint32_t* frame) {
  const size_t dot = name.rfind('.');
  if (dot == std::string::npos || name.substr(dot + 1) != ext || dot != 6) return false;
  uint32_t v = 0;
  for (size_t i = 0; i < dot; ++i) {
    if (name[i] < '0' || name[i] > '9') return false;
    v = v * 10 + static_cast<uint32_t>(name[i] - '0');
  }
  *frame = v;
  return true;
}

// Image size from a JPEG's start-of-frame segment, without decoding. False if not found.
bool jpeg_size(const std::string& path, cv::Size* size) {
  std::ifstream in(path, std::ios::binary);
  unsigned char h[4];
  if (!in.read(reinterpret_cast<char*>(h), 2) || h[0] != 0xFF || h[1] != 0xD8) return false;
  for (int segments = 0; segments < 64; ++segments) {
    if (!in.read(reinterpret_cast<char*>(h), 4) || h[0] != 0xFF) return false;
    const int marker = h[1];
    const int length = (h[2] << 8) | h[3];
    if (length < 2) return false;
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      unsigned char f[5];
      if (length < 7 || !in.read(reinterpret_cast<char*>(f), 5)) return false;
      size->height = (f[1] << 8) | f[2];
      size->width = (f[3] << 8) | f[4];
      return size->width > 0 && size->height > 0;
    }
    in.seekg(length - 2, std::ios::cur);
  }
  return false;
}

// Image size from a PNG header (IHDR) or JPEG frame header, or, for other files, by decoding. False
// if unreadable.
bool image_size(const std::string& path, bool decode, cv::Size* size) {
  if (!decode) {
    std::ifstream in(path, std::ios::binary);
    unsigned char h[24];
    if (in.read(reinterpret_cast<char*>(h), 24) && std::memcmp(h, "\x89PNG\r\n\x1a\n", 8) == 0 &&
        std::memcmp(h + 12, "IHDR", 4) == 0) {
      size->width = (h[16] << 24) | (h[17] << 16) | (h[18] << 8) | h[19];
      size->height = (h[20] << 24) | (h[21] << 16) | (h[22] << 8) | h[23];
      return true;
    }
    if (path.size() > 4 && path.substr(path.size() - 4) == ".png") return false;
    if (jpeg_size(path, size)) return true;
  }
  cv::Mat m;
  try {
    m = cv::imread(path, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    return false;
  }
  if (m.empty()) return false;
  *size = m.size();
  return true;
}

// Duration of a 16-bit PCM RIFF/WAVE file, or a negative value when it is not one.
double wav_duration_s(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char h[12];
  if (!in.read(reinterpret_cast<char*>(h), 12) || std::memcmp(h, "RIFF", 4) != 0 || std::memcmp(h + 8, "WAVE", 4) != 0)
    return -1;
  uint32_t rate = 0, block = 0;
  while (true) {
    unsigned char ch[8];
    if (!in.read(reinterpret_cast<char*>(ch), 8)) return -1;
    const uint32_t size = ch[4] | (ch[5] << 8) | (ch[6] << 16) | (static_cast<uint32_t>(ch[7]) << 24);
    if (std::memcmp(ch, "fmt ", 4) == 0) {
      unsigned char f[16];
      if (size < 16 || !in.read(reinterpret_cast<char*>(f), 16)) return -1;
      rate = f[4] | (f[5] << 8) | (f[6] << 16) | (static_cast<uint32_t>(f[7]) << 24);
      block = f[12] | (f[13] << 8);
      in.seekg(size - 16 + (size & 1), std::ios::cur);
    } else if (std::memcmp(ch, "data", 4) == 0) {
      if (rate == 0 || block == 0) return -1;
      return static_cast<double>(size) / block / rate;
    } else {
      in.seekg(size + (size & 1), std::ios::cur);
    }
  }
}

void check_alignment(const Corpus& corpus, const Utterance& u, const std::string& rel, Collector* c) {
  std::vector<TimedPhoneme> phones;
  std::vector<uint32_t> lines;
  Error e = parse_alignment_file(corpus.path(rel), &phones, &lines);
  if (!e.ok()) {
    // The parser names the full path; report it relative to the corpus.
    std::string ptr = e.pointer;
    const std::string full = corpus.path(rel);
    if (ptr.rfind(full, 0) == 0) ptr = rel + ptr.substr(full.size());
    e.pointer = ptr;
    c->add(e, rel);
    return;
  }
  const CorpusManifest& m = corpus.manifest();
  if (phones.empty()) c->add(rel, 0, "alignment has no intervals");
  for (size_t i = 0; i < phones.size(); ++i)
    if (!is_known_phoneme(m.phoneme_set, m.language, phones[i].symbol))
      c->add(rel, lines[i], "unknown phoneme symbol '" + phones[i].symbol + "' (phoneme set " +
                                std::string(phoneme_set_name(m.phoneme_set)) + ", language " + m.language + ")");
  const double duration = u.duration_s(m.frame_rate_hz);
  if (!phones.empty() && phones.back().end_s > duration + 1.0 / m.frame_rate_hz) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "alignment ends at %.3f s, past the last frame of utterance '%s' (%u frames = %.3f s)",
                  phones.back().end_s, u.id.c_str(), u.frame_count(), duration);
    c->add(rel, lines.back(), buf);
  }
}

}  // namespace

int check_corpus(const std::string& dir, const CheckOptions& options, std::vector<CorpusProblem>* problems,
                 void (*progress)(uint32_t, uint32_t, void*), void* progress_user) {
  problems->clear();
  Collector c(problems, options.max_problems);
  const std::string root = dir.empty() ? "." : dir;
  std::string text;
  if (!read_text_file(join_path(root, "manifest.json"), &text)) {
    c.add("manifest.json", 0, "cannot read the manifest");
    return 2;
  }
  CorpusManifest manifest;
  Error e = parse_manifest(text, "manifest.json", &manifest);
  if (!e.ok()) {
    c.add(e, "manifest.json");
    return 2;
  }
  if (!read_text_file(join_path(root, manifest.utterances_file), &text)) {
    c.add(manifest.utterances_file, 0, "cannot read the utterance list");
    return 2;
  }
  {
    std::vector<Utterance> ignored;
    parse_utterances(text, manifest.utterances_file, &ignored, problems);
    if (problems->size() > c.count()) {
      // parse_utterances appended directly; keep the collector's count in step.
      const std::vector<CorpusProblem> added(problems->begin() + static_cast<long>(c.count()), problems->end());
      problems->resize(c.count());
      for (const CorpusProblem& p : added) c.add(p.file, p.line, p.message);
    }
  }
  // Keep going with the valid utterance lines (the bad ones are reported above).
  std::vector<Utterance> utterances;
  parse_utterances(text, manifest.utterances_file, &utterances, nullptr);
  const Corpus corpus = Corpus::from_parts(root, manifest, std::move(utterances));
  const uint32_t frames = manifest.frame_count;
  const std::string& ext = manifest.image_format;

  // Utterances against the frame range, and against each other.
  {
    std::vector<const Utterance*> sorted;
    for (const Utterance& u : corpus.utterances()) {
      if (u.last_frame >= frames)
        c.add(manifest.utterances_file, u.line,
              "utterance '" + u.id + "' ends at frame " + std::to_string(u.last_frame) + ", past the last frame " +
                  std::to_string(frames == 0 ? 0 : frames - 1));
      sorted.push_back(&u);
    }
    std::sort(sorted.begin(), sorted.end(), [](const Utterance* a, const Utterance* b) { return a->first_frame < b->first_frame; });
    for (size_t i = 1; i < sorted.size(); ++i)
      if (sorted[i]->first_frame <= sorted[i - 1]->last_frame)
        c.add(manifest.utterances_file, sorted[i]->line,
              "utterance '" + sorted[i]->id + "' overlaps utterance '" + sorted[i - 1]->id + "' (frames " +
                  std::to_string(sorted[i]->first_frame) + " <= " + std::to_string(sorted[i - 1]->last_frame) + ")");
    if (corpus.utterances().empty()) c.add(manifest.utterances_file, 0, "no utterances");
  }

  // Frames and landmarks of each view.
  std::array<size_t, 2> frame_files{};
  std::array<std::set<uint32_t>, 2> landmark_frames;
  uint32_t done = 0;
  const uint32_t total = frames * 2;
  for (uint32_t v = 0; v < 2; ++v) {
    const CorpusView& view = manifest.views[v];
    const bool folder = is_directory(corpus.path(view.frames_dir));
    if (!folder)
      c.add(view.frames_dir, 0, "the frame folder of view " + std::to_string(v) + " does not exist or is not a folder (manifest.json views[" +
                                    std::to_string(v) + "].frames)");
    const std::vector<std::string> names = list_files(corpus.path(view.frames_dir));
    std::vector<bool> present(frames, false);
    uint32_t reported_size = 0;
    for (const std::string& name : names) {
      uint32_t f = 0;
      const std::string rel = join_path(view.frames_dir, name);
      if (!parse_frame_name(name, ext, &f) || f >= frames) {
        c.add(rel, 0, "extra file: not a frame of this corpus (frames are 000000." + ext + " to " +
                          frame_file_name(frames == 0 ? 0 : frames - 1, ext) + ")");
        continue;
      }
      present[f] = true;
      ++frame_files[v];
      cv::Size size;
      if (::access(corpus.path(rel).c_str(), R_OK) != 0) {
        c.add(rel, 0, std::string("cannot read the image: ") + std::strerror(errno));
      } else if (!image_size(corpus.path(rel), options.decode_images, &size)) {
        c.add(rel, 0, "image does not decode");
      } else if (static_cast<uint32_t>(size.width) != view.width_px || static_cast<uint32_t>(size.height) != view.height_px) {
        if (reported_size++ < 20)
          c.add(rel, 0, "image is " + std::to_string(size.width) + "x" + std::to_string(size.height) + ", view " +
                            std::to_string(v) + " is " + std::to_string(view.width_px) + "x" + std::to_string(view.height_px));
      }
      if (progress && (++done % 64) == 0) progress(done, total, progress_user);
    }
    // Frames of another size are listed up to 20 (one wrong manifest size makes every frame one);
    // the rest in one line, so the count stays whole.
    if (reported_size > 20)
      c.add(view.frames_dir, 0, "and " + std::to_string(reported_size - 20) + " more frame(s) of view " +
                                    std::to_string(v) + " not " + std::to_string(view.width_px) + "x" +
                                    std::to_string(view.height_px));
    std::vector<uint32_t> missing;
    for (uint32_t f = 0; f < frames; ++f)
      if (!present[f]) missing.push_back(f);
    if (folder) report_runs(&c, view.frames_dir, missing, "missing");   // else the folder is the problem
    // The optional clean plate: decodable, the view's size.
    if (corpus.has_plate(v)) {
      const std::string rel = "plates/view" + std::to_string(v) + ".png";
      cv::Size size;
      if (!image_size(corpus.plate_path(v), true, &size))
        c.add(rel, 0, "clean plate does not decode");
      else if (static_cast<uint32_t>(size.width) != view.width_px || static_cast<uint32_t>(size.height) != view.height_px)
        c.add(rel, 0, "clean plate is " + std::to_string(size.width) + "x" + std::to_string(size.height) + ", view " +
                          std::to_string(v) + " is " + std::to_string(view.width_px) + "x" + std::to_string(view.height_px));
    }

    for (const std::string& name : list_files(corpus.path(view.landmarks_dir))) {
      uint32_t f = 0;
      const std::string rel = join_path(view.landmarks_dir, name);
      if (!parse_frame_name(name, "pts", &f) || f >= frames) {
        c.add(rel, 0, "extra file: not the landmarks of a frame of this corpus");
        continue;
      }
      landmark_frames[v].insert(f);
      std::string pts;
      if (!read_text_file(corpus.path(rel), &pts)) {
        c.add(rel, 0, "cannot read");
        continue;
      }
      FrameLandmarks lm;
      Error pe = parse_pts(pts, rel, &lm);
      if (!pe.ok()) {
        c.add(pe, rel);
        continue;
      }
      for (size_t k = 0; k < lm.points.size(); ++k) {
        const LandmarkPoint& p = lm.points[k];
        if (p.x_px < -static_cast<float>(view.width_px) || p.x_px > 2.0f * view.width_px ||
            p.y_px < -static_cast<float>(view.height_px) || p.y_px > 2.0f * view.height_px) {
          c.add(rel, static_cast<uint32_t>(k + 4), "landmark " + std::to_string(k) + " lies far outside the image");
          break;
        }
      }
    }
  }
  if (frame_files[0] != frame_files[1])
    c.add("manifest.json", 0, "views disagree in frame count: view 0 has " + std::to_string(frame_files[0]) +
                                  " frames, view 1 has " + std::to_string(frame_files[1]));
  if (landmark_frames[0].empty() && landmark_frames[1].empty())
    c.add(manifest.views[0].landmarks_dir, 0, "no landmarks in either view");
  {
    std::vector<uint32_t> only0, only1;
    std::set_difference(landmark_frames[0].begin(), landmark_frames[0].end(), landmark_frames[1].begin(),
                        landmark_frames[1].end(), std::back_inserter(only0));
    std::set_difference(landmark_frames[1].begin(), landmark_frames[1].end(), landmark_frames[0].begin(),
                        landmark_frames[0].end(), std::back_inserter(only1));
    report_runs(&c, manifest.views[1].landmarks_dir, only0, "has landmarks in view 0 but not in view 1");
    report_runs(&c, manifest.views[0].landmarks_dir, only1, "has landmarks in view 1 but not in view 0");
  }

  // Alignments and audio.
  std::set<std::string> known_alignment_files;
  for (const Utterance& u : corpus.utterances()) {
    if (u.lab_path.empty() && u.textgrid_path.empty())
      c.add(manifest.utterances_file, u.line, "utterance '" + u.id + "' has no alignment (" +
                                                  join_path(manifest.alignments_dir, u.id) + ".lab or .TextGrid)");
    if (!u.lab_path.empty()) {
      known_alignment_files.insert(u.lab_path);
      check_alignment(corpus, u, u.lab_path, &c);
    }
    if (!u.textgrid_path.empty()) {
      known_alignment_files.insert(u.textgrid_path);
      check_alignment(corpus, u, u.textgrid_path, &c);
    }
    if (!u.audio_path.empty()) {
      const double d = wav_duration_s(corpus.path(u.audio_path));
      if (d < 0) {
        c.add(u.audio_path, 0, "missing or not a PCM WAVE file");
      } else if (std::abs(d - u.duration_s(manifest.frame_rate_hz)) > 2.0 / manifest.frame_rate_hz) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "audio lasts %.3f s, utterance '%s' has %u frames (%.3f s)", d, u.id.c_str(),
                      u.frame_count(), u.duration_s(manifest.frame_rate_hz));
        c.add(u.audio_path, 0, buf);
      }
    }
  }
  for (const std::string& name : list_files(corpus.path(manifest.alignments_dir))) {
    const std::string rel = join_path(manifest.alignments_dir, name);
    if (!known_alignment_files.count(rel)) c.add(rel, 0, "extra file: no utterance has this id");
  }

  // Calibration.
  if (manifest.calibration_file.empty() && manifest.chessboard.dir.empty())
    c.add("manifest.json", 0, "no calibration: name a calibration file or a chessboard folder");
  if (!manifest.calibration_file.empty()) {
    StereoCalibration cal;
    Error ce = parse_calibration_yml(corpus.path(manifest.calibration_file), &cal);
    if (!ce.ok()) {
      c.add(manifest.calibration_file, 0, ce.message);
    } else {
      const std::string bp = baseline_problem(cv::norm(cal.T));
      if (!bp.empty()) c.add(manifest.calibration_file, 0, bp);
      const cv::Size sizes[2] = {cal.image_size1, cal.image_size2};
      for (uint32_t v = 0; v < 2; ++v)
        if (static_cast<uint32_t>(sizes[v].width) != manifest.views[v].width_px ||
            static_cast<uint32_t>(sizes[v].height) != manifest.views[v].height_px)
          c.add(manifest.calibration_file, 0, "image_size" + std::to_string(v + 1) + " " + std::to_string(sizes[v].width) +
                                                  "x" + std::to_string(sizes[v].height) + " differs from view " +
                                                  std::to_string(v) + "'s frames");
    }
  }
  if (!manifest.chessboard.dir.empty()) {
    const std::string d0 = join_path(manifest.chessboard.dir, "view0");
    const std::string d1 = join_path(manifest.chessboard.dir, "view1");
    const auto n0 = list_files(corpus.path(d0));
    const auto n1 = list_files(corpus.path(d1));
    for (const std::string& n : n0)
      if (!std::binary_search(n1.begin(), n1.end(), n)) c.add(join_path(d0, n), 0, "chessboard image has no pair in " + d1);
    for (const std::string& n : n1)
      if (!std::binary_search(n0.begin(), n0.end(), n)) c.add(join_path(d1, n), 0, "chessboard image has no pair in " + d0);
    if (n0.empty()) c.add(d0, 0, "no chessboard images");
  }

  // Ground truth.
  if (corpus.has_truth()) {
    std::array<TruthCamera, 2> cams;
    Error te = corpus.load_truth_cameras(&cams);
    if (!te.ok()) c.add(te, manifest.truth_dir);
    std::vector<TruthFrame> truth;
    te = corpus.load_truth_frames(&truth);
    if (!te.ok()) c.add(te, manifest.truth_dir);
    std::vector<NovelView> novel;
    te = corpus.load_novel_views(&novel);
    if (!te.ok()) {
      c.add(te, manifest.truth_dir);
    } else {
      for (const NovelView& nv : novel) {
        std::vector<uint32_t> missing;
        for (uint32_t f = nv.first_frame; f <= nv.last_frame; ++f)
          if (!file_exists(corpus.novel_image_path(nv, f))) missing.push_back(f);
        report_runs(&c, nv.frames_dir, missing, "missing");
      }
    }
  }
  if (progress) progress(total, total, progress_user);
  return c.count() == 0 ? 0 : 1;
}

}  // namespace facet::exporter
