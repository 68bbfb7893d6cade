// `facet-export calibrate` on chessboard photographs rendered from known cameras: the written
// calibration.yml must hold those cameras; bad usage and unusable images must give clear errors.
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "chessboard_render.h"
#include "facet/exporter/calibration.h"
#include "tool_runner.h"

namespace fe = facet::exporter;
using facet::exporter::testing_support::render_board;
using facet::exporter::testing_support::rodrigues;
using facet::testing_support::run_tool;
using facet::testing_support::ToolRun;

namespace {

struct Rig {
  fe::Intrinsics cam1, cam2;
  cv::Matx33d R;
  cv::Vec3d T;
};

Rig true_rig() {
  Rig r;
  r.cam1.width_px = 640;
  r.cam1.height_px = 480;
  r.cam1.fx_px = 810;
  r.cam1.fy_px = 808;
  r.cam1.cx_px = 318.5;
  r.cam1.cy_px = 243.0;
  r.cam1.distortion = {-0.06, 0.04, 0, 0, 0};
  r.cam2 = r.cam1;
  r.cam2.fx_px = r.cam2.fy_px = 790;
  r.cam2.cx_px = 324.0;
  r.cam2.cy_px = 238.5;
  r.cam2.distortion = {0.02, -0.01, 0, 0, 0};
  r.R = rodrigues(0, -M_PI / 4, 0);
  const cv::Vec3d centre(0, 0, 0.6);
  r.T = centre - r.R * centre;
  return r;
}

// Renders `n` board pairs as PNG files DIR/view1/NN.png and DIR/view2/NN.png.
void write_boards(const std::string& dir, const Rig& rig, int n, cv::Size squares, double square_m) {
  ::mkdir(dir.c_str(), 0755);
  ::mkdir((dir + "/view1").c_str(), 0755);
  ::mkdir((dir + "/view2").c_str(), 0755);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> tilt(-0.4, 0.4);
  for (int i = 0; i < n; ++i) {
    const cv::Matx33d Rb = rodrigues(tilt(rng), M_PI / 8 + tilt(rng), 0.2 * tilt(rng));
    const cv::Vec3d c(0.04 * (i % 3 - 1), 0.035 * (i / 3 % 3 - 1), 0.5 + 0.04 * (i % 2));
    const cv::Vec3d tb = c - Rb * cv::Vec3d(squares.width * square_m / 2, squares.height * square_m / 2, 0);
    char name[32];
    std::snprintf(name, sizeof name, "/%02d.png", i);
    cv::imwrite(dir + "/view1" + name, render_board(rig.cam1, Rb, tb, squares, square_m));
    cv::imwrite(dir + "/view2" + name, render_board(rig.cam2, rig.R * Rb, rig.R * tb + rig.T, squares, square_m));
  }
}

std::string scratch(const std::string& name) {
  const std::string d = testing::TempDir() + "facet_calibrate_tool_" + name;
  ::mkdir(d.c_str(), 0755);
  return d;
}

}  // namespace

TEST(CalibrateTool, RecoversTheRenderingCameras) {
  const Rig rig = true_rig();
  const std::string dir = scratch("ok");
  write_boards(dir, rig, 12, {9, 6}, 0.025);
  const std::string yml = dir + "/calibration.yml";
  std::remove(yml.c_str());
  const ToolRun run = run_tool({FACET_EXPORT_BIN, "calibrate", "--pattern", "8x5", "--square-mm", "25", "--view1",
                                dir + "/view1/*.png", "--view2", dir + "/view2/*.png", "-o", yml},
                               240);
  ASSERT_EQ(run.exit_code, 0) << run.err << run.out;
  EXPECT_NE(run.out.find("stereo RMS"), std::string::npos) << run.out;
  fe::StereoRig got;
  const fe::Status st = fe::read_calibration_yml(yml, &got);
  ASSERT_TRUE(st.ok()) << st.to_string();
  std::printf("calibrate tool: %d pairs, RMS %.3f px, fx1 %.2f, |T| %.4f m\n", got.pair_count, got.rms_px,
              got.views[0].fx_px, cv::norm(got.T));
  EXPECT_LT(got.rms_px, 0.5);   // issue 4: calibration RMS under 0.5 px
  EXPECT_GT(got.rms_px, 0.0);
  EXPECT_NEAR(got.views[0].fx_px, rig.cam1.fx_px, 0.01 * rig.cam1.fx_px);
  EXPECT_NEAR(got.views[1].fx_px, rig.cam2.fx_px, 0.01 * rig.cam2.fx_px);
  EXPECT_NEAR(got.views[0].cx_px, rig.cam1.cx_px, 4.0);
  EXPECT_NEAR(got.views[1].cy_px, rig.cam2.cy_px, 4.0);
  EXPECT_EQ(got.views[0].width_px, 640);
  cv::Vec3d dr;
  cv::Rodrigues(got.R * rig.R.t(), dr);
  EXPECT_LT(cv::norm(dr), 0.01);
  // The square size is read in millimetres: the baseline comes out in metres.
  EXPECT_LT(cv::norm(got.T - rig.T), 0.01 * cv::norm(rig.T));
}

