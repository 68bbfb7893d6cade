// The per-frame contract: sampling a trajectory, evaluating and synthesizing never allocate.
#include <gtest/gtest.h>

#include <vector>

#include "alloc_counter.h"
#include "sdk_test_support.h"

namespace {

using facet_test::AllocationScope;
using facet_test::small_avatar;

std::vector<int>* volatile g_sink = nullptr;

TEST(NoAllocation, CounterWorks) {
  AllocationScope scope;
  g_sink = new std::vector<int>(10);  // two allocations: the vector and its elements
  EXPECT_EQ(scope.count(), 2u);
  delete g_sink;
}

TEST(NoAllocation, SampleEvaluateSynthesize) {
  const facet::Avatar& a = small_avatar();
  facet::Trajectory tr;
  ASSERT_TRUE(facet::plan_trajectory(a, {{"sil", 0.0, 0.2}, {"m", 0.2, 0.4}, {"a", 0.4, 0.9}, {"f", 0.9, 1.1}}, {}, &tr)
                  .ok());
  facet::Workspace ws(a);
  std::vector<float> p(a.parameter_count());
  std::vector<float> model(3 * a.vertex_count()), cam_v(3 * a.vertex_count()), screen(2 * a.vertex_count());
  std::vector<float> morph(a.shape_mode_count()), tex(a.prototype_count()), rigid(2 * a.rigid_vertex_count());
  std::vector<uint8_t> visible(a.triangle_count());
  const facet::Camera cam = a.capture_camera(0);
  std::vector<uint8_t> rgb(size_t{cam.width_px} * cam.height_px * 3), rgba(size_t{cam.width_px} * cam.height_px * 4);

  AllocationScope scope;
  for (int f = 0; f < 30; ++f) {
    ASSERT_EQ(tr.sample(f / 25.0, p), facet::Status::kOk);
    facet::EvaluateJob ev;
    ev.avatar = &a;
    ev.shape = facet::Span<const float>(p.data(), a.shape_mode_count());
    ev.texture = facet::Span<const float>(p.data() + a.shape_mode_count(), a.prototype_count());
    ev.pose = {-0.03f * f, 0.01f * f, 0.0f};
    ev.camera = cam;
    ev.workspace = ws.bytes();
    ev.model_vertices = model;
    ev.camera_vertices = cam_v;
    ev.screen_vertices = screen;
    ev.morph_weights = morph;
    ev.texture_weights = tex;
    ev.triangle_visible = visible;
    ev.rigid_screen_vertices = rigid;
    ASSERT_EQ(ev.Run(), facet::Status::kOk) << ev.error;
    facet::SynthesizeJob job;
    job.avatar = &a;
    job.shape = ev.shape;
    job.texture = ev.texture;
    job.pose = ev.pose;
    job.camera = cam;
    job.workspace = ws.bytes();
    job.pixels = (f % 2) ? facet::Span<uint8_t>(rgb) : facet::Span<uint8_t>(rgba);
    job.channels = (f % 2) ? 3 : 4;
    ASSERT_EQ(job.Run(), facet::Status::kOk) << job.error;
    // Failing calls do not allocate either.
    job.pixels = facet::Span<uint8_t>(rgb.data(), 3);
    ASSERT_EQ(job.Run(), facet::Status::kBufferSize);
  }
  EXPECT_EQ(scope.count(), 0u);
}

}  // namespace
