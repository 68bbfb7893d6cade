// calibration.yml and truth camera files (cv::FileStorage YAML), with OpenCV failures turned into
// facet::format::Error at this boundary.
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include <opencv2/core/persistence.hpp>

#include "corpus_files.h"
#include "facet/exporter/corpus.h"

namespace facet::exporter {
namespace {

using format::Error;
using format::ErrorCode;

// OpenCV 4.6's YAML reader loops forever on some damaged files (found by fuzzing, e.g.
// tests/fuzz/regressions/calibration_yml/hang_*.yml). So the text is first held to the subset of
// YAML that cv::FileStorage writes for a calibration, line by line, before OpenCV sees it:
//   %YAML:1.0 (first line only), ---, ..., # comments, blank lines,
//   top-level "key: value" at column 0 (a value may be a one-line [ ... ] or start one that
//   continues on number-only lines), indented "key: value" only inside a "key: !!opencv-matrix",
//   and an unquoted value holds no ": ".
// A file larger than 1 MiB is not a calibration either.
bool is_key_char(char c, bool first) {
  return c == '_' || (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (!first && c >= '0' && c <= '9');
}

bool is_flow_continuation(const std::string& s) {
  for (char c : s)
    if (!((c >= '0' && c <= '9') || c == '+' || c == '-' || c == '.' || c == ',' || c == ' ' || c == ']' ||
          c == 'e' || c == 'E' || c == 'n' || c == 'N' || c == 'a' || c == 'i' || c == 'I' || c == 'f'))
      return false;
  return true;
}

Error prescan_yaml(const std::string& path) {
  std::string text;
  if (!read_text_file(path, &text)) return Error::make(ErrorCode::kIoError, "cannot read file", path);
  constexpr size_t kMaxBytes = 1 << 20;
  if (text.size() > kMaxBytes)
    return Error::make(ErrorCode::kInvalidValue, "larger than 1 MiB: not a calibration file", path);
  bool in_matrix = false;
  int open_brackets = 0;
  uint32_t line_no = 0;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    auto refuse = [&](const char* why) {
      return Error::make(ErrorCode::kInvalidValue, std::string("not a cv::FileStorage calibration line: ") + why,
                         path + ":" + std::to_string(line_no));
    };
    size_t indent = 0;
    while (indent < line.size() && line[indent] == ' ') ++indent;
    const std::string body = line.substr(indent);
    if (body.find('\t') != std::string::npos && body.find('"') == std::string::npos) return refuse("a tab");
    if (open_brackets > 0) {
      if (!is_flow_continuation(body)) return refuse("a [ ... ] list continues with something else than numbers");
      for (char c : body) open_brackets -= c == ']';
      if (open_brackets < 0) return refuse("unbalanced ]");
      continue;
    }
    if (body.empty() || body[0] == '#') continue;
    if (body[0] == '%') {
      if (line_no != 1 || indent != 0 || (body != "%YAML:1.0" && body != "%YAML 1.0" && body != "%YAML:1.2" && body != "%YAML 1.2"))
        return refuse("a directive other than %YAML:1.0 on the first line");
      continue;
    }
    if (body == "---" || body == "...") {
      if (indent != 0) return refuse("an indented document marker");
      in_matrix = false;
      continue;
    }
    size_t k = 0;
    while (k < body.size() && is_key_char(body[k], k == 0)) ++k;
    if (k == 0 || k >= body.size() || body[k] != ':' || (k + 1 < body.size() && body[k + 1] != ' '))
      return refuse("expected \"key: value\"");
    std::string value = body.substr(k + 1);
    while (!value.empty() && value.front() == ' ') value.erase(value.begin());
    if (indent == 0) {
      in_matrix = value.rfind("!!opencv-matrix", 0) == 0;
      if (in_matrix && value != "!!opencv-matrix") return refuse("text after !!opencv-matrix");
    } else if (!in_matrix) {
      return refuse("an indented key outside an opencv-matrix");
    }
    if (!value.empty() && value[0] == '"') {
      if (value.size() < 2 || value.back() != '"') return refuse("an unterminated string");
      continue;
    }
    if (value.find(": ") != std::string::npos) return refuse("\": \" inside a value");
    for (char c : value) {
      if (c == '[') ++open_brackets;
      if (c == ']') --open_brackets;
      if (open_brackets < 0 || open_brackets > 1) return refuse("unbalanced or nested [ ]");
    }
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

std::string baseline_problem(double baseline_m) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g m", baseline_m);
  if (!std::isfinite(baseline_m) || baseline_m < 1e-9) return "the baseline |T| is 0: the two cameras are at one place";
  if (baseline_m < kMinBaseline_m)
    return std::string("the baseline |T| = ") + buf + " is under the 1 cm a two-camera face rig needs: T is in metres";
  if (baseline_m > kMaxBaseline_m)
    return std::string("the baseline |T| = ") + buf +
           " is beyond any face rig's (at most 10 m): T is in metres (is the calibration in millimetres?)";
  return {};
}

}  // namespace facet::exporter
