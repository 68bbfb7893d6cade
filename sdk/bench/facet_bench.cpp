// facet-bench: speed of the Facet runtime on a synthetic 32-prototype subject with 256 x 192
// texture layouts and 512 x 512 frames (issue 5 targets), one thread; --facet_asset=<file.glb>
// runs the same on a real asset. After the Google Benchmark table it prints the medians again,
// wall clock and CPU time, with the targets and the ratios: literal eq. 15 / ours (>= 20x),
// ours / streaming read of the prototype bytes one frame touches (<= 4x), the full frame / a
// streaming read of every byte it reads plus a write of the frame, paper / ours.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "facet/facet.hpp"
#include "facet/format/gltf_io.h"
#include "facet/format/synthetic_asset.h"
#include "bench_asset.h"
#include "literal_eq15.h"

namespace {

// --facet_asset=<file.glb>: benchmark a real asset instead of the synthetic one (the frame is
// still 512 x 512: the frontal capture camera scaled to that size).
std::string g_asset_path;

struct Fixture {
  facet::format::Asset asset;
  std::vector<uint8_t> glb;
  facet::Avatar avatar;
  facet::Trajectory trajectory;
  std::vector<float> params;   // a mid-utterance frame: all 32 texture weights non-zero
  facet::Camera camera;        // the frontal capture camera, 512 x 512
  facet::Pose pose{-0.30f, 0.06f, 0.02f};  // novel pose between the two capture views
  std::vector<facet::TimedPhoneme> ten_seconds;
  // For the dominance planner: the asset itself if it has a dominance model, else the synthetic
  // asset with one.
  facet::Avatar dominance_own;
  const facet::Avatar* dominance = nullptr;

