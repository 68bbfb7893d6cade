// Many threads on one Avatar, each with its own workspace, give the same frames as one thread.
// Built with -fsanitize=thread (the tsan preset) these tests are the SDK's data-race check: every
// thread evaluates, synthesizes and samples one shared trajectory on one shared avatar.
#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "sdk_test_support.h"

namespace {

using facet_test::small_avatar;

std::vector<uint8_t> render(const facet::Avatar& a, facet::Workspace& ws, int frame) {
  std::vector<float> p(a.parameter_count(), 0.0f);
  for (uint32_t k = 0; k < a.shape_mode_count(); ++k) p[k] = 0.3f * static_cast<float>((frame + k) % 5) - 0.6f;
  p[a.shape_mode_count() + static_cast<uint32_t>(frame) % a.prototype_count()] = 0.6f;
  p[a.shape_mode_count() + static_cast<uint32_t>(frame + 2) % a.prototype_count()] = 0.4f;
  const facet::Camera cam = a.capture_camera(0);
  std::vector<uint8_t> px(size_t{cam.width_px} * cam.height_px * 3);
  facet::SynthesizeJob job;
  job.avatar = &a;
  job.shape = facet::Span<const float>(p.data(), a.shape_mode_count());
  job.texture = facet::Span<const float>(p.data() + a.shape_mode_count(), a.prototype_count());
  job.pose = {-0.05f * static_cast<float>(frame), 0.02f * static_cast<float>(frame % 3), 0.0f};
  job.camera = cam;
  job.workspace = ws.bytes();
  job.pixels = px;
  if (job.Run() != facet::Status::kOk) px.clear();
  return px;
}

TEST(Threads, ManyThreadsOnOneAvatarGiveIdenticalFrames) {
  const facet::Avatar& a = small_avatar();
  constexpr int kFrames = 12, kThreads = 8;
  std::vector<std::vector<uint8_t>> expected(kFrames);
  {
    facet::Workspace ws(a);
    for (int f = 0; f < kFrames; ++f) expected[f] = render(a, ws, f);
  }
  std::vector<int> mismatches(kThreads, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      facet::Workspace ws(a);
      for (int rep = 0; rep < 3; ++rep)
        for (int i = 0; i < kFrames; ++i) {
          const int f = (i + t) % kFrames;  // threads work on different frames at the same time
          if (render(a, ws, f) != expected[f]) ++mismatches[t];
        }
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(mismatches[t], 0) << "thread " << t;
  for (const auto& e : expected) EXPECT_FALSE(e.empty());
}

// Geometry of frame f: every EvaluateJob output, concatenated as bytes.
std::vector<uint8_t> evaluate(const facet::Avatar& a, facet::Workspace& ws, int frame) {
  std::vector<float> p(a.parameter_count(), 0.0f);
  for (uint32_t k = 0; k < a.shape_mode_count(); ++k) p[k] = 0.25f * static_cast<float>((frame * 3 + k) % 7) - 0.75f;
  p[a.shape_mode_count() + static_cast<uint32_t>(frame) % a.prototype_count()] = 1.0f;
  const uint32_t L = a.vertex_count();
  std::vector<float> model(3 * L), cam(3 * L), screen(2 * L), morph(a.shape_mode_count()), tex(a.prototype_count());
  std::vector<float> rigid(2 * size_t{a.rigid_vertex_count()});
  std::vector<uint8_t> visible(a.triangle_count());
  facet::ViewBlend blend;
  facet::EvaluateJob job;
  job.avatar = &a;
  job.shape = facet::Span<const float>(p.data(), a.shape_mode_count());
  job.texture = facet::Span<const float>(p.data() + a.shape_mode_count(), a.prototype_count());
  job.pose = {0.04f * static_cast<float>(frame) - 0.3f, 0.01f * static_cast<float>(frame % 4), 0.0f};
  job.camera = a.capture_camera(static_cast<uint32_t>(frame) % 2);
  job.workspace = ws.bytes();
  job.model_vertices = model;
  job.camera_vertices = cam;
  job.screen_vertices = screen;
  job.morph_weights = morph;
  job.texture_weights = tex;
  job.triangle_visible = visible;
  job.rigid_screen_vertices = rigid;
  job.view_blend = &blend;
  std::vector<uint8_t> out;
  if (job.Run() != facet::Status::kOk) return out;
  auto append = [&out](const void* p, size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    out.insert(out.end(), b, b + n);
  };
  for (const auto* v : {&model, &cam, &screen, &morph, &tex, &rigid}) append(v->data(), v->size() * sizeof(float));
  append(visible.data(), visible.size());
  append(&blend, sizeof blend);
  return out;
}

TEST(Threads, ManyThreadsEvaluateSynthesizeAndSampleOneAvatar) {
  const facet::Avatar& a = small_avatar();
  facet::Trajectory traj;
  const std::vector<facet::TimedPhoneme> phones = {{"sil", 0.0, 0.2}, {"m", 0.2, 0.3}, {"aa", 0.3, 0.5},
                                                   {"iy", 0.5, 0.7}, {"sil", 0.7, 0.9}};
  ASSERT_TRUE(facet::plan_trajectory(a, phones, {}, &traj).ok());
  constexpr int kFrames = 10, kThreads = 8;
  std::vector<std::vector<uint8_t>> geometry(kFrames), image(kFrames);
  std::vector<std::vector<float>> samples(kFrames, std::vector<float>(a.parameter_count()));
  {
    facet::Workspace ws(a);
    for (int f = 0; f < kFrames; ++f) {
      geometry[f] = evaluate(a, ws, f);
      image[f] = render(a, ws, f);
      ASSERT_EQ(traj.sample(0.09 * f, samples[f]), facet::Status::kOk);
    }
  }
  std::vector<int> mismatches(kThreads, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      facet::Workspace ws(a);   // one workspace per thread, reused by both kinds of job
      std::vector<float> p(a.parameter_count());
      for (int rep = 0; rep < 2; ++rep)
        for (int i = 0; i < kFrames; ++i) {
          const int f = (i * 3 + t) % kFrames;
          if (evaluate(a, ws, f) != geometry[f]) ++mismatches[t];
          if (render(a, ws, f) != image[f]) ++mismatches[t];
          if (traj.sample(0.09 * f, p) != facet::Status::kOk || p != samples[f]) ++mismatches[t];
        }
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(mismatches[t], 0) << "thread " << t;
  for (int f = 0; f < kFrames; ++f) {
    EXPECT_FALSE(geometry[f].empty()) << "frame " << f;
    EXPECT_FALSE(image[f].empty()) << "frame " << f;
  }
}

}  // namespace
