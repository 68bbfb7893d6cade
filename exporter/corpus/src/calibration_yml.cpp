// calibration.yml and truth camera files (cv::FileStorage YAML), with OpenCV failures turned into
// facet::format::Error at this boundary.
#include <cmath>
#include <exception>
#include <string>

#include <opencv2/core/persistence.hpp>

#include "corpus_files.h"
#include "facet/exporter/corpus.h"

namespace facet::exporter {
namespace {

using format::Error;
using format::ErrorCode;

// OpenCV 4.6's YAML reader loops forever on some damaged files (found by fuzzing: an indented
// mapping line followed by a line that starts with ':', tests/fuzz/regressions/calibration_yml/
// hang_empty_key.yml). A calibration file never needs a mapping entry without a key, so such a
// line is refused here, before OpenCV sees the text; so is a file too large to be a calibration.
Error prescan_yaml(const std::string& path) {
  std::string text;
  if (!read_text_file(path, &text)) return Error::make(ErrorCode::kIoError, "cannot read file", path);
  constexpr size_t kMaxBytes = 1 << 20;
  if (text.size() > kMaxBytes)
    return Error::make(ErrorCode::kInvalidValue, "larger than 1 MiB: not a calibration file", path);
  uint32_t line = 1;
  for (size_t i = 0; i < text.size(); ++line) {
    size_t j = i;
    while (j < text.size() && (text[j] == ' ' || text[j] == '\t')) ++j;
    if (j < text.size() && text[j] == ':')
      return Error::make(ErrorCode::kInvalidValue, "a mapping entry without a key", path + ":" + std::to_string(line));
    const size_t nl = text.find('\n', i);
    if (nl == std::string::npos) break;
    i = nl + 1;
  }
  return Error{};
}

Error open_storage(const std::string& path, cv::FileStorage* fs) {
  if (!file_exists(path)) return Error::make(ErrorCode::kIoError, "cannot open file", path);
  if (Error e = prescan_yaml(path); !e.ok()) return e;
  try {
    if (!fs->open(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML))
      return Error::make(ErrorCode::kInvalidValue, "not a cv::FileStorage YAML file", path);
  } catch (const cv::Exception& ex) {
    return Error::make(ErrorCode::kInvalidValue, "does not parse as cv::FileStorage YAML: " + ex.err, path);
  }
  return Error{};
}

Error read_matrix(const cv::FileStorage& fs, const std::string& path, const char* key, int rows, int cols,
                  cv::Mat* out, bool allow_4_or_8 = false) {
  cv::FileNode n = fs[key];
  if (n.empty()) return Error::make(ErrorCode::kMissingProperty, std::string("missing matrix '") + key + "'", path);
  // Declared rows/cols are checked against the data before OpenCV allocates rows * cols
  // elements (a one-character change of "cols" must not ask for gigabytes).
  if (!n.isMap()) return Error::make(ErrorCode::kInvalidValue, std::string("'") + key + "' is not an opencv-matrix", path);
  const cv::FileNode nr = n["rows"], nc = n["cols"], nd = n["data"];
  if (!nr.isInt() || !nc.isInt() || !nd.isSeq() || static_cast<int>(nr) < 1 || static_cast<int>(nc) < 1 ||
      static_cast<int>(nr) > 64 || static_cast<int>(nc) > 64 ||
      nd.size() != static_cast<size_t>(static_cast<int>(nr)) * static_cast<size_t>(static_cast<int>(nc)))
    return Error::make(ErrorCode::kInvalidValue, std::string("'") + key + "' is not an opencv-matrix with 1..64 rows and cols and rows * cols data values", path);
  cv::Mat m;
  try {
    n >> m;
  } catch (const cv::Exception& ex) {
    return Error::make(ErrorCode::kInvalidValue, std::string("'") + key + "' is not an opencv-matrix: " + ex.err, path);
  }
  if (m.empty()) return Error::make(ErrorCode::kInvalidValue, std::string("'") + key + "' is not an opencv-matrix", path);
  m.convertTo(m, CV_64F);
  if (allow_4_or_8 && (m.total() == 4 || m.total() == 5 || m.total() == 8 || m.total() == 12 || m.total() == 14)) {
    m = m.reshape(1, 1);
  } else if (m.rows * m.cols == rows * cols && (m.rows == 1 || m.cols == 1) && (rows == 1 || cols == 1)) {
    m = m.reshape(1, rows);
  } else if (m.rows != rows || m.cols != cols) {
    return Error::make(ErrorCode::kInvalidValue,
                       std::string("'") + key + "' is " + std::to_string(m.rows) + "x" + std::to_string(m.cols) +
                           ", expected " + std::to_string(rows) + "x" + std::to_string(cols),
                       path);
  }
  for (auto it = m.begin<double>(); it != m.end<double>(); ++it)
    if (!std::isfinite(*it)) return Error::make(ErrorCode::kNonFinite, std::string("'") + key + "' is not finite", path);
  *out = m;
  return Error{};
}

Error read_size(const cv::FileStorage& fs, const std::string& path, const char* key, cv::Size* out) {
  cv::FileNode n = fs[key];
  if (n.empty()) return Error::make(ErrorCode::kMissingProperty, std::string("missing '") + key + "' [width, height]", path);
  if (!n.isSeq() || n.size() != 2 || !n[0].isInt() || !n[1].isInt())
    return Error::make(ErrorCode::kInvalidValue, std::string("'") + key + "' must be [width, height]", path);
  *out = cv::Size(static_cast<int>(n[0]), static_cast<int>(n[1]));
  if (out->width <= 0 || out->height <= 0)
    return Error::make(ErrorCode::kInvalidValue, std::string("'") + key + "' must be positive", path);
  return Error{};
}

Error check_rotation(const cv::Mat& R, const std::string& path, const char* key) {
  cv::Mat I = R * R.t() - cv::Mat::eye(3, 3, CV_64F);
  if (cv::norm(I, cv::NORM_INF) > 1e-3 || std::abs(cv::determinant(R) - 1.0) > 1e-3)
    return Error::make(ErrorCode::kInvalidValue, std::string("'") + key + "' is not a rotation matrix", path);
  return Error{};
}

Error check_intrinsics(const cv::Mat& K, const std::string& path, const char* key) {
  if (!(K.at<double>(0, 0) > 0 && K.at<double>(1, 1) > 0) || K.at<double>(2, 2) != 1.0 ||
      K.at<double>(1, 0) != 0 || K.at<double>(2, 0) != 0 || K.at<double>(2, 1) != 0)
    return Error::make(ErrorCode::kInvalidValue,
                       std::string("'") + key + "' is not a camera matrix [fx 0 cx; 0 fy cy; 0 0 1]", path);
  return Error{};
}

}  // namespace

static Error parse_calibration_yml_impl(const std::string& path, StereoCalibration* out) {
  *out = StereoCalibration{};
  cv::FileStorage fs;
  Error e = open_storage(path, &fs);
  if (!e.ok()) return e;
  StereoCalibration c;
  if (!(e = read_matrix(fs, path, "K1", 3, 3, &c.K1)).ok()) return e;
  if (!(e = check_intrinsics(c.K1, path, "K1")).ok()) return e;
  if (!(e = read_matrix(fs, path, "D1", 1, 5, &c.D1, true)).ok()) return e;
  if (!(e = read_matrix(fs, path, "K2", 3, 3, &c.K2)).ok()) return e;
  if (!(e = check_intrinsics(c.K2, path, "K2")).ok()) return e;
  if (!(e = read_matrix(fs, path, "D2", 1, 5, &c.D2, true)).ok()) return e;
  if (!(e = read_matrix(fs, path, "R", 3, 3, &c.R)).ok()) return e;
  if (!(e = check_rotation(c.R, path, "R")).ok()) return e;
  if (!(e = read_matrix(fs, path, "T", 3, 1, &c.T)).ok()) return e;
  if (!(e = read_size(fs, path, "image_size1", &c.image_size1)).ok()) return e;
  if (!(e = read_size(fs, path, "image_size2", &c.image_size2)).ok()) return e;
  cv::FileNode rms = fs["rms_px"];
  if (!rms.empty() && rms.isReal()) c.rms_px = static_cast<double>(rms);
  *out = c;
  return Error{};
}

static Error parse_truth_camera_yml_impl(const std::string& path, TruthCamera* out) {
  *out = TruthCamera{};
  cv::FileStorage fs;
  Error e = open_storage(path, &fs);
  if (!e.ok()) return e;
  TruthCamera tc;
  cv::Mat K, D, R, t;
  cv::Size size;
  if (!(e = read_matrix(fs, path, "K", 3, 3, &K)).ok()) return e;
  if (!(e = check_intrinsics(K, path, "K")).ok()) return e;
  if (!(e = read_matrix(fs, path, "D", 1, 5, &D)).ok()) return e;
  if (!(e = read_matrix(fs, path, "R", 3, 3, &R)).ok()) return e;
  if (!(e = check_rotation(R, path, "R")).ok()) return e;
  if (!(e = read_matrix(fs, path, "t", 3, 1, &t)).ok()) return e;
  if (!(e = read_size(fs, path, "image_size", &size)).ok()) return e;
  cv::FileNode name = fs["name"];
  if (name.isString()) tc.name = static_cast<std::string>(name);
  cv::FileNode yaw = fs["yaw_deg"];
  if (yaw.isReal() || yaw.isInt()) tc.yaw_deg = static_cast<double>(yaw);
  format::Camera& c = tc.camera;
  c.name = tc.name;
  c.image_width_px = static_cast<uint32_t>(size.width);
  c.image_height_px = static_cast<uint32_t>(size.height);
  c.fx_px = K.at<double>(0, 0);
  c.fy_px = K.at<double>(1, 1);
  c.cx_px = K.at<double>(0, 2);
  c.cy_px = K.at<double>(1, 2);
  for (int i = 0; i < 5; ++i) c.distortion[static_cast<size_t>(i)] = D.at<double>(0, i);
  for (int i = 0; i < 9; ++i) c.R[static_cast<size_t>(i)] = R.at<double>(i / 3, i % 3);
  for (int i = 0; i < 3; ++i) c.t[static_cast<size_t>(i)] = t.at<double>(i, 0);
  *out = tc;
  return Error{};
}

// OpenCV's FileNode accessors throw cv::Exception on nodes of an unexpected kind (a sequence
// where a map is expected, ...) and its YAML reader std::length_error on some damaged files; a
// hostile file must give an Error, not an exception.
Error parse_calibration_yml(const std::string& path, StereoCalibration* out) {
  try {
    return parse_calibration_yml_impl(path, out);
  } catch (const cv::Exception& ex) {
    *out = StereoCalibration{};
    return Error::make(ErrorCode::kInvalidValue, "not a valid calibration file: " + ex.err, path);
  } catch (const std::exception& ex) {  // OpenCV's YAML reader can also throw std::length_error
    *out = StereoCalibration{};
    return Error::make(ErrorCode::kInvalidValue, std::string("not a valid calibration file: ") + ex.what(), path);
  }
}

Error parse_truth_camera_yml(const std::string& path, TruthCamera* out) {
  try {
    return parse_truth_camera_yml_impl(path, out);
  } catch (const cv::Exception& ex) {
    *out = TruthCamera{};
    return Error::make(ErrorCode::kInvalidValue, "not a valid camera file: " + ex.err, path);
  } catch (const std::exception& ex) {  // OpenCV's YAML reader can also throw std::length_error
    *out = TruthCamera{};
    return Error::make(ErrorCode::kInvalidValue, std::string("not a valid camera file: ") + ex.what(), path);
  }
}

}  // namespace facet::exporter
