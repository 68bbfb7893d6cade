// Internal: the software rasterizer of the synthetic subject — triangles with a z-buffer,
// perspective-correct texturing, Gouraud shading, and 4x multisample anti-aliasing: coverage and
// depth are resolved on a 2x2 sample grid per pixel, colour is shaded once per pixel and triangle
// (at the pixel centre, or at a covered sample when the centre lies outside), textures are sampled
// bilinearly from the mip level that matches the triangle's texel-to-pixel ratio.
//
//   Rasterizer r;
//   r.begin(640, 480, background_ss, bbox);        // clear the supersampled target in a rectangle
//   r.draw(vertices, indices, &texture, CullMode::kBack);
//   r.resolve(&bgr_image);                         // 2x2 box filter into the 8-bit BGR frame
//
// Coordinates: vertices are given in output-image pixels (x right, y down, pixel centres at
// i + 0.5) with inv_w = 1 / camera depth (metres); internally everything is scaled by kSupersample.
// Thread safety: one Rasterizer per thread; a Texture may be shared (read only).
#pragma once

#include <cstdint>
#include <vector>

namespace facet::exporter::synth {

constexpr int kSupersample = 2;

// An 8-bit RGB image sampled bilinearly (8-bit fixed-point weights, as the renderer samples it) with
// clamped coordinates; u, v in [0, 1] span the image from the left edge of the first texel to the
// right edge of the last.
struct Texture {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;   // width * height * 3
  // Box-filtered half-size levels 1, 2, ... (built by build_mips; empty: level 0 only).
  std::vector<Texture> mips;
  void sample(float u, float v, float out[3]) const;
  // Bilinear sample of the level nearest to `lod` (0 = this image, 1 = half size, ...).
  void sample_lod(float u, float v, float lod, float out[3]) const;
  // Level `level` (0 = this image), clamped to the levels there are.
  const Texture& level(int level) const;
  void build_mips();
};

// One projected vertex. mul (shading that multiplies the texture) and add (specular) are in 0..1
// per channel; u, v are texture coordinates.
struct RasterVertex {
  float x = 0, y = 0;     // output-image pixels
  float inv_w = 0;        // 1 / depth; > 0 for vertices in front of the camera
  float u = 0, v = 0;
  float mul[3] = {1, 1, 1};
  float add[3] = {0, 0, 0};
};

enum class CullMode { kNone, kBack };

// Axis-aligned rectangle in output-image pixels, [x0, x1) x [y0, y1).
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

class Rasterizer {
 public:
  // Starts a frame of width x height output pixels. Only `rect` (clipped to the image) is
  // cleared and drawn; `background` (the output-size RGB background, may be null: black) shows
  // where nothing is drawn. It must stay alive until resolve().
  void begin(int width, int height, const std::vector<uint8_t>* background_rgb, PixelRect rect);
  // Draws indexed triangles (3 indices each). Counter-clockwise on screen (y down) is front.
  void draw(const std::vector<RasterVertex>& vertices, const std::vector<uint32_t>& indices,
            const Texture* texture, CullMode cull);
  // Writes the resolved rectangle into `bgr` (width * height * 3 bytes, BGR order); pixels outside
  // the rectangle are left untouched.
  void resolve(uint8_t* bgr) const;
  // Camera depth (metres) of the nearest surface at output pixel (x, y) (the minimum over its
  // samples), or +infinity where nothing was drawn.
  float depth_at(float x_px, float y_px) const;
  // Camera depth of the sample nearest to (x, y) (no minimum over the pixel), +infinity if empty.
  float sample_depth_at(float x_px, float y_px) const;
  const PixelRect& rect() const { return rect_; }
  // Number of samples written by draw() since begin() (for tests).
  uint64_t samples_written() const { return samples_written_; }

 private:
  void draw_triangle(const RasterVertex& a, const RasterVertex& b, const RasterVertex& c,
                     const Texture* texture);
  int rw_ = 0, rh_ = 0;            // rectangle size in output pixels
  int width_ = 0, height_ = 0;
  PixelRect rect_;
  int sw_ = 0, sh_ = 0;            // supersampled target size (rect size * kSupersample)
  std::vector<float> inv_w_;       // supersampled z-buffer (0 = empty)
  std::vector<uint8_t> rgb_;       // supersampled colour (valid where inv_w_ > 0)
  const std::vector<uint8_t>* background_ = nullptr;   // RGB, output size; null: black
  uint64_t samples_written_ = 0;
};

}  // namespace facet::exporter::synth
