// Corpus accessors: lazy per-frame loading of images, landmarks and alignments.
#include <opencv2/imgcodecs.hpp>

#include "corpus_files.h"
#include "facet/exporter/corpus.h"

namespace facet::exporter {

using format::Error;
using format::ErrorCode;

std::string CorpusProblem::to_string() const {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line);
  return s + ": " + message;
}

std::string Corpus::path(const std::string& relative) const { return join_path(root_, relative); }

std::string Corpus::image_path(uint32_t frame, uint32_t view) const {
  if (view >= manifest_.views.size()) return {};
  return path(join_path(manifest_.views[view].frames_dir, frame_file_name(frame, manifest_.image_format)));
}

std::string Corpus::landmarks_path(uint32_t frame, uint32_t view) const {
  if (view >= manifest_.views.size()) return {};
  return path(join_path(manifest_.views[view].landmarks_dir, frame_file_name(frame, "pts")));
}

namespace {

// Reads an 8-bit BGR image of the size of view `v`.
Error read_view_image(const std::string& p, const CorpusView& v, cv::Mat* bgr) {
  cv::Mat m;
  try {
    m = cv::imread(p, cv::IMREAD_COLOR);
  } catch (const cv::Exception& ex) {
    return Error::make(ErrorCode::kImageDecode, std::string("image does not decode: ") + ex.what(), p);
  }
  if (m.empty()) return Error::make(ErrorCode::kImageDecode, "image does not decode", p);
  if (static_cast<uint32_t>(m.cols) != v.width_px || static_cast<uint32_t>(m.rows) != v.height_px)
    return Error::make(ErrorCode::kImageSize,
                       "image is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) + ", the manifest says " +
                           std::to_string(v.width_px) + "x" + std::to_string(v.height_px),
                       p);
  *bgr = std::move(m);
  return Error{};
}

}  // namespace

Error Corpus::load_image(uint32_t frame, uint32_t view, cv::Mat* bgr) const {
  if (frame >= frame_count() || view >= view_count())
    return Error::make(ErrorCode::kIndexOutOfRange,
                       "frame " + std::to_string(frame) + " view " + std::to_string(view) + " out of range");
  const std::string p = image_path(frame, view);
  if (!file_exists(p)) return Error::make(ErrorCode::kIoError, "missing frame", p);
  return read_view_image(p, manifest_.views[view], bgr);
}

std::string Corpus::plate_path(uint32_t view) const {
  if (view >= manifest_.views.size()) return {};
  return path("plates/view" + std::to_string(view) + ".png");
}

bool Corpus::has_plate(uint32_t view) const { return view < view_count() && file_exists(plate_path(view)); }

Error Corpus::load_plate(uint32_t view, cv::Mat* bgr) const {
  if (view >= view_count()) return Error::make(ErrorCode::kIndexOutOfRange, "view " + std::to_string(view) + " out of range");
  const std::string p = plate_path(view);
  if (!file_exists(p)) return Error::make(ErrorCode::kIoError, "missing clean plate", p);
  return read_view_image(p, manifest_.views[view], bgr);
}

bool Corpus::has_landmarks(uint32_t frame, uint32_t view) const {
  return frame < frame_count() && view < view_count() && file_exists(landmarks_path(frame, view));
}

Error Corpus::load_landmarks(uint32_t frame, uint32_t view, FrameLandmarks* out) const {
  if (frame >= frame_count() || view >= view_count())
    return Error::make(ErrorCode::kIndexOutOfRange, "frame or view out of range");
  const std::string p = landmarks_path(frame, view);
  std::string text;
  if (!read_text_file(p, &text)) return Error::make(ErrorCode::kIoError, "cannot read landmarks", p);
  return parse_pts(text, p, out);
}

Error Corpus::load_alignment(const Utterance& u, std::vector<TimedPhoneme>* out) const {
  out->clear();
  if (!u.lab_path.empty()) return parse_alignment_file(path(u.lab_path), out);
  if (!u.textgrid_path.empty()) return parse_alignment_file(path(u.textgrid_path), out);
  return Error::make(ErrorCode::kIoError, "utterance '" + u.id + "' has no alignment (.lab or .TextGrid)",
                     join_path(manifest_.alignments_dir, u.id + ".lab"));
}

Error Corpus::load_calibration(StereoCalibration* out) const {
  if (manifest_.calibration_file.empty())
    return Error::make(ErrorCode::kMissingProperty, "the manifest names no calibration file", "manifest.json");
  return parse_calibration_yml(path(manifest_.calibration_file), out);
}

std::vector<ChessboardPair> Corpus::chessboard_pairs() const {
  std::vector<ChessboardPair> pairs;
  if (manifest_.chessboard.dir.empty()) return pairs;
  const std::string d0 = join_path(manifest_.chessboard.dir, "view0");
  const std::string d1 = join_path(manifest_.chessboard.dir, "view1");
  for (const std::string& name : list_files(path(d0)))
    if (file_exists(path(join_path(d1, name)))) pairs.push_back(ChessboardPair{join_path(d0, name), join_path(d1, name)});
  return pairs;
}

std::string Corpus::novel_image_path(const NovelView& view, uint32_t frame) const {
  return path(join_path(view.frames_dir, frame_file_name(frame, manifest_.image_format)));
}

}  // namespace facet::exporter