TEST(CalibrateTool, WrongPatternIsAClearErrorAndKeepsTheOldFile) {
  const Rig rig = true_rig();
  const std::string dir = scratch("wrong");
  write_boards(dir, rig, 4, {9, 6}, 0.025);
  const std::string yml = dir + "/calibration.yml";
  {
    std::FILE* f = std::fopen(yml.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("%YAML:1.0\nold: 1\n", f);
    std::fclose(f);
  }
  const ToolRun run = run_tool({FACET_EXPORT_BIN, "calibrate", "--pattern", "7x7", "--square-mm", "25", "--view1",
                                dir + "/view1/*.png", "--view2", dir + "/view2/*.png", "-o", yml},
                               240);
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_NE(run.err.find("calibration:"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("check the inner-corner count: --pattern"), std::string::npos) << run.err;
  std::FILE* f = std::fopen(yml.c_str(), "r");
  ASSERT_NE(f, nullptr);
  char line[64] = {};
  ASSERT_NE(std::fgets(line, sizeof line, f), nullptr);
  std::fclose(f);
  EXPECT_STREQ(line, "%YAML:1.0\n");   // untouched
}

TEST(CalibrateTool, BadUsageAndMismatchedViews) {
  const std::string dir = scratch("usage");
  ToolRun run = run_tool({FACET_EXPORT_BIN, "calibrate", "--pattern", "9", "--square-mm", "25", "--view1", "a",
                          "--view2", "b", "-o", dir + "/c.yml"},
                         30);
  EXPECT_EQ(run.exit_code, 64);
  EXPECT_NE(run.err.find("--pattern '9'"), std::string::npos) << run.err;
  run = run_tool({FACET_EXPORT_BIN, "calibrate", "--pattern", "9x6", "--square-mm", "-3", "--view1", "a", "--view2",
                  "b", "-o", dir + "/c.yml"},
                 30);
  EXPECT_EQ(run.exit_code, 64);
  EXPECT_NE(run.err.find("--square-mm"), std::string::npos) << run.err;
  run = run_tool({FACET_EXPORT_BIN, "calibrate", "--pattern", "9x6", "--square-mm", "25", "--view1",
                  dir + "/nothing*.png", "--view2", dir + "/nothing*.png", "-o", dir + "/c.yml"},
                 30);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("no file matches --view1"), std::string::npos) << run.err;
  const Rig rig = true_rig();
  write_boards(dir, rig, 3, {9, 6}, 0.025);
  std::remove((dir + "/view2/02.png").c_str());
  run = run_tool({FACET_EXPORT_BIN, "calibrate", "--pattern", "8x5", "--square-mm", "25", "--view1",
                  dir + "/view1/*.png", "--view2", dir + "/view2/*.png", "-o", dir + "/c.yml"},
                 60);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("--view1 matches 3 files but --view2 matches 2"), std::string::npos) << run.err;
  run = run_tool({FACET_EXPORT_BIN}, 30);
  EXPECT_EQ(run.exit_code, 64);
  run = run_tool({FACET_EXPORT_BIN, "corpus", "-o", "x.glb", "--modes", "many"}, 30);
  EXPECT_EQ(run.exit_code, 64);
  EXPECT_NE(run.err.find("--modes"), std::string::npos) << run.err;
}
