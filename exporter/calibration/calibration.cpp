// Step 1 — stereo calibration (paper section 1.1; binocular vision as in section 2.2.2, ref. [14]).
#include "facet/exporter/calibration.h"

#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace facet::exporter {
namespace {

constexpr const char* kStep = "calibration";

cv::Mat to_gray(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat gray;
  cv::cvtColor(image, gray, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return gray;
}

bool finite_matx(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

Intrinsics intrinsics_from(const cv::Mat& K, const cv::Mat& D, cv::Size size, double shift) {
  Intrinsics in;
  in.width_px = size.width;
  in.height_px = size.height;
  in.fx_px = K.at<double>(0, 0);
  in.fy_px = K.at<double>(1, 1);
  in.cx_px = K.at<double>(0, 2) + shift;
  in.cy_px = K.at<double>(1, 2) + shift;
  cv::Mat d;
  D.convertTo(d, CV_64F);
  d = d.reshape(1, 1);
  for (int i = 0; i < 5 && i < d.cols; ++i) in.distortion[static_cast<size_t>(i)] = d.at<double>(0, i);
  return in;
}

}  // namespace

bool detect_chessboard(const cv::Mat& image, const ChessboardPattern& pattern,
                       std::vector<cv::Point2f>* corners) {
  const cv::Size size(pattern.inner_cols, pattern.inner_rows);
  cv::Mat gray = to_gray(image);
  std::vector<cv::Point2f> found;
  bool ok = cv::findChessboardCorners(
      gray, size, found, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
  if (ok) {
    cv::cornerSubPix(gray, found, cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 60, 1e-4));
  } else {
    ok = cv::findChessboardCornersSB(gray, size, found, cv::CALIB_CB_ACCURACY);
  }
  if (!ok || found.size() != static_cast<size_t>(size.area())) return false;
  for (cv::Point2f& p : found) {
    p.x += static_cast<float>(kOpenCvPixelShift);
    p.y += static_cast<float>(kOpenCvPixelShift);
  }
  *corners = std::move(found);
  return true;
}

Status calibrate_stereo(const std::vector<cv::Mat>& view1, const std::vector<cv::Mat>& view2,
                        const ChessboardPattern& pattern, StereoRig* out) {
  if (pattern.inner_cols < 2 || pattern.inner_rows < 2 || !(pattern.square_m > 0))
    return Status::error(kStep, "pattern needs >= 2x2 inner corners and a positive square size");
  if (view1.size() != view2.size())
    return Status::error(kStep, "view 1 has " + std::to_string(view1.size()) + " images, view 2 " +
                                    std::to_string(view2.size()) + "; they must pair up");
  if (view1.empty()) return Status::error(kStep, "no chessboard image pairs");
  const cv::Size size1 = view1[0].size(), size2 = view2[0].size();
  std::vector<cv::Point3f> board;
  for (int r = 0; r < pattern.inner_rows; ++r)
    for (int c = 0; c < pattern.inner_cols; ++c)
      board.emplace_back(static_cast<float>(c * pattern.square_m),
                         static_cast<float>(r * pattern.square_m), 0.0f);
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> img1, img2;
  try {
    for (size_t i = 0; i < view1.size(); ++i) {
      if (view1[i].size() != size1 || view2[i].size() != size2)
        return Status::error(kStep, "chessboard pair " + std::to_string(i) +
                                        " differs in size from the first pair");
      std::vector<cv::Point2f> c1, c2;
      if (!detect_chessboard(view1[i], pattern, &c1) || !detect_chessboard(view2[i], pattern, &c2))
        continue;
      object.push_back(board);
      img1.push_back(std::move(c1));
      img2.push_back(std::move(c2));
    }
    if (object.size() < 3)
      return Status::error(kStep, "the chessboard was found in both views of only " +
                                      std::to_string(object.size()) + " of " +
                                      std::to_string(view1.size()) +
                                      " pairs with " + std::to_string(pattern.inner_cols) + "x" +
                                      std::to_string(pattern.inner_rows) +
                                      " inner corners; at least 3 are needed (check the inner-corner count: "
                                      "--pattern of facet-export calibrate, chessboard.inner_corners of a "
                                      "corpus manifest)");
    cv::Mat K1, D1, K2, D2, R, T, E, F;
    std::vector<cv::Mat> rv, tv;
    const int flags = cv::CALIB_FIX_K3;
    cv::calibrateCamera(object, img1, size1, K1, D1, rv, tv, flags);
    cv::calibrateCamera(object, img2, size2, K2, D2, rv, tv, flags);
    const double rms = cv::stereoCalibrate(
        object, img1, img2, K1, D1, K2, D2, size1, R, T, E, F, cv::CALIB_FIX_INTRINSIC,
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-10));
    StereoRig c;
    // The corners were already in the asset convention, so no further shift of cx, cy.
    c.views[0] = intrinsics_from(K1, D1, size1, 0.0);
    c.views[1] = intrinsics_from(K2, D2, size2, 0.0);
    R.convertTo(R, CV_64F);
    T.convertTo(T, CV_64F);
    c.R = cv::Matx33d(R.ptr<double>());
    c.T = cv::Vec3d(T.ptr<double>());
    c.rms_px = rms;
    c.pair_count = static_cast<int>(object.size());
    if (!finite_matx(c.R.val, 9) || !finite_matx(c.T.val, 3) || !std::isfinite(rms))
      return Status::error(kStep, "stereo calibration did not converge (non-finite result)");
    if (cv::norm(c.T) < 1e-6)
      return Status::error(kStep, "degenerate calibration: the two cameras coincide (|T| = 0)");
    if (rms > 2.0)
      return Status::error(kStep, "degenerate calibration: stereo RMS " + std::to_string(rms) +
                                      " px exceeds 2 px (wrong pattern size or unsynchronized pairs)");
    *out = c;
  } catch (const cv::Exception& e) {
    return Status::error(kStep, std::string("OpenCV: ") + e.what());
  }
  return Status::success();
}

Status read_calibration_yml(const std::string& path, StereoRig* out) {
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ);
    if (!fs.isOpened()) return Status::error(kStep, "cannot open " + path);
    cv::Mat K1, D1, K2, D2, R, T;
    fs["K1"] >> K1;
    fs["D1"] >> D1;
    fs["K2"] >> K2;
    fs["D2"] >> D2;
    fs["R"] >> R;
    fs["T"] >> T;
    if (K1.empty() || K2.empty() || R.empty() || T.empty())
      return Status::error(kStep, path + ": needs K1, K2, R and T");
    if (K1.size() != cv::Size(3, 3) || K2.size() != cv::Size(3, 3) || R.total() != 9 || T.total() != 3)
      return Status::error(kStep, path + ": K1, K2, R must be 3x3 and T 3x1");
    if (D1.empty()) D1 = cv::Mat::zeros(1, 5, CV_64F);
    if (D2.empty()) D2 = cv::Mat::zeros(1, 5, CV_64F);
    auto read_size = [&fs](const char* key, cv::Size* size) {
      const cv::FileNode n = fs[key];
      if (n.isSeq() && n.size() == 2) *size = cv::Size(static_cast<int>(n[0]), static_cast<int>(n[1]));
    };
    cv::Size size1, size2;
    read_size("image_size1", &size1);
    read_size("image_size2", &size2);
    if (size2.area() == 0) size2 = size1;
    StereoRig c;
    K1.convertTo(K1, CV_64F);
    K2.convertTo(K2, CV_64F);
    c.views[0] = intrinsics_from(K1, D1, size1, kOpenCvPixelShift);
    c.views[1] = intrinsics_from(K2, D2, size2, kOpenCvPixelShift);
    R.convertTo(R, CV_64F);
    T.convertTo(T, CV_64F);
    R = R.reshape(1, 3).clone();
    T = T.reshape(1, 3).clone();
    c.R = cv::Matx33d(R.ptr<double>());
    c.T = cv::Vec3d(T.ptr<double>());
    double rms = 0;
    if (!fs["rms_px"].empty()) fs["rms_px"] >> rms;
    c.rms_px = rms;
    if (!fs["pair_count"].empty()) fs["pair_count"] >> c.pair_count;
    if (!finite_matx(c.R.val, 9) || !finite_matx(c.T.val, 3) || cv::norm(c.T) < 1e-9)
      return Status::error(kStep, path + ": degenerate calibration (non-finite R/T or |T| = 0)");
    *out = c;
  } catch (const cv::Exception& e) {
    return Status::error(kStep, path + ": " + e.what());
  }
  return Status::success();
}

