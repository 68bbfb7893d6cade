// Checks the report.json that the quality_e2e_chain test writes (small synthetic corpus ->
// facet-export --hold-out -> facet-eval), and prints its scores (labels: e2e).
// - QualityChain.*: the chain is sound (every view and yaw scored, finite numbers, the truth read
//   right, the stages ordered as they must be);
// - QualityTargets.*: the targets of issue 7, one test each.
// The report path comes from the environment variable FACET_QUALITY_REPORT.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

using nlohmann::json;

// The JSON at `path`, or null when it is absent or does not parse.
json read_json(const std::string& path) {
  json r;
  std::ifstream in(path);
  if (!in) return r;
  try {
    in >> r;
  } catch (const std::exception&) {
    r = json();
  }
  return r;
}

const json& report() {
  static const json j = [] {
    const char* path = std::getenv("FACET_QUALITY_REPORT");
    return path ? read_json(path) : json();
  }();
  return j;
}

const json* view(const std::string& name, const json& r = report()) {
  if (!r.contains("views")) return nullptr;
  for (const json& v : r["views"])
    if (v.value("name", "") == name) return &v;
  return nullptr;
}

double num(const json& j, const char* variant, const char* key) {
  if (!j.contains(variant) || !j[variant].contains(key) || !j[variant][key].is_number()) return NAN;
  return j[variant][key].get<double>();
}

TEST(QualityChain, ReportHasEveryViewAndYaw) {
  ASSERT_TRUE(report().is_object()) << "no readable report at $FACET_QUALITY_REPORT";
  for (const char* name : {"view1", "view2", "yaw15", "yaw30", "yaw60"}) {
    const json* v = view(name);
    ASSERT_NE(v, nullptr) << name;
    for (const char* variant : {"reconstruction", "planned", "step_baseline", "linear_baseline"}) {
      EXPECT_GT((*v)[variant].value("frames", 0), 0) << name << " " << variant;
      EXPECT_TRUE(std::isfinite(num(*v, variant, "mouth_psnr_db"))) << name << " " << variant;
      EXPECT_TRUE(std::isfinite(num(*v, variant, "face_ssim"))) << name << " " << variant;
    }
    std::printf("%-6s mouth PSNR dB: reconstruction %.2f planned %.2f step %.2f linear %.2f | SSIM rec %.4f | "
                "true texture %.2f fitted blend %.2f | landmark err rec %.2f px\n",
                name, num(*v, "reconstruction", "mouth_psnr_db"), num(*v, "planned", "mouth_psnr_db"),
                num(*v, "step_baseline", "mouth_psnr_db"), num(*v, "linear_baseline", "mouth_psnr_db"),
                num(*v, "reconstruction", "mouth_ssim"), num(*v, "true_texture_reference", "mouth_psnr_db"),
                num(*v, "fitted_blend_reference", "mouth_psnr_db"), num(*v, "reconstruction", "landmark_error_px"));
  }
}

// report_mirror.json: the same run with --mirror (the far side drawn as the mirror image of the
// captured side past the default threshold, about 37 degrees).
// The report beside $FACET_QUALITY_REPORT with `suffix` before ".json".
json sibling_report(const std::string& suffix) {
  const char* path = std::getenv("FACET_QUALITY_REPORT");
  if (!path) return json();
  const std::string p = path;
  const size_t dot = p.rfind(".json");
  return dot == std::string::npos ? json() : read_json(p.substr(0, dot) + suffix + ".json");
}

const json& mirror_report() {
  static const json j = sibling_report("_mirror");
  return j;
}

const json& gaussian_report() {
  static const json j = sibling_report("_gaussian");
  return j;
}

