// Step 1 (calibration): a stereo calibration from rendered chessboard pairs must recover the
// cameras that rendered them.
#include "facet/exporter/calibration.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "chessboard_render.h"

namespace fe = facet::exporter;

using facet::exporter::testing_support::render_board;
using facet::exporter::testing_support::rodrigues;

TEST(Calibration, StereoFromRenderedChessboardsRecoversTrueCameras) {
  fe::Intrinsics cam1;
  cam1.width_px = 640;
  cam1.height_px = 480;
  cam1.fx_px = 820;
  cam1.fy_px = 815;
  cam1.cx_px = 322.5;
  cam1.cy_px = 236.0;
  cam1.distortion = {-0.08, 0.05, 0, 0, 0};
  fe::Intrinsics cam2 = cam1;
  cam2.fx_px = 800;
  cam2.fy_px = 800;
  cam2.cx_px = 318.0;
  cam2.cy_px = 242.5;
  cam2.distortion = {0.03, -0.02, 0, 0, 0};
  // View 2 at 45 degrees yaw around a point 0.6 m in front of view 1.
  const cv::Matx33d R = rodrigues(0, -M_PI / 4, 0);
  const cv::Vec3d centre(0, 0, 0.6);
  const cv::Vec3d T = centre - R * centre;   // X2 = R X1 + T keeps `centre` on both optical axes
  const cv::Size squares(9, 6);              // 8 x 5 inner corners (asymmetric board)
  const double square_m = 0.02;
  std::vector<cv::Mat> v1, v2;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> tilt(-0.45, 0.45);
  for (int i = 0; i < 12; ++i) {
    // Board facing a direction between the two cameras, varied tilts.
    const cv::Matx33d Rb = rodrigues(tilt(rng), M_PI / 8 + tilt(rng), 0.2 * tilt(rng));
    const cv::Vec3d board_centre(0.04 * (i % 3 - 1), 0.035 * (i / 3 % 3 - 1), 0.5 + 0.04 * (i % 2));
    const cv::Vec3d tb = board_centre - Rb * cv::Vec3d(squares.width * square_m / 2,
                                                       squares.height * square_m / 2, 0);
    v1.push_back(render_board(cam1, Rb, tb, squares, square_m));
    v2.push_back(render_board(cam2, R * Rb, R * tb + T, squares, square_m));
  }
  fe::StereoRig rig;
  const fe::ChessboardPattern pattern{squares.width - 1, squares.height - 1, square_m};
  fe::Status st = fe::calibrate_stereo(v1, v2, pattern, &rig);
  ASSERT_TRUE(st.ok()) << st.to_string();
  std::printf("calibration: %d pairs, RMS %.3f px, fx1 %.2f cx1 %.2f |T| %.4f m\n", rig.pair_count,
              rig.rms_px, rig.views[0].fx_px, rig.views[0].cx_px, cv::norm(rig.T));
  EXPECT_GE(rig.pair_count, 10);
  EXPECT_LT(rig.rms_px, 0.3);
  EXPECT_NEAR(rig.views[0].fx_px, cam1.fx_px, 0.01 * cam1.fx_px);
  EXPECT_NEAR(rig.views[1].fx_px, cam2.fx_px, 0.01 * cam2.fx_px);
  EXPECT_NEAR(rig.views[0].cx_px, cam1.cx_px, 4.0);
  EXPECT_NEAR(rig.views[0].cy_px, cam1.cy_px, 4.0);
  EXPECT_NEAR(rig.views[0].distortion[0], cam1.distortion[0], 0.03);
  cv::Vec3d dr;
  cv::Rodrigues(rig.R * R.t(), dr);
  EXPECT_LT(cv::norm(dr), 0.01);                       // rotation within ~0.6 degrees
  EXPECT_LT(cv::norm(rig.T - T), 0.01 * cv::norm(T));  // baseline within 1 %

  // The calibration survives a round trip through calibration.yml (cv::FileStorage).
  const std::string path = testing::TempDir() + "facet_calibration_test.yml";
  ASSERT_TRUE(fe::write_calibration_yml(path, rig).ok());
  fe::StereoRig back;
  st = fe::read_calibration_yml(path, &back);
  ASSERT_TRUE(st.ok()) << st.to_string();
  EXPECT_NEAR(back.views[0].cx_px, rig.views[0].cx_px, 1e-9);
  EXPECT_NEAR(back.views[1].fy_px, rig.views[1].fy_px, 1e-9);
  EXPECT_NEAR(cv::norm(back.T - rig.T), 0.0, 1e-12);
  EXPECT_EQ(back.views[0].width_px, 640);
}

TEST(Calibration, TooFewBoardsIsAClearError) {
  fe::Intrinsics cam;
  cam.width_px = 320;
  cam.height_px = 240;
  cam.fx_px = cam.fy_px = 400;
  cam.cx_px = 160;
  cam.cy_px = 120;
  std::vector<cv::Mat> blank(4, cv::Mat(240, 320, CV_8UC1, cv::Scalar(128)));
  fe::StereoRig rig;
  const fe::Status st = fe::calibrate_stereo(blank, blank, {7, 5, 0.02}, &rig);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.step, "calibration");
  EXPECT_NE(st.message.find("only 0 of 4"), std::string::npos) << st.message;
}

TEST(Calibration, ModelCamerasPutCameraZeroAtGltfAxes) {
  fe::StereoRig rig;
  rig.R = rodrigues(0, -0.7, 0);
  rig.T = cv::Vec3d(0.4, 0, 0.1);
  const cv::Vec3d c(0.01, -0.02, 0.6);
  const auto cams = fe::model_cameras(rig, c);
  EXPECT_EQ(cams[0].R(0, 0), 1.0);
  EXPECT_EQ(cams[0].R(1, 1), -1.0);
  EXPECT_EQ(cams[0].R(2, 2), -1.0);
  // The model origin lands on the head centre in view-1 camera space, and view 2 agrees with the
  // stereo extrinsics.
  const cv::Vec3d X(0.03, 0.05, 0.02);
  const cv::Vec3d x1 = fe::to_camera(cams[0], X);
  EXPECT_NEAR(cv::norm(x1 - (cv::Vec3d(0.03, -0.05, -0.02) + c)), 0, 1e-12);
  EXPECT_NEAR(cv::norm(fe::to_camera(cams[1], X) - (rig.R * x1 + rig.T)), 0, 1e-12);
}