  Fixture() {
    if (!g_asset_path.empty()) {
      const facet::format::Error re = facet::format::read_file_bytes(g_asset_path, uint64_t{1} << 30, "1 GiB", &glb);
      if (!re.ok()) {
        std::fprintf(stderr, "facet-bench: --facet_asset=%s: %s\n", g_asset_path.c_str(), re.to_string().c_str());
        std::exit(1);
      }
      const facet::Error e = facet::Avatar::load_bytes(glb.data(), glb.size(), &avatar);
      if (!e.ok()) {
        std::fprintf(stderr, "%s: %s\n", g_asset_path.c_str(), e.message.c_str());
        std::exit(1);
      }
      // The asset's data model too: the rigid part's texture coordinates, for the full-frame floor.
      if (!facet::format::read_glb(glb.data(), glb.size(), &asset).ok()) {
        std::fprintf(stderr, "%s: cannot read the asset\n", g_asset_path.c_str());
        std::exit(1);
      }
    } else {
      asset = facet::format::make_synthetic_asset(facet_bench::benchmark_asset_options());
      facet::format::write_glb(asset, &glb);
      const facet::Error e = facet::Avatar::create(asset, &avatar);
      if (!e.ok()) std::fprintf(stderr, "avatar: %s\n", e.message.c_str());
    }
    const char* symbols[] = {"m", "a", "i:", "f", "u:", "b", "E", "sil", "O:", "p"};
    double t = 0;
    for (int i = 0; t < 10.0; ++i) {
      const double d = 0.06 + 0.03 * (i % 5);
      ten_seconds.push_back({symbols[i % 10], t, std::min(10.0, t + d)});
      t += d;
    }
    facet::plan_trajectory(avatar, ten_seconds, {}, &trajectory);
    if (avatar.has_dominance_model()) {
      dominance = &avatar;
    } else {
      facet::format::SyntheticAssetOptions o = facet_bench::benchmark_asset_options();
      o.dominance_model = true;
      if (facet::Avatar::create(facet::format::make_synthetic_asset(o), &dominance_own).ok()) dominance = &dominance_own;
    }
    params.resize(avatar.parameter_count());
    trajectory.sample(1.37, params);
    camera = avatar.capture_camera(0);
    if (camera.width_px != 512 || camera.height_px != 512) {   // a real asset: scale to 512 x 512
      const double sx = 512.0 / camera.width_px, sy = 512.0 / camera.height_px;
      camera.fx_px *= sx, camera.cx_px *= sx, camera.fy_px *= sy, camera.cy_px *= sy;
      camera.width_px = camera.height_px = 512;
    }
  }
  facet::Span<const float> shape() const { return {params.data(), avatar.shape_mode_count()}; }
  facet::Span<const float> texture() const { return {params.data() + avatar.shape_mode_count(), avatar.prototype_count()}; }
  // The frame every benchmark draws: this avatar, parameters, pose and camera, in `ws`.
  template <class Job>
  void set_frame(Job* job, facet::Workspace& ws) const {
    job->avatar = &avatar;
    job->shape = shape();
    job->texture = texture();
    job->pose = pose;
    job->camera = camera;
    job->workspace = ws.bytes();
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void synthesize(benchmark::State& state, bool full) {
  Fixture& f = fixture();
  facet::Workspace ws(f.avatar);
  std::vector<uint8_t> rgb(size_t{f.camera.width_px} * f.camera.height_px * 3);
  facet::SynthesizeJob job;
  f.set_frame(&job, ws);
  job.pixels = rgb;
  job.draw_background = full;
  job.draw_rigid = full;
  for (auto _ : state) {
    if (job.Run() != facet::Status::kOk) state.SkipWithError(job.error);
    benchmark::DoNotOptimize(rgb.data());
    benchmark::ClobberMemory();
  }
}

void BM_Synthesize512(benchmark::State& state) { synthesize(state, true); }
void BM_SynthesizeFace512(benchmark::State& state) { synthesize(state, false); }

void BM_LiteralEq15Face512(benchmark::State& state) {
  Fixture& f = fixture();
  facet_bench::LiteralEq15 literal(f.avatar, f.camera);
  std::vector<uint8_t> rgb(size_t{f.camera.width_px} * f.camera.height_px * 3);
  for (auto _ : state) {
    literal.run(f.shape().data, f.texture().data, f.pose, rgb.data());
    benchmark::DoNotOptimize(rgb.data());
    benchmark::ClobberMemory();
  }
}

// The prototype bytes one frame touches: for each view in use, the covered layout texels (mask > 0)
// of every prototype with a non-zero weight, 3 bytes each. Read once, streaming, summed.
std::vector<uint8_t> touched_bytes() {
  Fixture& f = fixture();
  const facet::ViewBlend blend = facet::compute_view_blend(f.avatar, f.camera, f.pose);
  size_t covered = 0;
  for (uint32_t v = 0; v < 2; ++v) {
    if (blend.rho[v] <= 0.0f) continue;
    const facet::ImageView m = f.avatar.mask_image(v);
    for (size_t i = 0; i < size_t{m.width_px} * m.height_px; ++i) covered += m.pixels[i] > 0;
  }
  size_t active = 0;
  for (size_t i = 0; i < f.texture().size; ++i) active += f.texture()[i] > 0.0f;
  std::vector<uint8_t> bytes(covered * 3 * active);
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<uint8_t>(i * 2654435761u >> 24);
  return bytes;
}

// The reference-frame texels the whole frame reads besides the prototypes, per view: the
// background's nearest samples of the dominant view's frame, and the 2 x 2 bilinear footprint of
// every output pixel of every front-facing rigid triangle in each view the frame mixes (rho > 0),
// counted once however often they are read (the union). The rigid vertices' screen positions are
// the SDK's own (EvaluateJob); a triangle faces the camera when it is counter-clockwise on screen
// (negative cross product with y down, the winding of the asset's rigid triangles), which is the
// synthesizer's 3-D test while every vertex lies in front of the camera, as at the bench's pose.
size_t touched_reference_texels() {
  Fixture& f = fixture();
  const facet::ViewBlend blend = facet::compute_view_blend(f.avatar, f.camera, f.pose);
  const facet::format::RigidPart& rigid = f.asset.rigid;
  std::vector<float> scr(2 * size_t{f.avatar.rigid_vertex_count()});
  facet::Workspace ws(f.avatar);
  facet::EvaluateJob ev;
  f.set_frame(&ev, ws);
  ev.rigid_screen_vertices = scr;
  if (ev.Run() != facet::Status::kOk) {
    std::fprintf(stderr, "evaluate: %s\n", ev.error);
    std::exit(1);
  }
  const facet::Camera& c = f.camera;
  const int W = static_cast<int>(c.width_px), H = static_cast<int>(c.height_px);
  const int dominant = blend.rho[1] > blend.rho[0] ? 1 : 0;
  size_t texels = 0;
  for (uint32_t v = 0; v < 2; ++v) {
    const facet::ImageView ref = f.avatar.reference_frame(v);
    const int rw = static_cast<int>(ref.width_px), rh = static_cast<int>(ref.height_px);
    std::vector<uint8_t> used(static_cast<size_t>(rw) * rh, 0);
    auto mark = [&](int x, int y) {
      if (x >= 0 && y >= 0 && x < rw && y < rh) used[static_cast<size_t>(y) * rw + x] = 1;
    };
    if (static_cast<int>(v) == dominant)
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
          mark(static_cast<int>((2 * int64_t{x} + 1) * rw / (2 * int64_t{W})),
               static_cast<int>((2 * int64_t{y} + 1) * rh / (2 * int64_t{H})));
    const std::vector<float>& uv = v == 0 ? rigid.uv0 : rigid.uv1;
    if (blend.rho[v] > 0.0f)
      for (size_t t = 0; t + 2 < rigid.triangles.size(); t += 3) {
        const uint32_t i0 = rigid.triangles[t], i1 = rigid.triangles[t + 1], i2 = rigid.triangles[t + 2];
        const double x0 = scr[2 * i0], y0 = scr[2 * i0 + 1], x1 = scr[2 * i1], y1 = scr[2 * i1 + 1];
        const double x2 = scr[2 * i2], y2 = scr[2 * i2 + 1];
        const double area = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0);
        if (!(area < -1e-12)) continue;   // back-facing or degenerate
        const int px0 = std::max(0, static_cast<int>(std::floor(std::min({x0, x1, x2}))));
        const int px1 = std::min(W - 1, static_cast<int>(std::ceil(std::max({x0, x1, x2}))));
        const int py0 = std::max(0, static_cast<int>(std::floor(std::min({y0, y1, y2}))));
        const int py1 = std::min(H - 1, static_cast<int>(std::ceil(std::max({y0, y1, y2}))));
        for (int y = py0; y <= py1; ++y)
          for (int x = px0; x <= px1; ++x) {
            const double px = x + 0.5, py = y + 0.5;
            const double w1 = ((px - x0) * (y2 - y0) - (py - y0) * (x2 - x0)) / area;
            const double w2 = ((x1 - x0) * (py - y0) - (y1 - y0) * (px - x0)) / area;
            const double w0 = 1 - w1 - w2;
            if (w0 < 0 || w1 < 0 || w2 < 0) continue;
            const double u = (w0 * uv[2 * i0] + w1 * uv[2 * i1] + w2 * uv[2 * i2]) * rw - 0.5;
            const double vv = (w0 * uv[2 * i0 + 1] + w1 * uv[2 * i1 + 1] + w2 * uv[2 * i2 + 1]) * rh - 0.5;
            const int tx = static_cast<int>(std::floor(u)), ty = static_cast<int>(std::floor(vv));
            mark(tx, ty), mark(tx + 1, ty), mark(tx, ty + 1), mark(tx + 1, ty + 1);
          }
      }
    for (uint8_t k : used) texels += k;
  }
  return texels;
}

// Streams `in` (sums its bytes) and, when `out` is not empty, writes every byte of it.
void stream(benchmark::State& state, const std::vector<uint8_t>& in, std::vector<uint8_t>& out) {
  for (auto _ : state) {
    uint64_t sum = 0;
    const uint8_t* p = in.data();
    const size_t n = in.size() / 8;
    for (size_t i = 0; i < n; ++i) {
      uint64_t w;
      std::memcpy(&w, p + 8 * i, 8);
      sum += (w & 0x00FF00FF00FF00FFull) + ((w >> 8) & 0x00FF00FF00FF00FFull);
    }
    const uint64_t fill = sum * 0x0101010101010101ull;
    for (size_t i = 0; i + 8 <= out.size(); i += 8) std::memcpy(out.data() + i, &fill, 8);
    benchmark::DoNotOptimize(sum);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * (in.size() + out.size())));
  state.counters["MB"] = static_cast<double>(in.size() + out.size()) / 1e6;
}

void BM_StreamingReadFloor(benchmark::State& state) {
  const std::vector<uint8_t> bytes = touched_bytes();
  std::vector<uint8_t> none;
  stream(state, bytes, none);
}

// The floor of the whole frame: the prototype bytes above, the reference-frame bytes the
// background and the rigid part read, and the output frame written once (RGB).
void BM_StreamingFullFrameFloor(benchmark::State& state) {
  Fixture& f = fixture();
  std::vector<uint8_t> bytes = touched_bytes();
  const size_t extra = 3 * touched_reference_texels();
  for (size_t i = 0; i < extra; ++i) bytes.push_back(static_cast<uint8_t>(i * 2246822519u >> 24));
  std::vector<uint8_t> out(3 * size_t{f.camera.width_px} * f.camera.height_px);
  stream(state, bytes, out);
}

void BM_Evaluate(benchmark::State& state) {
  Fixture& f = fixture();
  facet::Workspace ws(f.avatar);
  std::vector<float> model(3 * f.avatar.vertex_count()), cam(3 * f.avatar.vertex_count()), screen(2 * f.avatar.vertex_count());
  std::vector<float> morph(f.avatar.shape_mode_count()), tex(f.avatar.prototype_count());
  std::vector<uint8_t> visible(f.avatar.triangle_count());
  facet::ViewBlend blend;
  facet::EvaluateJob job;
  f.set_frame(&job, ws);
  job.model_vertices = model;
  job.camera_vertices = cam;
  job.screen_vertices = screen;
  job.morph_weights = morph;
  job.texture_weights = tex;
  job.triangle_visible = visible;
  job.view_blend = &blend;
  for (auto _ : state) {
    if (job.Run() != facet::Status::kOk) state.SkipWithError(job.error);
    benchmark::DoNotOptimize(visible.data());
  }
}

void BM_Plan10s(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) {
    facet::Trajectory t;
    facet::plan_trajectory(f.avatar, f.ten_seconds, {}, &t);
    benchmark::DoNotOptimize(t.frame_count());
  }
  state.counters["phonemes"] = static_cast<double>(f.ten_seconds.size());
}

