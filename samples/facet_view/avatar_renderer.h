// AvatarRenderer: a Facet avatar drawn with OpenGL 3.3 core, as a game engine would draw it.
//
// Per frame the renderer asks the SDK for the frame's morph weights, texture weights and view
// blend (facet::EvaluateJob), then the GPU does the rest: morph targets in the vertex shader, the
// prototype texture arrays blended in the fragment shader, the rigid part and the background
// (see shaders.h). It renders into its own framebuffer at the camera's size, so a window, a
// hidden window and an EGL surfaceless context produce the same pixels; present() shows them in
// the window, read_rgb() reads them back.
//
//   facet::samples::AvatarRenderer gpu;
//   if (!gpu.init(avatar, &problem)) ...            // a GL 3.3 context must be current
//   gpu.render({shape, texture, pose, camera}, {}, &problem);
//   std::vector<uint8_t> rgb; gpu.read_rgb(&rgb);   // camera.width_px x height_px, top row first
//
// Not thread-safe (GL); the avatar must outlive the renderer, the context must be current in
// every call including the destructor.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "facet/facet.hpp"

namespace facet::samples {

struct FrameInput {
  Span<const float> shape;     // K shape coefficients (standard deviations)
  Span<const float> texture;   // N texture weights (the SDK clamps and renormalizes them)
  Pose pose;
  Camera camera;               // output image = camera.width_px x camera.height_px
  bool mirror_far_side = false;  // as EvaluateJob::mirror_far_side
};

struct Overlays {
  bool wireframe = false;      // the GPU's morphed mesh (non-rigid green, rigid grey)
  bool layouts = false;        // the blended 2-D layouts of both views with their meshes
  bool weights = false;        // bars: morph weights, texture weights, view blend
};

// What the SDK evaluated for the last frame (shown by the weights overlay, printed by the viewer).
struct FrameWeights {
  std::vector<float> morph;    // K
  std::vector<float> texture;  // N, sum 1
  ViewBlend blend;
};

class AvatarRenderer {
 public:
  AvatarRenderer() = default;
  ~AvatarRenderer();
  AvatarRenderer(const AvatarRenderer&) = delete;
  AvatarRenderer& operator=(const AvatarRenderer&) = delete;

  // Uploads the avatar (morph targets, both views' prototype arrays and masks, reference frames,
  // rigid part) and compiles the shaders. The Avatar does not expose the rigid part's texture
  // coordinates, so they come from the asset (format::Asset::rigid.uv0 / uv1, 2 floats per rigid
  // vertex, normalized into each view's reference frame). False with a message naming the
  // failing step.
  bool init(const Avatar& avatar, Span<const float> rigid_uv0, Span<const float> rigid_uv1, std::string* problem);
  // Evaluates and draws one frame into the offscreen framebuffer (resized to the camera).
  bool render(const FrameInput& frame, const Overlays& overlays, std::string* problem);
  // Copies the last frame to the default framebuffer of size fb_w x fb_h, letterboxed.
  void present(int fb_w, int fb_h) const;
  // Reads the last frame back: width * height * 3 bytes, RGB, top row first.
  void read_rgb(std::vector<uint8_t>* rgb) const;
  // Waits for the GPU to finish (for timing).
  void finish() const;

  const FrameWeights& weights() const { return weights_; }
  uint32_t width_px() const { return width_; }
  uint32_t height_px() const { return height_; }

 private:
  struct Program {
    unsigned id = 0;
    int loc(const char* name) const;
  };
  bool build_programs(std::string* problem);
  void upload_textures();
  void build_meshes(Span<const float> rigid_uv0, Span<const float> rigid_uv1);
  bool ensure_target(uint32_t w, uint32_t h, std::string* problem);
  void set_camera_uniforms(const Program& p, const FrameInput& f, const float model_to_camera[9]) const;
  void sort_back_to_front(const float model_to_camera[9]);   // with translation_ set
  void set_blend_uniforms(const Program& p) const;
  void draw_overlays(const FrameInput& f, const Overlays& o);

  const Avatar* avatar_ = nullptr;
  Workspace workspace_;
  FrameWeights weights_;
  std::vector<float> screen_;           // 2L, SDK projection (kept for callers / debugging)
  std::vector<float> camera_;           // 3L, the SDK's camera-space vertices of the frame
  float translation_[3] = {0, 0, 0};    // the frame's model -> camera translation (model_to_camera)
  // Back-to-front draw order of the face and rigid triangles, rebuilt each frame (the face is an
  // alpha-masked, i.e. transparent, mesh: sorted like an engine's transparent pass, and exactly
  // the CPU synthesizer's painter's order).
  std::vector<float> face_depth_, rigid_depth_;
  std::vector<uint32_t> face_order_, rigid_order_, index_scratch_;
  Program face_, rigid_, background_, overlay_;
  unsigned tex_morph_ = 0, tex_prototypes_[2] = {0, 0}, tex_mask_[2] = {0, 0}, tex_reference_[2] = {0, 0},
           tex_background_[2] = {0, 0};
  unsigned vao_face_ = 0, vbo_face_ = 0, ibo_face_ = 0, ibo_rigid_ = 0, vao_rigid_ = 0, vbo_rigid_ = 0, vao_empty_ = 0;
  unsigned vao_overlay_ = 0, vbo_overlay_ = 0;
  unsigned fbo_ = 0, rb_colour_ = 0;
  uint32_t face_vertex_count_ = 0, rigid_vertex_count_ = 0;
  uint32_t width_ = 0, height_ = 0;
};

}  // namespace facet::samples
