// facet/exporter/calibration.h — step 1: the calibrated stereo pair (paper section 1.1, two
// synchronized and calibrated cameras, front and half-profile; binocular vision of section 2.2.2).
//
// Either stereo-calibrates from chessboard image pairs with OpenCV (intrinsics and distortion per
// camera, then R, T of view 2 relative to view 1 with the intrinsics fixed) or reads/writes
// calibration.yml (cv::FileStorage keys K1 D1 K2 D2 R T, image_size1, image_size2, rms_px; the
// layout docs/corpus-format.md describes and the corpus reader parses).
//
//   facet::exporter::ChessboardPattern pattern{9, 6, 0.025};
//   facet::exporter::StereoRig calib;
//   Status st = facet::exporter::calibrate_stereo(view1_images, view2_images, pattern, &calib);
//   std::array<ModelCamera, 2> cams = facet::exporter::model_cameras(calib, head_centre_cam1);
//
// Units: T in metres (the pattern's square size is given in metres). Intrinsics in the asset's
// pixel convention (camera_model.h). All functions are thread-safe on distinct outputs.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "facet/exporter/camera_model.h"
#include "facet/exporter/status.h"

namespace facet::exporter {

// A chessboard: the number of inner corners along a row and along a column, and the square size.
struct ChessboardPattern {
  int inner_cols = 0;
  int inner_rows = 0;
  double square_m = 0;
};

// The calibrated pair: view 1 (frontal, index 0) and view 2 (half-profile, index 1).
// X_cam2 = R * X_cam1 + T.
struct StereoRig {
  std::array<Intrinsics, 2> views;
  cv::Matx33d R = cv::Matx33d::eye();
  cv::Vec3d T{0, 0, 0};
  double rms_px = 0;              // stereo reprojection RMS; 0 when read from a file without it
  int pair_count = 0;             // chessboard pairs used (0 when read from a file)
};

// Finds the inner corners of `pattern` in an 8-bit image (gray or BGR). Corners are returned in
// the asset pixel convention, row-major, sub-pixel refined. Returns false when not found.
bool detect_chessboard(const cv::Mat& image, const ChessboardPattern& pattern,
                       std::vector<cv::Point2f>* corners);

// Stereo calibration from image pairs (same index = same instant). Pairs where the board is not
// found in both views are skipped. Errors: fewer than 3 usable pairs, images of different sizes
// within a view, a non-finite or degenerate result (|T| == 0, RMS > 2 px).
Status calibrate_stereo(const std::vector<cv::Mat>& view1, const std::vector<cv::Mat>& view2,
                        const ChessboardPattern& pattern, StereoRig* out);

// calibration.yml I/O (cv::FileStorage YAML). Intrinsics in the file use OpenCV's pixel-centre
// convention (as OpenCV's own tools write them); conversion happens here.
Status read_calibration_yml(const std::string& path, StereoRig* out);
Status write_calibration_yml(const std::string& path, const StereoRig& calib);

// The model-space cameras of asset.h. Model space = view-1 camera frame with the axes turned to
// glTF (x, -y, -z) and the origin moved to `head_centre_cam1` (a point in view-1 camera space,
// metres): X_cam1 = F * X_model + c with F = diag(1, -1, -1), so camera 0 has R = F, t = c and
// camera 1 has R = R_stereo * F, t = R_stereo * c + T.
std::array<ModelCamera, 2> model_cameras(const StereoRig& calib,
                                         const cv::Vec3d& head_centre_cam1);

}  // namespace facet::exporter