Status write_calibration_yml(const std::string& path, const StereoRig& calib) {
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    if (!fs.isOpened()) return Status::error(kStep, "cannot write " + path);
    for (int v = 0; v < 2; ++v) {
      const Intrinsics& in = calib.views[static_cast<size_t>(v)];
      cv::Matx33d K = in.K();
      K(0, 2) -= kOpenCvPixelShift;
      K(1, 2) -= kOpenCvPixelShift;
      fs << (v == 0 ? "K1" : "K2") << cv::Mat(K);
      fs << (v == 0 ? "D1" : "D2") << in.distortion_mat();
    }
    fs << "R" << cv::Mat(calib.R);
    fs << "T" << cv::Mat(calib.T);
    fs << "image_size1" << "[" << calib.views[0].width_px << calib.views[0].height_px << "]";
    fs << "image_size2" << "[" << calib.views[1].width_px << calib.views[1].height_px << "]";
    fs << "rms_px" << calib.rms_px;
    fs << "pair_count" << calib.pair_count;
    fs << "units" << "m";
  } catch (const cv::Exception& e) {
    return Status::error(kStep, path + ": " + e.what());
  }
  return Status::success();
}

std::array<ModelCamera, 2> model_cameras(const StereoRig& calib,
                                         const cv::Vec3d& head_centre_cam1) {
  const cv::Matx33d F(1, 0, 0, 0, -1, 0, 0, 0, -1);
  std::array<ModelCamera, 2> cams;
  cams[0].intrinsics = calib.views[0];
  cams[0].R = F;
  cams[0].t = head_centre_cam1;
  cams[1].intrinsics = calib.views[1];
  cams[1].R = calib.R * F;
  cams[1].t = calib.R * head_centre_cam1 + calib.T;
  return cams;
}

}  // namespace facet::exporter
