// The camera a sample renders with: a capture camera of the avatar, resized to the output image.
//
//   facet::Camera cam = facet::samples::resized_camera(avatar.capture_camera(0), 640, 480);
//
// The synthesizer scales the reference frame (background) to the output size on each axis, so the
// intrinsics are scaled the same way per axis: a size of another aspect ratio stretches the whole
// picture alike instead of sliding the face over its background. Header-only, pure.
#pragma once

#include <cstdint>

#include "facet/avatar.hpp"

namespace facet::samples {

inline Camera resized_camera(const Camera& capture, uint32_t width_px, uint32_t height_px) {
  Camera c = capture;
  if (width_px == 0 || height_px == 0 || capture.width_px == 0 || capture.height_px == 0) return c;
  const double sx = static_cast<double>(width_px) / capture.width_px;
  const double sy = static_cast<double>(height_px) / capture.height_px;
  c.width_px = width_px;
  c.height_px = height_px;
  c.fx_px *= sx;
  c.cx_px *= sx;
  c.fy_px *= sy;
  c.cy_px *= sy;
  return c;
}

// Smooth start and stop of a head turn: u in [0, 1] -> 3u^2 - 2u^3 (clamped).
inline float ease_in_out(float u) {
  u = u < 0.0f ? 0.0f : (u > 1.0f ? 1.0f : u);
  return u * u * (3.0f - 2.0f * u);
}

}  // namespace facet::samples
