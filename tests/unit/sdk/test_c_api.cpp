// The C API: load, query, plan, sample, evaluate and synthesize through opaque handles, and the
// same pixels as the C++ API.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "facet/facet.h"
#include "facet/format/gltf_io.h"
#include "sdk_test_support.h"

namespace {

using facet_test::small_asset;
using facet_test::small_avatar;

std::vector<uint8_t> small_glb() {
  std::vector<uint8_t> glb;
  EXPECT_TRUE(facet::format::write_glb(small_asset(), &glb).ok());
  return glb;
}

TEST(CApi, RoundTripMatchesTheCppApi) {
  const std::vector<uint8_t> glb = small_glb();
  FacetAvatar* avatar = nullptr;
  ASSERT_EQ(facet_avatar_load_bytes(glb.data(), glb.size(), &avatar), FACET_OK) << facet_last_error_message();
  const facet::Avatar& cpp = small_avatar();
  EXPECT_EQ(facet_avatar_shape_mode_count(avatar), cpp.shape_mode_count());
  EXPECT_EQ(facet_avatar_prototype_count(avatar), cpp.prototype_count());
  EXPECT_EQ(facet_avatar_parameter_count(avatar), cpp.parameter_count());
  EXPECT_EQ(facet_avatar_vertex_count(avatar), cpp.vertex_count());
  EXPECT_EQ(facet_avatar_triangle_count(avatar), cpp.triangle_count());
  EXPECT_EQ(facet_avatar_workspace_bytes(avatar), cpp.workspace_bytes());
  EXPECT_FLOAT_EQ(facet_avatar_frame_rate_hz(avatar), 25.0f);

  const FacetPhoneme ph[] = {{"sil", 0.0, 0.3}, {"m", 0.3, 0.5}, {"a", 0.5, 0.9}, {"sil", 0.9, 1.2}};
  FacetTrajectory* traj = nullptr;
  ASSERT_EQ(facet_plan_phonemes(avatar, ph, 4, &traj), FACET_OK) << facet_last_error_message();
  EXPECT_EQ(facet_trajectory_frame_count(traj), 31u);
  EXPECT_EQ(facet_trajectory_warning_count(traj), 0u);
  const uint32_t n = facet_avatar_parameter_count(avatar), k = facet_avatar_shape_mode_count(avatar);
  std::vector<float> params(n);
  ASSERT_EQ(facet_trajectory_sample(traj, 0.7, params.data(), n), FACET_OK);
  // Same trajectory through the C++ API.
  facet::Trajectory cpp_traj;
  ASSERT_TRUE(facet::plan_trajectory(cpp, {{"sil", 0.0, 0.3}, {"m", 0.3, 0.5}, {"a", 0.5, 0.9}, {"sil", 0.9, 1.2}},
                                     {}, &cpp_traj).ok());
  std::vector<float> cpp_params(n);
  ASSERT_EQ(cpp_traj.sample(0.7, cpp_params), facet::Status::kOk);
  EXPECT_EQ(params, cpp_params);

  FacetWorkspace* ws = nullptr;
  ASSERT_EQ(facet_workspace_create(avatar, &ws), FACET_OK);
  FacetCamera cam;
  ASSERT_EQ(facet_avatar_capture_camera(avatar, 0, &cam), FACET_OK);
  const FacetPose pose = {-0.15f, 0.05f, 0.01f};

  std::vector<float> screen(2 * facet_avatar_vertex_count(avatar));
  std::vector<uint8_t> visible(facet_avatar_triangle_count(avatar));
  FacetEvaluateOutput out;
  std::memset(&out, 0, sizeof out);
  out.screen_vertices = screen.data();
  out.screen_vertices_count = screen.size();
  out.triangle_visible = visible.data();
  out.triangle_visible_count = visible.size();
  ASSERT_EQ(facet_evaluate(avatar, ws, params.data(), k, params.data() + k, n - k, &pose, &cam, &out), FACET_OK)
      << facet_last_error_message();
  EXPECT_NEAR(out.rho[0] + out.rho[1], 1.0f, 1e-6);
  EXPECT_GT(out.rho[1], 0.0f);

  const size_t size = size_t{cam.width_px} * cam.height_px * 4;
  std::vector<uint8_t> c_px(size), cpp_px(size);
  ASSERT_EQ(facet_synthesize(avatar, ws, params.data(), k, params.data() + k, n - k, &pose, &cam, c_px.data(), size, 4, 0),
            FACET_OK)
      << facet_last_error_message();
  facet::Workspace cpp_ws(cpp);
  facet::SynthesizeJob job;
  job.avatar = &cpp;
  job.shape = facet::Span<const float>(cpp_params.data(), k);
  job.texture = facet::Span<const float>(cpp_params.data() + k, n - k);
  job.pose = {pose.yaw_rad, pose.pitch_rad, pose.roll_rad};
  job.camera = cpp.capture_camera(0);
  job.workspace = cpp_ws.bytes();
  job.pixels = cpp_px;
  job.channels = 4;
  ASSERT_EQ(job.Run(), facet::Status::kOk);
  EXPECT_EQ(c_px, cpp_px);

  facet_trajectory_release(traj);
  facet_workspace_release(ws);
  facet_avatar_release(avatar);
}

TEST(CApi, ErrorsHaveStatusesAndMessages) {
  FacetAvatar* avatar = nullptr;
  EXPECT_EQ(facet_avatar_load_file("/nonexistent/file.glb", &avatar), FACET_IO_ERROR);
  EXPECT_EQ(avatar, nullptr);
  EXPECT_NE(std::string(facet_last_error_message()).find("nonexistent"), std::string::npos);
  EXPECT_EQ(facet_avatar_load_file("/", &avatar), FACET_IO_ERROR);   // a directory: refused, no throw
  EXPECT_EQ(avatar, nullptr);
  EXPECT_NE(std::string(facet_last_error_message()).find("not a regular file"), std::string::npos);
  const char junk[] = "not a glb at all, just text";
  EXPECT_EQ(facet_avatar_load_bytes(junk, sizeof junk, &avatar), FACET_PARSE_ERROR);
  EXPECT_STREQ(facet_status_name(FACET_BUFFER_SIZE), "BUFFER_SIZE");
  EXPECT_EQ(facet_avatar_prototype_count(nullptr), 0u);

  const std::vector<uint8_t> glb = small_glb();
  ASSERT_EQ(facet_avatar_load_bytes(glb.data(), glb.size(), &avatar), FACET_OK);
  const FacetPhoneme unknown[] = {{"sil", 0.0, 0.2}, {"xyz", 0.2, 0.4}};
  FacetTrajectory* traj = nullptr;
  EXPECT_EQ(facet_plan_phonemes_strict(avatar, unknown, 2, &traj), FACET_UNKNOWN_PHONEME);
  EXPECT_NE(std::string(facet_last_error_message()).find("xyz"), std::string::npos);
  ASSERT_EQ(facet_plan_phonemes(avatar, unknown, 2, &traj), FACET_OK);
  ASSERT_EQ(facet_trajectory_warning_count(traj), 1u);
  EXPECT_NE(std::string(facet_trajectory_warning(traj, 0)).find("xyz"), std::string::npos);
  EXPECT_STREQ(facet_trajectory_warning(traj, 5), "");
  std::vector<float> p(facet_avatar_parameter_count(avatar));
  EXPECT_EQ(facet_trajectory_sample(traj, 0.1, p.data(), p.size() - 1), FACET_BUFFER_SIZE);
  // A null buffer is a null pointer (kInvalidArgument), not a wrong count.
  EXPECT_EQ(facet_trajectory_sample(traj, 0.1, nullptr, p.size()), FACET_INVALID_ARGUMENT);
  EXPECT_NE(std::string(facet_last_error_message()).find("parameters is null"), std::string::npos);

  FacetWorkspace* ws = nullptr;
  ASSERT_EQ(facet_workspace_create(avatar, &ws), FACET_OK);
  FacetCamera cam;
  EXPECT_EQ(facet_avatar_capture_camera(avatar, 2, &cam), FACET_OUT_OF_RANGE);
  ASSERT_EQ(facet_avatar_capture_camera(avatar, 0, &cam), FACET_OK);
  const FacetPose pose = {0, 0, 0};
  const uint32_t n = facet_avatar_parameter_count(avatar), k = facet_avatar_shape_mode_count(avatar);
  ASSERT_EQ(facet_trajectory_sample(traj, 0.1, p.data(), n), FACET_OK);
  std::vector<uint8_t> px(size_t{cam.width_px} * cam.height_px * 3);
  EXPECT_EQ(facet_synthesize(avatar, ws, p.data(), k, p.data() + k, n - k, &pose, &cam, px.data(), px.size() - 3, 3, 0),
            FACET_BUFFER_SIZE);
  EXPECT_STRNE(facet_last_error_message(), "");
  EXPECT_EQ(facet_synthesize(avatar, ws, p.data(), k, p.data() + k, n - k, &pose, &cam, nullptr, px.size(), 3, 0),
            FACET_INVALID_ARGUMENT);
  EXPECT_NE(std::string(facet_last_error_message()).find("pixels is null"), std::string::npos);
  EXPECT_EQ(facet_synthesize(avatar, ws, p.data(), k, nullptr, n - k, &pose, &cam, px.data(), px.size(), 3, 0),
            FACET_INVALID_ARGUMENT);
  EXPECT_NE(std::string(facet_last_error_message()).find("texture is null"), std::string::npos);
  p[0] = NAN;
  EXPECT_EQ(facet_synthesize(avatar, ws, p.data(), k, p.data() + k, n - k, &pose, &cam, px.data(), px.size(), 3, 0),
            FACET_NON_FINITE);
  FacetEvaluateOutput out;
  std::memset(&out, 0, sizeof out);
  std::vector<float> wrong(3);
  out.model_vertices = wrong.data();
  out.model_vertices_count = wrong.size();
  p[0] = 0.0f;
  EXPECT_EQ(facet_evaluate(avatar, ws, p.data(), k, p.data() + k, n - k, &pose, &cam, &out), FACET_BUFFER_SIZE);
  EXPECT_EQ(facet_evaluate(avatar, ws, nullptr, k, p.data() + k, n - k, &pose, &cam, &out), FACET_INVALID_ARGUMENT);
  EXPECT_NE(std::string(facet_last_error_message()).find("shape is null"), std::string::npos);
  facet_trajectory_release(traj);
  facet_workspace_release(ws);
  facet_avatar_release(avatar);
}

// facet_background_view: the capture view nearer the camera, whatever the head pose.
TEST(CApi, BackgroundViewFollowsTheCamera) {
  const std::vector<uint8_t> glb = small_glb();
  FacetAvatar* avatar = nullptr;
  ASSERT_EQ(facet_avatar_load_bytes(glb.data(), glb.size(), &avatar), FACET_OK) << facet_last_error_message();
  for (uint32_t v = 0; v < 2; ++v) {
    FacetCamera cam;
    ASSERT_EQ(facet_avatar_capture_camera(avatar, v, &cam), FACET_OK);
    uint32_t view = 7;
    ASSERT_EQ(facet_background_view(avatar, &cam, &view), FACET_OK);
    EXPECT_EQ(view, v);
    const facet::ViewBlend b = facet::compute_view_blend(small_avatar(), small_avatar().capture_camera(v), {});
    EXPECT_EQ(view, b.background_view);
    cam.t[1] = NAN;
    EXPECT_EQ(facet_background_view(avatar, &cam, &view), FACET_NON_FINITE);
    EXPECT_STRNE(facet_last_error_message(), "");
    EXPECT_EQ(facet_background_view(avatar, nullptr, &view), FACET_INVALID_ARGUMENT);
    EXPECT_EQ(facet_background_view(avatar, &cam, nullptr), FACET_INVALID_ARGUMENT);
  }
  facet_avatar_release(avatar);
}

TEST(CApi, PlansFromAnAlignmentFile) {
  const std::vector<uint8_t> glb = small_glb();
  const std::string glb_path = ::testing::TempDir() + "facet_c_api_test.glb";
  const std::string lab_path = ::testing::TempDir() + "facet_c_api_test.lab";
  FILE* f = std::fopen(glb_path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  std::fwrite(glb.data(), 1, glb.size(), f);
  std::fclose(f);
  f = std::fopen(lab_path.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs(facet::write_htk_lab({{"sil", 0.0, 0.2}, {"u:", 0.2, 0.6}, {"sil", 0.6, 0.8}}).c_str(), f);
  std::fclose(f);
  FacetAvatar* avatar = nullptr;
  ASSERT_EQ(facet_avatar_load_file(glb_path.c_str(), &avatar), FACET_OK) << facet_last_error_message();
  FacetTrajectory* traj = nullptr;
  ASSERT_EQ(facet_plan_alignment_file(avatar, lab_path.c_str(), &traj), FACET_OK) << facet_last_error_message();
  EXPECT_EQ(facet_trajectory_frame_count(traj), 21u);
  EXPECT_NEAR(facet_trajectory_duration_s(traj), 0.8, 1e-9);
  facet_trajectory_release(traj);
  facet_avatar_release(avatar);
  std::remove(glb_path.c_str());
  std::remove(lab_path.c_str());
}

// The planner choice reaches the C++ planner: AUTO and DOMINANCE give the C++ dominance plan on an
// asset with one, GAUSSIAN the Gaussians' plan; DOMINANCE without one and a bad enum are refused.
TEST(CApi, PlannerChoice) {
  facet::format::SyntheticAssetOptions o = facet_test::small_options();
  o.dominance_model = true;
  std::vector<uint8_t> glb;
  ASSERT_TRUE(facet::format::write_glb(facet::format::make_synthetic_asset(o), &glb).ok());
  FacetAvatar* with = nullptr;
  FacetAvatar* without = nullptr;
  ASSERT_EQ(facet_avatar_load_bytes(glb.data(), glb.size(), &with), FACET_OK) << facet_last_error_message();
  const std::vector<uint8_t> plain = small_glb();
  ASSERT_EQ(facet_avatar_load_bytes(plain.data(), plain.size(), &without), FACET_OK);
  EXPECT_EQ(facet_avatar_has_dominance_model(with), 1);
  EXPECT_EQ(facet_avatar_has_dominance_model(without), 0);
  EXPECT_EQ(facet_avatar_has_dominance_model(nullptr), 0);
  EXPECT_EQ(facet_avatar_has_shape_texture(with), 0);
  EXPECT_EQ(facet_avatar_has_shape_texture(nullptr), 0);
  {
    facet::format::SyntheticAssetOptions so = facet_test::small_options();
    so.shape_texture = true;
    std::vector<uint8_t> sg;
    ASSERT_TRUE(facet::format::write_glb(facet::format::make_synthetic_asset(so), &sg).ok());
    FacetAvatar* st = nullptr;
    ASSERT_EQ(facet_avatar_load_bytes(sg.data(), sg.size(), &st), FACET_OK) << facet_last_error_message();
    EXPECT_EQ(facet_avatar_has_shape_texture(st), 1);
    facet_avatar_release(st);
  }
  const FacetPhoneme phones[] = {{"sil", 0.0, 0.2}, {"a", 0.2, 0.32}, {"m", 0.32, 0.4}, {"i:", 0.4, 0.7}};
  facet::Avatar cpp;
  ASSERT_TRUE(facet::Avatar::create(facet::format::make_synthetic_asset(o), &cpp).ok());
  const std::vector<facet::TimedPhoneme> list = {{"sil", 0.0, 0.2}, {"a", 0.2, 0.32}, {"m", 0.32, 0.4}, {"i:", 0.4, 0.7}};
  const uint32_t D = cpp.parameter_count();
  std::vector<float> got(D), want(D);
  for (FacetPlanner planner : {FACET_PLANNER_AUTO, FACET_PLANNER_GAUSSIAN, FACET_PLANNER_DOMINANCE}) {
    FacetTrajectory* t = nullptr;
    ASSERT_EQ(facet_plan_phonemes_with_planner(with, phones, 4, planner, 0, &t), FACET_OK) << facet_last_error_message();
    facet::PlanOptions po;
    po.planner = static_cast<facet::Planner>(planner);
    facet::Trajectory ref;
    ASSERT_TRUE(facet::plan_trajectory(cpp, list, po, &ref).ok());
    for (double time : {0.1, 0.3, 0.36, 0.55}) {
      ASSERT_EQ(facet_trajectory_sample(t, time, got.data(), D), FACET_OK);
      ASSERT_EQ(ref.sample(time, want), facet::Status::kOk);
      for (uint32_t k = 0; k < D; ++k) EXPECT_EQ(got[k], want[k]) << planner << " " << time << " " << k;
    }
    facet_trajectory_release(t);
  }
  FacetTrajectory* t = nullptr;
  EXPECT_EQ(facet_plan_phonemes_with_planner(without, phones, 4, FACET_PLANNER_DOMINANCE, 0, &t), FACET_INVALID_ARGUMENT);
  EXPECT_EQ(t, nullptr);
  EXPECT_NE(std::string(facet_last_error_message()).find("no dominance model"), std::string::npos);
  EXPECT_EQ(facet_plan_phonemes_with_planner(with, phones, 4, static_cast<FacetPlanner>(9), 0, &t), FACET_INVALID_ARGUMENT);
  const FacetPhoneme odd[] = {{"sil", 0.0, 0.2}, {"zz", 0.2, 0.3}};
  EXPECT_EQ(facet_plan_phonemes_with_planner(with, odd, 2, FACET_PLANNER_AUTO, 1, &t), FACET_UNKNOWN_PHONEME);
  ASSERT_EQ(facet_plan_phonemes_with_planner(with, odd, 2, FACET_PLANNER_AUTO, 0, &t), FACET_OK);
  EXPECT_EQ(facet_trajectory_warning_count(t), 1u);
  facet_trajectory_release(t);
  facet_avatar_release(with);
  facet_avatar_release(without);
}

}  // namespace
