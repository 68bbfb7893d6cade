// Calibration chessboard renders (chessboard.h).
#include "chessboard.h"

#include <algorithm>
#include <cmath>

#include "random.h"

namespace facet::exporter::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Grey level of the board at board coordinates (a, b) in squares from the first inner corner.
double board_value(double a, double b) {
  // Squares span [-1, cols] x [-1, rows] (inner corners at integers 0..cols-1); one square of margin.
  const double lo = -2.0, hi_a = kBoardInnerCols + 1.0, hi_b = kBoardInnerRows + 1.0;
  if (a < lo || b < lo || a > hi_a || b > hi_b) return -1.0;   // off the board
  if (a < -1.0 || b < -1.0 || a > kBoardInnerCols || b > kBoardInnerRows) return 0.92;   // margin
  const int ia = static_cast<int>(std::floor(a)), ib = static_cast<int>(std::floor(b));
  return ((ia + ib) & 1) ? 0.92 : 0.06;
}

}  // namespace

std::vector<BoardPose> board_poses(uint32_t count, double yaw_between_deg, uint64_t seed) {
  std::vector<BoardPose> poses;
  SplitMix rng(seed * 0x2545F4914F6CDD1Dull + 11);
  const double width = (kBoardInnerCols - 1) * kBoardSquare_m, height = (kBoardInnerRows - 1) * kBoardSquare_m;
  for (uint32_t k = 0; k < count; ++k) {
    const double yaw = (yaw_between_deg + 18.0 * (2 * rng.uniform() - 1)) * kPi / 180.0;
    const double pitch = 20.0 * (2 * rng.uniform() - 1) * kPi / 180.0;
    const double roll = 12.0 * (2 * rng.uniform() - 1) * kPi / 180.0;
    const Mat3 R = rot_y(yaw) * rot_x(pitch) * rot_z(roll);
    // Board axes: x along its rows (world +X at rest), y down its columns (world -Y), normal +Z.
    Mat3 axes;
    const Vec3 ex = R * Vec3(1, 0, 0), ey = R * Vec3(0, -1, 0), ez = R * Vec3(0, 0, 1);
    axes.m[0] = ex.x; axes.m[3] = ex.y; axes.m[6] = ex.z;
    axes.m[1] = ey.x; axes.m[4] = ey.y; axes.m[7] = ey.z;
    axes.m[2] = ez.x; axes.m[5] = ez.y; axes.m[8] = ez.z;
    const Vec3 centre(0.04 * (2 * rng.uniform() - 1), 0.03 * (2 * rng.uniform() - 1), 0.05 + 0.08 * rng.uniform());
    BoardPose p;
    p.R = axes;
    p.origin = centre - ex * (0.5 * width) - ey * (0.5 * height);
    poses.push_back(p);
  }
  return poses;
}

void render_board(const PinholeCamera& cam, const BoardPose& pose, std::vector<uint8_t>* bgr) {
  bgr->assign(static_cast<size_t>(cam.width) * cam.height * 3, 0);
  const Mat3 Rt = cam.R.transposed();
  const Vec3 eye = cam.centre();
  const Vec3 ex(pose.R.m[0], pose.R.m[3], pose.R.m[6]);
  const Vec3 ey(pose.R.m[1], pose.R.m[4], pose.R.m[7]);
  const Vec3 ez(pose.R.m[2], pose.R.m[5], pose.R.m[8]);
  constexpr int kSub = 3;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      double sum = 0;
      for (int sy = 0; sy < kSub; ++sy)
        for (int sx = 0; sx < kSub; ++sx) {
          const double px = x + (sx + 0.5) / kSub, py = y + (sy + 0.5) / kSub;
          const Vec3 dir = Rt * Vec3((px - cam.cx) / cam.fx, (py - cam.cy) / cam.fy, 1.0);
          const double denom = dot(dir, ez);
          double value = -1;
          if (std::abs(denom) > 1e-9) {
            const double s = dot(pose.origin - eye, ez) / denom;
            if (s > 0) {
              const Vec3 hit = eye + dir * s - pose.origin;
              value = board_value(dot(hit, ex) / kBoardSquare_m, dot(hit, ey) / kBoardSquare_m);
            }
          }
          if (value < 0) value = 0.35 + 0.1 * py / cam.height;   // the wall behind
          sum += value;
        }
      const uint8_t g = static_cast<uint8_t>(std::clamp(sum / (kSub * kSub), 0.0, 1.0) * 255 + 0.5);
      uint8_t* p = &(*bgr)[(static_cast<size_t>(y) * cam.width + x) * 3];
      p[0] = p[1] = p[2] = g;
    }
}

}  // namespace facet::exporter::synth