TEST(QualityChain, TheFarSideIsScoredAndMirroredOnlyWhenAsked) {
  ASSERT_TRUE(report().is_object());
  ASSERT_TRUE(mirror_report().is_object()) << "no report_mirror.json beside $FACET_QUALITY_REPORT";
  EXPECT_EQ(report().value("mirror_far_side", true), false);
  EXPECT_EQ(mirror_report().value("mirror_far_side", false), true);
  // The capture views and the yaws on the captured side are drawn alike.
  for (const char* name : {"view1", "view2", "yaw15", "yaw30", "yaw60"}) {
    const json* a = view(name);
    const json* b = view(name, mirror_report());
    ASSERT_TRUE(a && b) << name;
    EXPECT_EQ(num(*a, "reconstruction", "mouth_psnr_db"), num(*b, "reconstruction", "mouth_psnr_db")) << name;
    EXPECT_EQ(num(*a, "planned", "face_psnr_db"), num(*b, "planned", "face_psnr_db")) << name;
  }
  // 50 degrees past the plane: scored both ways, and the two differ.
  const json* a = view("yaw-50");
  const json* b = view("yaw-50", mirror_report());
  ASSERT_TRUE(a && b);
  for (const char* variant : {"reconstruction", "planned"}) {
    EXPECT_TRUE(std::isfinite(num(*a, variant, "mouth_psnr_db"))) << variant;
    EXPECT_TRUE(std::isfinite(num(*b, variant, "mouth_psnr_db"))) << variant;
    EXPECT_NE(num(*a, variant, "face_psnr_db"), num(*b, variant, "face_psnr_db")) << variant;
  }
  // Mirrored, each mouth vertex stands for its mirror partner's landmark (facet-eval pairs them);
  // paired by id instead, the error would be the mouth's width.
  EXPECT_LT(num(*b, "reconstruction", "landmark_error_px"), 2.0);
  std::printf("yaw-50 reconstruction mouth / face PSNR dB: as captured %.2f / %.2f, mirrored %.2f / %.2f\n",
              num(*a, "reconstruction", "mouth_psnr_db"), num(*a, "reconstruction", "face_psnr_db"),
              num(*b, "reconstruction", "mouth_psnr_db"), num(*b, "reconstruction", "face_psnr_db"));
}

// The exported subject carries a dominance model and facet-eval plans with it as the SDK does; the
// same subject planned with its class Gaussians (--planner gaussian) reconstructs alike and plans
// worse, in parameter RMSE and in mouth PSNR at both capture views.
TEST(QualityChain, TheDominanceModelPlansBetterThanTheGaussians) {
  ASSERT_TRUE(report().is_object());
  ASSERT_TRUE(gaussian_report().is_object()) << "no report_gaussian.json beside $FACET_QUALITY_REPORT";
  EXPECT_EQ(report().value("planner", ""), "dominance");
  EXPECT_EQ(gaussian_report().value("planner", ""), "gaussian");
  for (const char* name : {"view1", "view2"}) {
    const json* d = view(name);
    const json* g = view(name, gaussian_report());
    ASSERT_TRUE(d && g) << name;
    EXPECT_EQ(num(*d, "reconstruction", "mouth_psnr_db"), num(*g, "reconstruction", "mouth_psnr_db")) << name;
    EXPECT_GT(num(*d, "planned", "mouth_psnr_db"), num(*g, "planned", "mouth_psnr_db")) << name;
    std::printf("%s planned mouth PSNR dB: dominance %.2f, Gaussians %.2f\n", name, num(*d, "planned", "mouth_psnr_db"),
                num(*g, "planned", "mouth_psnr_db"));
  }
  const double rd = report()["trajectory"]["planned"]["rmse"].get<double>();
  const double rg = gaussian_report()["trajectory"]["planned"]["rmse"].get<double>();
  EXPECT_LT(rd, rg);
  std::printf("planned parameter RMSE: dominance %.4f, Gaussians %.4f\n", rd, rg);
}

