// Runs facet-engine-loop on an asset and a .lab file and checks its output:
//   - the header names the avatar's counts and the 60 Hz rate;
//   - the tick count equals floor(lab_duration * 60) + 1 (the .lab's last end time, read here
//     independently of the SDK), tick i is at t = i / 60;
//   - every morph and texture weight is finite, texture weights are >= 0 and sum to 1;
//   - the weights change over the utterance (the mouth moves) and the run is deterministic;
//   - the camera line says the frame is not mirrored at yaw 0, and with --mirror not at -50
//     degrees (towards the half-profile camera) but at +50 degrees (the side it never saw), where
//     rho is then about the one at -50 degrees.
//
//   check_engine_loop ENGINE_LOOP SUBJECT.glb UTTERANCE.lab
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <stdio.h>  // popen, pclose (POSIX)

namespace {

int g_failures = 0;

void expect(bool ok, const std::string& what) {
  if (!ok) {
    std::fprintf(stderr, "FAIL: %s\n", what.c_str());
    ++g_failures;
  }
}

std::string run(const std::string& command, int* status) {
  std::string out;
  std::FILE* p = popen(command.c_str(), "r");
  if (p == nullptr) return out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  *status = pclose(p);
  return out;
}

std::vector<float> parse_list(const std::string& line, const std::string& key) {
  std::vector<float> v;
  const size_t at = line.find(" " + key + "=");
  if (at == std::string::npos) return v;
  std::string rest = line.substr(at + key.size() + 2);
  rest = rest.substr(0, rest.find(' '));
  std::stringstream ss(rest);
  std::string item;
  while (std::getline(ss, item, ',')) v.push_back(std::stof(item));
  return v;
}

double lab_duration_s(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  double end = 0;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    double a = 0, b = 0;
    if (ls >> a >> b) end = std::max(end, b * 1e-7);
  }
  return end;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: check_engine_loop ENGINE_LOOP SUBJECT.glb UTTERANCE.lab\n");
    return 2;
  }
  const std::string cmd = std::string("'") + argv[1] + "' '" + argv[2] + "' '" + argv[3] + "' --rate 60";
  int status = -1;
  const std::string out = run(cmd, &status);
  expect(status == 0, "engine loop exits with 0 (got " + std::to_string(status) + ")");
  int status2 = -1;
  expect(run(cmd, &status2) == out, "two runs print the same output");

  std::istringstream in(out);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  expect(lines.size() >= 4, "at least a header, one tick and the end line");
  if (lines.size() < 4) return 1;
  expect(lines[0] == "facet-engine-loop 2", "first line is the format tag (2: with the camera line)");
  unsigned K = 0, N = 0;
  expect(std::sscanf(lines[1].c_str(), "avatar modes=%u prototypes=%u", &K, &N) == 2 && K > 0 && N > 0,
         "avatar line gives the counts");
  double duration = 0;
  unsigned long ticks = 0;
  expect(std::sscanf(lines[2].c_str(), "utterance duration_s=%lf ticks=%lu rate_hz=60", &duration, &ticks) == 2,
         "utterance line: " + lines[2]);
  const double lab = lab_duration_s(argv[3]);
  const unsigned long want = static_cast<unsigned long>(std::floor(lab * 60.0 + 1e-6)) + 1;
  expect(ticks == want, "ticks " + std::to_string(ticks) + " == floor(" + std::to_string(lab) + " s * 60) + 1 = " +
                            std::to_string(want));
  expect(lines[3] == "camera mirrored=0", "camera line at yaw 0: " + lines[3]);
  expect(lines.size() == ticks + 5, "one line per tick");
  expect(lines.back() == "end ticks=" + std::to_string(ticks), "end line");

  std::vector<float> m_min(K, 1e9f), m_max(K, -1e9f), w_min(N, 1e9f), w_max(N, -1e9f);
  for (unsigned long i = 0; i < ticks && 4 + i < lines.size() - 1; ++i) {
    const std::string& l = lines[4 + i];
    unsigned long idx = 0;
    double t = -1;
    expect(std::sscanf(l.c_str(), "tick %lu t=%lf", &idx, &t) == 2 && idx == i, "tick index " + std::to_string(i));
    expect(std::fabs(t - static_cast<double>(i) / 60.0) < 1e-4, "tick time of " + std::to_string(i));
    const std::vector<float> m = parse_list(l, "m"), w = parse_list(l, "w"), rho = parse_list(l, "rho");
    expect(m.size() == K && w.size() == N && rho.size() == 2, "tick " + std::to_string(i) + " has K, N and 2 values");
    if (m.size() != K || w.size() != N) continue;
    double sum = 0;
    for (unsigned k = 0; k < K; ++k) {
      expect(std::isfinite(m[k]), "finite morph weight");
      m_min[k] = std::min(m_min[k], m[k]);
      m_max[k] = std::max(m_max[k], m[k]);
    }
    for (unsigned n = 0; n < N; ++n) {
      expect(std::isfinite(w[n]) && w[n] >= 0.0f, "finite, non-negative texture weight");
      sum += w[n];
      w_min[n] = std::min(w_min[n], w[n]);
      w_max[n] = std::max(w_max[n], w[n]);
    }
    // 4 printed decimals per weight: the rounding of N values stays within N * 0.00005.
    expect(std::fabs(sum - 1.0) <= 1e-4 + N * 5e-5, "texture weights of tick " + std::to_string(i) + " sum to 1 (" +
                                                         std::to_string(sum) + ")");
  }
  float m_range = 0, w_range = 0;
  for (unsigned k = 0; k < K; ++k) m_range = std::max(m_range, m_max[k] - m_min[k]);
  for (unsigned n = 0; n < N; ++n) w_range = std::max(w_range, w_max[n] - w_min[n]);
  expect(m_range > 0.1f, "morph weights change over the utterance (range " + std::to_string(m_range) + ")");
  expect(w_range > 0.01f, "texture weights change over the utterance (range " + std::to_string(w_range) + ")");
  // The head turned both ways: line 3 says whether mirrored, line 4 (tick 0) carries rho.
  std::string turned[2];
  for (int k = 0; k < 2; ++k) {
    int st = -1;
    std::istringstream tin(run(cmd + (k ? " --mirror --yaw 50" : " --mirror --yaw -50"), &st));
    expect(st == 0, "engine loop with --yaw exits with 0");
    std::vector<std::string> tl;
    while (std::getline(tin, line)) tl.push_back(line);
    expect(tl.size() == ticks + 5, "one line per tick with --yaw");
    if (tl.size() < 5) continue;
    expect(tl[3] == (k ? "camera mirrored=1" : "camera mirrored=0"), "camera line with --yaw: " + tl[3]);
    turned[k] = tl[4];
  }
  const std::vector<float> rho_near = parse_list(turned[0], "rho"), rho_far = parse_list(turned[1], "rho");
  expect(rho_near.size() == 2 && rho_far.size() == 2 && rho_near[1] > 0.2f &&
             std::fabs(rho_near[1] - rho_far[1]) < 0.1f,
         "mirrored at +50 degrees, rho is about that of -50 degrees: " + turned[0] + " / " + turned[1]);
  if (g_failures == 0) std::printf("engine loop output OK: %lu ticks, morph range %.3f, texture range %.3f\n", ticks,
                                   static_cast<double>(m_range), static_cast<double>(w_range));
  return g_failures == 0 ? 0 : 1;
}