void BM_Plan10sDominance(benchmark::State& state) {
  Fixture& f = fixture();
  if (!f.dominance) {
    state.SkipWithError("no asset with a dominance model");
    return;
  }
  facet::PlanOptions po;
  po.planner = facet::Planner::kDominance;
  for (auto _ : state) {
    facet::Trajectory t;
    facet::plan_trajectory(*f.dominance, f.ten_seconds, po, &t);
    benchmark::DoNotOptimize(t.frame_count());
  }
  state.counters["phonemes"] = static_cast<double>(f.ten_seconds.size());
}

void BM_SampleTrajectory(benchmark::State& state) {
  Fixture& f = fixture();
  std::vector<float> p(f.avatar.parameter_count());
  double t = 0;
  for (auto _ : state) {
    f.trajectory.sample(t, p);
    t = t > 9.9 ? 0 : t + 0.013;
    benchmark::DoNotOptimize(p.data());
  }
}

void BM_LoadFromBytes(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) {
    facet::Avatar a;
    const facet::Error e = facet::Avatar::load_bytes(f.glb.data(), f.glb.size(), &a);
    if (!e.ok()) state.SkipWithError(e.message.c_str());
    benchmark::DoNotOptimize(a.memory_bytes());
  }
  state.counters["glb_MB"] = static_cast<double>(f.glb.size()) / 1e6;
}

