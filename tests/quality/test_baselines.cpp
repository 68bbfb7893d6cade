// Unit tests of facet-eval's trajectories: planned sampling, step and linear baselines, RMSE, and
// the pose folding of the evaluation cameras (label: unit).
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "facet/avatar.hpp"
#include "facet/eval/evaluation.h"
#include "facet/eval/subject_fit.h"
#include "facet/eval/trajectory_baselines.h"
#include "facet/format/synthetic_asset.h"

namespace {

using namespace facet::eval;

struct Fixture {
  facet::format::Asset asset;
  facet::Avatar avatar;
  Fixture() {
    facet::format::SyntheticAssetOptions o;
    o.prototype_count = 4;
    o.mode_count = 3;
    asset = facet::format::make_synthetic_asset(o);
    const facet::Error e = facet::Avatar::create(asset, &avatar);
    EXPECT_TRUE(e.ok()) << e.message;
  }
};

// 25 fps: "a" 0.2-0.6 s (frames 5..14), "m" 0.6-0.8 (15..19), gap 0.8-1.0 (silence), "i:" 1.0-1.4.
std::vector<facet::TimedPhoneme> phones() {
  return {{"sil", 0.0, 0.2}, {"a", 0.2, 0.6}, {"m", 0.6, 0.8}, {"i:", 1.0, 1.4}, {"sil", 1.4, 1.6}};
}

void expect_row(const ParameterTrack& t, uint32_t i, facet::Span<const float> want, double tol) {
  ASSERT_LT(i, t.frames);
  for (uint32_t d = 0; d < t.dims; ++d) EXPECT_NEAR(t.row(i)[d], want[d], tol) << "frame " << i << " dim " << d;
}

TEST(Baselines, StepHoldsEachClassMean) {
  Fixture fx;
  const facet::Avatar& av = fx.avatar;
  ParameterTrack step;
  step_baseline(av, phones(), 40, &step);
  ASSERT_EQ(step.frames, 40u);
  ASSERT_EQ(step.dims, av.parameter_count());
  const uint32_t aa = static_cast<uint32_t>(av.phoneme_class("a")), m = static_cast<uint32_t>(av.phoneme_class("m"));
  expect_row(step, 5, av.class_mean(aa), 0);
  expect_row(step, 14, av.class_mean(aa), 0);
  expect_row(step, 15, av.class_mean(m), 0);
  expect_row(step, 22, av.class_mean(av.silence_class()), 0);   // the gap is silence
  expect_row(step, 39, av.class_mean(av.silence_class()), 0);   // past the end
  const std::vector<uint32_t> cls = frame_classes(av, phones(), 40);
  EXPECT_EQ(cls[10], aa);
  EXPECT_EQ(cls[27], static_cast<uint32_t>(av.phoneme_class("i:")));
}

TEST(Baselines, LinearPassesThroughTheCentres) {
  Fixture fx;
  const facet::Avatar& av = fx.avatar;
  ParameterTrack lin;
  linear_baseline(av, phones(), 40, &lin);
  const uint32_t aa = static_cast<uint32_t>(av.phoneme_class("a")), m = static_cast<uint32_t>(av.phoneme_class("m"));
  // Centres: sil 0.1 (frame 2.5), a 0.4 (frame 10), m 0.7 (frame 17.5), gap 0.9, i: 1.2, sil 1.5.
  expect_row(lin, 0, av.class_mean(av.silence_class()), 1e-6);   // held before the first centre
  expect_row(lin, 10, av.class_mean(aa), 1e-6);
  // Frame 14 (0.56 s) lies 0.16 / 0.30 of the way from a's centre to m's.
  const double w = (0.56 - 0.4) / 0.3;
  for (uint32_t d = 0; d < lin.dims; ++d)
    EXPECT_NEAR(lin.row(14)[d], (1 - w) * av.class_mean(aa)[d] + w * av.class_mean(m)[d], 1e-5);
  expect_row(lin, 39, av.class_mean(av.silence_class()), 1e-6);  // held after the last centre
  // A step and a linear track differ between centres.
  ParameterTrack step;
  step_baseline(av, phones(), 40, &step);
  EXPECT_GT(track_error(lin, step, av.shape_mode_count(), {}).rmse, 0.01);
}

TEST(Baselines, PlannedTrackIsSmoothAndNormalized) {
  Fixture fx;
  const facet::Avatar& av = fx.avatar;
  ParameterTrack planned;
  std::string err;
  ASSERT_TRUE(plan_track(av, phones(), 40, &planned, &err)) << err;
  ASSERT_EQ(planned.frames, 40u);
  const uint32_t K = av.shape_mode_count();
  for (uint32_t i = 0; i < planned.frames; ++i) {
    double sum = 0;
    for (uint32_t d = K; d < planned.dims; ++d) {
      EXPECT_GE(planned.row(i)[d], 0.0f);
      sum += planned.row(i)[d];
    }
    EXPECT_NEAR(sum, 1.0, 1e-5);
  }
  // Smoothness: the planned track's largest frame-to-frame jump is below the step baseline's.
  ParameterTrack step;
  step_baseline(av, phones(), 40, &step);
  auto max_jump = [&](const ParameterTrack& t) {
    double m = 0;
    for (uint32_t i = 1; i < t.frames; ++i)
      for (uint32_t d = 0; d < K; ++d) m = std::max(m, std::abs(double(t.row(i)[d]) - t.row(i - 1)[d]));
    return m;
  };
  EXPECT_LT(max_jump(planned), max_jump(step));
  EXPECT_FALSE(plan_track(av, {}, 10, &planned, &err));
  EXPECT_FALSE(err.empty());
}

TEST(Baselines, TrackErrorAndScale) {
  ParameterTrack a, b;
  a.resize(4, 3);
  b.resize(5, 3);   // the longer one is cut to the shorter
  for (uint32_t i = 0; i < 4; ++i) {
    a.row(i)[0] = 1.0f;   // shape: error 1 everywhere
    a.row(i)[1] = 0.5f;   // texture: error 0.5 and 0
  }
  const TrackError e = track_error(a, b, 1, {});
  EXPECT_EQ(e.frames, 4u);
  EXPECT_NEAR(e.shape_rmse, 1.0, 1e-9);
  EXPECT_NEAR(e.texture_rmse, std::sqrt(0.25 / 2), 1e-9);
  EXPECT_NEAR(e.rmse, std::sqrt(1.25 / 3), 1e-9);
  EXPECT_NEAR(track_error(a, b, 1, {2.0, 1.0, 1.0}).rmse, std::sqrt((0.25 + 0.25) / 3), 1e-9);
  EXPECT_DOUBLE_EQ(track_error(a, a, 1, {}).rmse, 0.0);
  // Scale: dimension 0 alternates 0 / 2 -> standard deviation 1; constant dimensions get the floor.
  ParameterTrack c;
  c.resize(4, 2);
  for (uint32_t i = 0; i < 4; ++i) c.row(i)[0] = (i % 2) ? 2.0f : 0.0f;
  const std::vector<double> s = dimension_scale({&c}, 1e-3);
  EXPECT_NEAR(s[0], 1.0, 1e-9);
  EXPECT_NEAR(s[1], 1e-3, 1e-12);
}

TEST(EvalCameras, PoseFoldsIntoTheCamera) {
  facet::Camera cam;
  cam.width_px = 640;
  cam.height_px = 480;
  cam.fx_px = cam.fy_px = 800;
  cam.cx_px = 320;
  cam.cy_px = 240;
  cam.t = {0.01, -0.02, 0.6};
  const std::array<double, 6> pose{0.02, -0.05, 0.01, 0.003, -0.002, 0.004};
  const facet::Camera folded = posed_camera(cam, pose);
  cv::Matx33d Rp;
  cv::Rodrigues(cv::Vec3d(pose[0], pose[1], pose[2]), Rp);
  const cv::Vec3d X(0.03, -0.05, 0.08);
  const cv::Vec3d moved = Rp * X + cv::Vec3d(pose[3], pose[4], pose[5]);
  const cv::Vec3d want = cv::Matx33d(cam.R.data()) * moved + cv::Vec3d(cam.t.data());
  const cv::Vec3d got = cv::Matx33d(folded.R.data()) * X + cv::Vec3d(folded.t.data());
  EXPECT_LT(cv::norm(want - got), 1e-12);
  const facet::Camera same = posed_camera(cam, {});
  for (size_t i = 0; i < 9; ++i) EXPECT_DOUBLE_EQ(same.R[i], cam.R[i]);
}

TEST(SubjectFitter, RefusesAnAssetWithoutRigidLandmarks) {
  Fixture fx;   // the synthetic test asset names only 3 rigid landmarks
  SubjectFitter fitter;
  std::string err;
  EXPECT_FALSE(SubjectFitter::create(fx.asset, fx.avatar, &fitter, &err));
  EXPECT_NE(err.find("rigid"), std::string::npos) << err;
}

TEST(Evaluation, ClearErrorsOnBadInput) {
  EvalOptions o;
  o.subject_path = "does-not-exist.glb";
  o.corpus_dir = "no-corpus";
  o.held_out = 1;
  EvalReport rep;
  std::string err;
  EXPECT_FALSE(run_evaluation(o, &rep, &err));
  EXPECT_NE(err.find("does-not-exist.glb"), std::string::npos) << err;
  o.held_out = 0;
  EXPECT_FALSE(run_evaluation(o, &rep, &err));
  EXPECT_NE(err.find("--held-out"), std::string::npos) << err;
}

// Scores of view 1, view 2 and 30 degrees that meet every target of issue 7 (checks not run).
EvalReport report_meeting_the_targets() {
  EvalReport rep;
  TargetScores v1, v2, y30;
  v1.name = "view1";
  v2.name = "view2";
  y30.name = "yaw30";
  auto set = [](TargetScores* t, double recon_db, double ssim, double planned_db, double step_db, double lin_db) {
    t->variants[0].mouth_psnr_db = recon_db;
    t->variants[0].mouth_ssim = ssim;
    t->variants[1].mouth_psnr_db = planned_db;
    t->variants[2].mouth_psnr_db = step_db;
    t->variants[3].mouth_psnr_db = lin_db;
  };
  set(&v1, 33, 0.95, 28, 26, 27);
  set(&v2, 32.5, 0.94, 27.5, 26, 27);
  set(&y30, 29, 0.9, 25, 24, 24);
  rep.targets = {v1, v2, y30};
  rep.trajectory[1].rmse = 0.5;
  rep.trajectory[2].rmse = 0.7;
  rep.trajectory[3].rmse = 0.6;
  return rep;
}

TEST(Evaluation, TargetsFollowTheIssue) {
  EvalReport rep = report_meeting_the_targets();
  check_targets(&rep);
  EXPECT_EQ(rep.checks.size(), 13u);
  EXPECT_TRUE(rep.all_met());
  rep.targets[1].variants[0].mouth_psnr_db = 31.9;   // reconstruction view 2 below 32 dB
  check_targets(&rep);
  EXPECT_FALSE(rep.all_met());
  rep.targets[1].variants[0].mouth_psnr_db = 33;
  rep.trajectory[1].rmse = 0.65;                     // worse than the linear baseline
  check_targets(&rep);
  EXPECT_FALSE(rep.all_met());
}

TEST(Evaluation, TheMarkdownPointsToTheLimitsOnlyWhenATargetIsMissed) {
  EvalReport rep = report_meeting_the_targets();
  check_targets(&rep);
  ASSERT_TRUE(rep.all_met());
  EXPECT_EQ(report_markdown(rep, "images", "facet-eval").find("quality-limits.md"), std::string::npos);
  rep.targets[2].variants[0].mouth_psnr_db = 25.5;   // reconstruction at 30 degrees below 28 dB
  check_targets(&rep);
  ASSERT_FALSE(rep.all_met());
  EXPECT_NE(report_markdown(rep, "images", "facet-eval").find("docs/quality-limits.md"), std::string::npos);
}

}  // namespace

namespace {

TEST(Baselines, ModelScaleIsTheClassMixtureSpread) {
  Fixture fx;
  const facet::Avatar& av = fx.avatar;
  const std::vector<double> s = model_scale(av);
  ASSERT_EQ(s.size(), av.parameter_count());
  for (uint32_t d = 0; d < av.parameter_count(); ++d) {
    // At least the smallest class standard deviation of that dimension.
    double min_sd = 1e300;
    for (uint32_t c = 0; c < av.phoneme_class_count(); ++c) min_sd = std::min(min_sd, std::sqrt(double(av.class_variance(c)[d])));
    EXPECT_GE(s[d], min_sd * 0.999) << d;
  }
}

}  // namespace
