// Many threads on one Avatar, each with its own workspace, give the same frames as one thread.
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

}  // namespace