constexpr int kRepetitions = 9;
// Besides the median, the fastest repetition: on a shared machine it is the least disturbed one
// (still the mean over all of that repetition's iterations).
double fastest(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end()); }
#define FACET_BENCH(fn, unit) BENCHMARK(fn)->Unit(unit)->Repetitions(kRepetitions)->ComputeStatistics("min", fastest)
FACET_BENCH(BM_Synthesize512, benchmark::kMillisecond);
FACET_BENCH(BM_SynthesizeFace512, benchmark::kMillisecond);
FACET_BENCH(BM_LiteralEq15Face512, benchmark::kMillisecond);
FACET_BENCH(BM_StreamingReadFloor, benchmark::kMillisecond);
FACET_BENCH(BM_StreamingFullFrameFloor, benchmark::kMillisecond);
FACET_BENCH(BM_Evaluate, benchmark::kMicrosecond);
FACET_BENCH(BM_Plan10s, benchmark::kMillisecond);
FACET_BENCH(BM_Plan10sDominance, benchmark::kMillisecond);
FACET_BENCH(BM_SampleTrajectory, benchmark::kMicrosecond);
BENCHMARK(BM_LoadFromBytes)->Unit(benchmark::kMillisecond)->Repetitions(5)->Iterations(3)->MeasureProcessCPUTime()
    ->ComputeStatistics("min", fastest);

