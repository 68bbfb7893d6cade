// A tiny parametric face for the exporter's unit tests: 68 iBUG landmarks in model space (glTF
// axes, metres) with two articulation parameters, and a stereo rig like the capture setup
// (view 1 frontal at 0.6 m, view 2 at 45 degrees yaw). Exactly left/right symmetric.
#pragma once

#include <array>
#include <cmath>
#include <random>

#include <opencv2/calib3d.hpp>

#include "facet/exporter/calibration.h"
#include "facet/exporter/landmarks.h"

namespace facet::exporter::testing {

inline std::array<cv::Vec3d, kLandmarkCount> face_landmarks(double jaw_open, double smile) {
  std::array<cv::Vec3d, kLandmarkCount> p{};
  for (int i = 0; i <= 16; ++i) {
    const double a = M_PI * i / 16.0;
    const double s = std::sin(a);
    double y = 0.02 - 0.09 * s;
    if (i >= 4 && i <= 12) y -= jaw_open * 0.015 * s;
    p[static_cast<size_t>(i)] = {-0.07 * std::cos(a), y, -0.04 + 0.07 * s};
  }
  for (int i = 0; i < 5; ++i) {
    const double x = 0.012 + 0.01 * i;
    p[static_cast<size_t>(21 - i)] = {-x, 0.045 + 0.003 * std::sin(i), 0.05 - 0.004 * i};
    p[static_cast<size_t>(22 + i)] = {x, 0.045 + 0.003 * std::sin(i), 0.05 - 0.004 * i};
  }
  for (int i = 0; i < 4; ++i) p[static_cast<size_t>(27 + i)] = {0, 0.03 - 0.012 * i, 0.06 + 0.008 * i};
  for (int i = 0; i < 5; ++i) p[static_cast<size_t>(31 + i)] = {-0.016 + 0.008 * i, -0.012, 0.066 + (i == 2 ? 0.005 : 0)};
  for (int e = 0; e < 2; ++e) {
    const double cx = e == 0 ? -0.032 : 0.032;
    for (int i = 0; i < 6; ++i) {
      const double a = M_PI - i * M_PI / 3.0;   // 36: outer corner (x far from the midline)
      const double x = e == 0 ? cx + 0.012 * std::cos(a) : cx - 0.012 * std::cos(a);
      const int id = e == 0 ? 36 + i : 45 - ((i + 3) % 6 == 0 ? 3 : 0);
      (void)id;
      p[static_cast<size_t>((e == 0 ? 36 : 42) + i)] = {x, 0.025 + 0.005 * std::sin(a), 0.045};
    }
  }
  // Left eye numbered from its inner corner (42) like iBUG: mirror the right eye's order.
  for (int i = 0; i < 6; ++i) {
    const cv::Vec3d r = p[static_cast<size_t>(36 + i)];
    const int partner = mirror_partner(36 + i);
    p[static_cast<size_t>(partner)] = {-r[0], r[1], r[2]};
  }
  const double rx = 0.025 * (1 + 0.2 * smile), ry = 0.01;
  for (int i = 0; i < 12; ++i) {
    const double a = M_PI - i * M_PI / 6.0;
    double y = -0.035 + ry * std::sin(a);
    if (std::sin(a) < -1e-9) y -= jaw_open * 0.012;
    p[static_cast<size_t>(48 + i)] = {rx * std::cos(a), y + 0.002 * smile * std::abs(std::cos(a)),
                                      0.065 - 0.012 * std::cos(a) * std::cos(a)};
  }
  for (int i = 0; i < 8; ++i) {
    const double a = M_PI - i * M_PI / 4.0;
    double y = -0.035 + 0.002 * std::sin(a);
    if (std::sin(a) < -1e-9) y -= jaw_open * 0.012;
    p[static_cast<size_t>(60 + i)] = {0.8 * rx * std::cos(a), y, 0.062 - 0.01 * std::cos(a) * std::cos(a)};
  }
  return p;
}

// The stereo rig and model-space cameras: model origin at 0.6 m in front of camera 1.
struct TestRig {
  StereoRig rig;
  std::array<ModelCamera, 2> cameras;
  cv::Vec3d centre{0.0, 0.0, 0.6};
};

inline TestRig test_rig() {
  TestRig t;
  for (auto& v : t.rig.views) {
    v.width_px = 640;
    v.height_px = 480;
    v.fx_px = v.fy_px = 900;
    v.cx_px = 320;
    v.cy_px = 240;
  }
  t.rig.views[1].distortion = {0.02, -0.01, 0, 0, 0};
  cv::Matx33d R;
  cv::Rodrigues(cv::Vec3d(0, M_PI / 4, 0), R);
  t.rig.R = R;
  t.rig.T = t.centre - R * t.centre;
  t.cameras = model_cameras(t.rig, t.centre);
  return t;
}

inline ViewLandmarks observe(const ModelCamera& cam, const std::array<cv::Vec3d, kLandmarkCount>& X,
                             double noise_px = 0, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  ViewLandmarks lm;
  lm.present = true;
  for (int i = 0; i < kLandmarkCount; ++i) {
    lm.points[static_cast<size_t>(i)] = project(cam, X[static_cast<size_t>(i)]) +
                                        cv::Point2d(noise_px * g(rng), noise_px * g(rng));
    lm.visible[static_cast<size_t>(i)] = 1;
  }
  return lm;
}

}  // namespace facet::exporter::testing