// The size of the PNG figure `name` that the chain's facet-eval wrote beside its report (in
// figures/), read from its header; false when it is missing or no PNG.
bool figure_size(const std::string& name, uint32_t* width, uint32_t* height) {
  const char* path = std::getenv("FACET_QUALITY_REPORT");
  if (!path) return false;
  std::string dir = path;
  dir = dir.substr(0, dir.rfind('/'));
  std::ifstream f(dir + "/figures/" + name, std::ios::binary);
  unsigned char h[24] = {};
  f.read(reinterpret_cast<char*>(h), sizeof h);
  if (!f.good() || h[1] != 'P' || h[2] != 'N' || h[3] != 'G') return false;
  *width = (uint32_t{h[16]} << 24) | (uint32_t{h[17]} << 16) | (uint32_t{h[18]} << 8) | h[19];
  *height = (uint32_t{h[20]} << 24) | (uint32_t{h[21]} << 16) | (uint32_t{h[22]} << 8) | h[23];
  return true;
}

// --figures also draws the first held-out utterance's trajectories: a PNG of the figure's size
// (960 wide, three panels of the shape modes, with the legend and the phoneme rows).
TEST(QualityChain, TheTrajectoryFigureIsDrawn) {
  ASSERT_TRUE(report().is_object());
  const std::string name = report().value("trajectory_figure", "");
  ASSERT_EQ(name, "quality-trajectory.png");
  uint32_t w = 0, h = 0;
  ASSERT_TRUE(figure_size(name, &w, &h)) << name;
  EXPECT_EQ(w, 960u);
  EXPECT_EQ(h, 28u + 3u * 170u + 40u);
}

// One row of close-ups (truth, reconstruction, difference; 256 x 128 each) for every view and
// yaw, of the strips' first frame.
TEST(QualityChain, TheCloseupsAreDrawn) {
  ASSERT_TRUE(report().is_object());
  const std::string name = report().value("closeup_figure", "");
  ASSERT_EQ(name, "quality-closeups.png");
  ASSERT_TRUE(report().contains("views"));
  const uint32_t rows = static_cast<uint32_t>(report()["views"].size());
  EXPECT_GE(rows, 5u);
  uint32_t w = 0, h = 0;
  ASSERT_TRUE(figure_size(name, &w, &h)) << name;
  EXPECT_EQ(w, 96u + 3u * (256u + 2u));
  EXPECT_EQ(h, 18u + rows * (128u + 2u));
  EXPECT_GT(report().value("closeup_frame", 0u), 0u);
}

TEST(QualityChain, TruthAndFitAreSound) {
  ASSERT_TRUE(report().contains("fit"));
  const json& fit = report()["fit"];
  // The projected true landmarks agree with the .pts (noise sigma 0.7 px): the truth is read right.
  EXPECT_LT(fit.value("truth_check_px", 99.0), 1.5);
  EXPECT_LT(fit.value("landmark_rms_median_px", 99.0), 5.0);
  for (const char* name : {"view1", "view2"}) {
    const json* v = view(name);
    ASSERT_NE(v, nullptr);
    // The fitted shape's mouth lies within 2 px of the true landmarks, planned ones further away.
    EXPECT_LT(num(*v, "reconstruction", "landmark_error_px"), 2.0) << name;
    EXPECT_LT(num(*v, "reconstruction", "landmark_error_px"), num(*v, "planned", "landmark_error_px")) << name;
    // Stages: the true texture through the fitted mesh bounds the fitted blend, which the fitted
    // parameters beat planned ones.
    EXPECT_GT(num(*v, "true_texture_reference", "mouth_psnr_db"), num(*v, "fitted_blend_reference", "mouth_psnr_db")) << name;
    EXPECT_GT(num(*v, "reconstruction", "mouth_psnr_db"), num(*v, "planned", "mouth_psnr_db")) << name;
  }
}