// Console output as usual, and the medians kept (in milliseconds) for the summary.
class MedianReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> median_ms, median_cpu_ms, fastest_ms;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Aggregate) continue;
      const double unit = benchmark::GetTimeUnitMultiplier(r.time_unit);
      if (r.aggregate_name == "median") {
        median_ms[r.run_name.function_name] = r.GetAdjustedRealTime() / unit * 1e3;
        median_cpu_ms[r.run_name.function_name] = r.GetAdjustedCPUTime() / unit * 1e3;
      } else if (r.aggregate_name == "min") {
        fastest_ms[r.run_name.function_name] = r.GetAdjustedRealTime() / unit * 1e3;
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

double load_average() {
  double l = -1;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &l) != 1) l = -1;
    std::fclose(f);
  }
  return l;
}

// The figures twice: wall-clock medians and CPU-time medians (the CPU time of the timing thread;
// for the load, of the whole process, decode threads included). On an idle machine the two agree;
// on a shared one the wall clock also counts the time other processes held the core.
void summary(const std::map<std::string, double>& wall, const std::map<std::string, double>& cpu,
             const std::map<std::string, double>& fast) {
  auto get = [](const std::map<std::string, double>& m, const char* name) {
    const auto it = m.find(name);
    return it == m.end() ? -1.0 : it->second;
  };
  auto mark = [](bool ok) { return ok ? "ok" : "MISSED"; };
  const Fixture& f = fixture();
  std::printf("\nfacet-bench summary: %s, %u prototypes, %ux%u layouts, %ux%u output, one thread\n",
              g_asset_path.empty() ? "synthetic asset" : g_asset_path.c_str(), f.avatar.prototype_count(),
              f.avatar.layout(0).width_px, f.avatar.layout(0).height_px, f.camera.width_px, f.camera.height_px);
  std::printf("load average %.2f on %u hardware threads during the run\n", load_average(),
              std::thread::hardware_concurrency());
  std::printf("%-44s %10s %10s   %-22s %-17s %s\n", "figure (median)", "wall", "cpu", "target", "wall / cpu",
              "fastest rep. (wall)");
  struct Row {
    const char* label;
    const char* name;
    double target_ms;  // < 0: no target
    const char* target;
    bool wall_only;    // the target is a latency: the CPU column (all threads) gets no verdict
  };
  const Row rows[] = {
      {"synthesize full frame (bg + rigid + face)", "BM_Synthesize512", 1.0, "<= 1 ms", false},
      {"synthesize face only", "BM_SynthesizeFace512", -1, "", false},
      {"literal eq. 15, face only", "BM_LiteralEq15Face512", -1, "", false},
      {"streaming read of the touched bytes", "BM_StreamingReadFloor", -1, "", false},
      {"the same + reference bytes read + frame written", "BM_StreamingFullFrameFloor", -1, "", false},
      {"evaluate", "BM_Evaluate", 0.010, "<= 0.010 ms", false},
      {"plan 10 s of speech", "BM_Plan10s", 1.0, "<= 1 ms", false},
      {"plan 10 s of speech, dominance model", "BM_Plan10sDominance", 1.0, "<= 1 ms", false},
      {"sample the trajectory", "BM_SampleTrajectory", -1, "", false},
      {"load asset from .glb (cpu: all threads)", "BM_LoadFromBytes", 50.0, "<= 50 ms wall", true},
  };
  for (const Row& r : rows) {
    const double w = get(wall, r.name), c = get(cpu, r.name), fw = get(fast, r.name);
    char verdict[32] = "";
    if (r.target_ms > 0)
      std::snprintf(verdict, sizeof verdict, "%s / %s", mark(w >= 0 && w <= r.target_ms),
                    r.wall_only ? "n/a" : mark(c >= 0 && c <= r.target_ms));
    if (w < 0 || c < 0)
      std::printf("%-44s %10s %10s   %-22s\n", r.label, "not run", "not run", r.target);
    else
      std::printf("%-44s %7.4f ms %7.4f ms   %-22s %-17s %7.4f ms\n", r.label, w, c, r.target, verdict, fw);
  }
  const double paper_ms = 150.0;
  for (int k = 0; k < 3; ++k) {
    const auto& m = k == 0 ? wall : k == 1 ? cpu : fast;
    const char* kind = k == 0 ? "wall" : k == 1 ? "cpu" : "fastest repetitions, wall";
    const double full = get(m, "BM_Synthesize512"), face = get(m, "BM_SynthesizeFace512");
    const double literal = get(m, "BM_LiteralEq15Face512"), floor_ms = get(m, "BM_StreamingReadFloor");
    const double full_floor_ms = get(m, "BM_StreamingFullFrameFloor");
    if (full < 0 || face < 0 || literal < 0 || floor_ms < 0 || full_floor_ms < 0) {
      // A --benchmark_filter left some of them out: no ratio is printed rather than a wrong one.
      std::printf("ratios (%s): not computed (they need all five synthesis benchmarks in the run)\n", kind);
      continue;
    }
    // Issue 5's ratios: the literal eq. 15 and the floor (the prototype bytes one frame touches,
    // which only the face reads) against the face, the paper's 150 ms against the full frame.
    std::printf("ratios (%s): literal/ours(face) = %.1fx [>= 20x %s]  ours(face)/floor = %.2fx [<= 4x %s]  "
                "paper 150 ms/ours(full) = %.0fx [>= 150x %s]\n",
                kind, literal / face, mark(literal / face >= 20.0), face / floor_ms, mark(face / floor_ms <= 4.0),
                paper_ms / full, mark(paper_ms / full >= 150.0));
    // Our own, stricter goals: the full frame (background and rigid part too, which read no
    // prototype bytes) against the prototype floor, and against the floor of every byte it moves.
    std::printf("  own goals (%s): ours(full)/floor = %.2fx [<= 4x %s]  ours(full)/full-frame floor = %.2fx [<= 4x %s]\n",
                kind, full / floor_ms, mark(full / floor_ms <= 4.0), full / full_floor_ms,
                mark(full / full_floor_ms <= 4.0));
  }
}

}  // namespace

int main(int argc, char** argv) {
  // Our own flag first (Google Benchmark rejects flags it does not know).
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--facet_asset=", 0) == 0) {
      g_asset_path = a.substr(14);
      if (g_asset_path.empty()) {
        std::fprintf(stderr, "facet-bench: --facet_asset= needs a file (without the flag the synthetic asset is used)\n");
        return 1;
      }
    } else {
      if (a == "--help" || a == "-h")
        std::printf("facet-bench [--facet_asset=SUBJECT.glb] [Google Benchmark flags]\n"
                    "  --facet_asset=FILE  benchmark a real asset instead of the synthetic one\n\n");
      argv[kept++] = argv[i];
    }
  }
  argc = kept;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  fixture();  // build the asset before timing anything
  MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  summary(reporter.median_ms, reporter.median_cpu_ms, reporter.fastest_ms);
  return 0;
}
