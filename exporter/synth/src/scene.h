// Internal: the scene of the synthetic subject — cameras around the head, the head pose, lighting,
// and the renderer that turns a deformed head into one view's frame, its depth and its landmarks.
//
// World space is model space at rest pose (metres, glTF axes: +Y up, +Z out of the face); a frame's
// head pose moves the model: X_world = Ry(yaw) Rx(pitch) Rz(roll) X_model + translation. Cameras
// follow OpenCV: X_cam = R X_world + t, x right, y down, z forward; pixel centres at i + 0.5.
//
// Thread safety: a ViewRenderer is per thread; the HeadModel and the atlas are shared read-only.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "head_model.h"
#include "rasterizer.h"
#include "vec3.h"

namespace facet::exporter::synth {

// A camera on a circle around the head's rotation centre at `yaw_deg` about +Y (positive: on the
// subject's left), looking at the origin, at `distance_m`; the focal length scales with the image
// height so that the framing does not depend on the image size.
PinholeCamera orbit_camera(double yaw_deg, int width, int height);

struct HeadPose {
  double yaw = 0, pitch = 0, roll = 0;   // radians
  Vec3 translation;                      // metres
  Mat3 rotation() const { return rot_y(yaw) * rot_x(pitch) * rot_z(roll); }
};

// Small residual head motion: a smooth sum of sinusoids (a few degrees, a few millimetres) whose
// frequencies and phases come from the seed; t in seconds of corpus time.
class HeadMotion {
 public:
  explicit HeadMotion(uint64_t seed);
  HeadPose at(double t_s) const;

 private:
  struct Wave {
    double amplitude, frequency, phase;
  };
  std::array<std::array<Wave, 3>, 6> waves_{};
};

// The backdrop of a view: a soft vertical gradient with faint large-scale mottling (RGB, row-major).
std::vector<uint8_t> make_backdrop(int width, int height, int view, uint64_t seed);

// Per-vertex normals of the posed mesh (area-weighted over all triangles).
void vertex_normals(const std::vector<Vec3>& positions, const HeadModel& model, std::vector<Vec3>* normals);

// One view's renderer: shading, rasterization, resolve, landmark visibility.
class ViewRenderer {
 public:
  ViewRenderer(const HeadModel& model, const Texture& atlas);
  // Renders the posed head (world positions and normals) seen by `camera` over `backdrop` into
  // `bgr` (width * height * 3, BGR).
  void render(const std::vector<Vec3>& world, const std::vector<Vec3>& normals, const PinholeCamera& camera,
              const std::vector<uint8_t>& backdrop, std::vector<uint8_t>* bgr);
  // Depth (camera z, metres) of the rendered surface at the sample nearest (x, y); +inf if none.
  float depth_at(float x_px, float y_px) const { return raster_.sample_depth_at(x_px, y_px); }

 private:
  const HeadModel& model_;
  const Texture& atlas_;
  Rasterizer raster_;
  std::vector<RasterVertex> vertices_;
};

// Projects a world point; false when it is behind the camera.
bool project(const PinholeCamera& camera, const Vec3& world, double* x_px, double* y_px, double* depth_m);

}  // namespace facet::exporter::synth