TEST(QualityChain, TheInsideOfTheMouthIsScoredApart) {
  for (const char* name : {"view1", "view2", "yaw30"}) {
    const json* v = view(name);
    ASSERT_NE(v, nullptr) << name;
    // The small corpus speaks with the mouth open part of the time: the cavity is a part of the
    // mouth region, and the hardest part (teeth and tongue behind the lips).
    const double px = v->contains("cavity_pixel_share") && (*v)["cavity_pixel_share"].is_number()
                          ? (*v)["cavity_pixel_share"].get<double>() : NAN;
    EXPECT_GT(px, 0.01) << name;
    EXPECT_LT(px, 0.5) << name;
    // A larger share of the error than of the pixels: the cavity's mean squared error is above the
    // region's (its pooled PSNR below the region's pooled PSNR).
    const double share = num(*v, "reconstruction", "cavity_error_share");
    EXPECT_GT(share, px) << name;
    EXPECT_TRUE(std::isfinite(num(*v, "reconstruction", "cavity_psnr_db"))) << name;
    std::printf("%-6s cavity: %.3f of the pixels, %.3f of the error, %.2f dB (reconstruction)\n", name, px, share,
                num(*v, "reconstruction", "cavity_psnr_db"));
  }
}

// The mouth pixels that no layout triangle covers are scored for the variants drawn with the
// fitted geometry and left unscored (null) for the trajectories'.
TEST(QualityChain, PixelsOutsideTheMeshAreScoredApart) {
  for (const char* name : {"view1", "view2", "yaw30"}) {
    const json* v = view(name);
    ASSERT_NE(v, nullptr) << name;
    const double coverage = v->contains("stages") && (*v)["stages"].contains("mouth_layout_coverage") &&
                                    (*v)["stages"]["mouth_layout_coverage"].is_number()
                                ? (*v)["stages"]["mouth_layout_coverage"].get<double>() : NAN;
    ASSERT_TRUE(coverage > 0 && coverage <= 1) << name << " " << coverage;
    for (const char* variant : {"reconstruction", "true_texture_reference", "fitted_blend_reference"}) {
      const double share = num(*v, variant, "outside_mesh_error_share");
      EXPECT_GE(share, 0.0) << name << " " << variant;
      EXPECT_LE(share, 1.0) << name << " " << variant;
      // Uncovered pixels with an error have a finite PSNR.
      if (share > 0) {
        EXPECT_TRUE(std::isfinite(num(*v, variant, "outside_mesh_psnr_db"))) << name << " " << variant;
      }
    }
    EXPECT_TRUE(std::isnan(num(*v, "planned", "outside_mesh_error_share"))) << name;
    // The stage references are painted over the reconstruction, so outside the mesh they are the
    // reconstruction's pixels.
    const double p_true = num(*v, "true_texture_reference", "outside_mesh_psnr_db");
    if (std::isfinite(p_true)) {
      EXPECT_NEAR(p_true, num(*v, "reconstruction", "outside_mesh_psnr_db"), 1e-9) << name;
    }
    std::printf("%-6s outside the mesh: %.3f of the pixels, %.3f of the true texture's error, %.3f of the reconstruction's\n",
                name, 1 - coverage, num(*v, "true_texture_reference", "outside_mesh_error_share"),
                num(*v, "reconstruction", "outside_mesh_error_share"));
  }
  // The half-profile view: the lips' and chin's profile lies partly beyond the mesh.
  const json* v2 = view("view2");
  ASSERT_NE(v2, nullptr);
  EXPECT_GT(num(*v2, "true_texture_reference", "outside_mesh_error_share"), 0.0);
}

TEST(QualityTargets, EachTargetOfIssue7) {
  ASSERT_TRUE(report().contains("targets"));
  ASSERT_GE(report()["targets"].size(), 13u);
  for (const json& t : report()["targets"]) {
    const double value = t["value"].is_number() ? t["value"].get<double>() : NAN;
    std::printf("[%s] %s: %.4f\n", t.value("met", false) ? "met" : "MISSED", t.value("target", "?").c_str(), value);
    EXPECT_TRUE(t.value("met", false)) << t.value("target", "?") << ": " << value;
  }
}

}  // namespace
