// AvatarRenderer (avatar_renderer.h): GL resources, the per-frame draw and the overlays.
#include "avatar_renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "shaders.h"

namespace facet::samples {
namespace {

std::string shader_header() {
  return "#version 330 core\n#define MAX_MODES " + std::to_string(shaders::kMaxModes) + "\n#define MAX_PROTOTYPES " +
         std::to_string(shaders::kMaxPrototypes) + "\n";
}

bool compile(GLenum type, const std::string& source, const char* name, GLuint* out, std::string* problem) {
  const GLuint s = glCreateShader(type);
  const char* text = source.c_str();
  glShaderSource(s, 1, &text, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096] = {0};
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    *problem = std::string("the ") + name + " shader does not compile:\n" + log;
    glDeleteShader(s);
    return false;
  }
  *out = s;
  return true;
}

bool link(const std::string& vs, const std::string& fs, const char* name, GLuint* out, std::string* problem) {
  GLuint v = 0, f = 0;
  if (!compile(GL_VERTEX_SHADER, vs, name, &v, problem)) return false;
  if (!compile(GL_FRAGMENT_SHADER, fs, name, &f, problem)) {
    glDeleteShader(v);
    return false;
  }
  const GLuint p = glCreateProgram();
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096] = {0};
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    *problem = std::string("the ") + name + " program does not link:\n" + log;
    glDeleteProgram(p);
    return false;
  }
  *out = p;
  return true;
}

// Texture units, bound once at init and shared by every program.
enum Unit : int {
  kUnitMorph = 0, kUnitPrototypes0, kUnitPrototypes1, kUnitMask0, kUnitMask1, kUnitReference0, kUnitReference1,
  kUnitBackground0, kUnitBackground1
};

GLuint make_texture(GLenum target) {
  GLuint t = 0;
  glGenTextures(1, &t);
  glBindTexture(target, t);
  glTexParameteri(target, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(target, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(target, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(target, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTexParameteri(target, GL_TEXTURE_MAX_LEVEL, 0);
  return t;
}

struct OverlayVertex {
  float x, y;
  float r, g, b, a;
  float u, v;
};

void push_quad(std::vector<OverlayVertex>* out, float x0, float y0, float x1, float y1, const float c[4], float u0 = 0,
               float v0 = 0, float u1 = 0, float v1 = 0) {
  const OverlayVertex a{x0, y0, c[0], c[1], c[2], c[3], u0, v0}, b{x1, y0, c[0], c[1], c[2], c[3], u1, v0};
  const OverlayVertex d{x0, y1, c[0], c[1], c[2], c[3], u0, v1}, e{x1, y1, c[0], c[1], c[2], c[3], u1, v1};
  out->insert(out->end(), {a, b, e, a, e, d});
}

void push_line(std::vector<OverlayVertex>* out, float x0, float y0, float x1, float y1, const float c[4]) {
  out->push_back({x0, y0, c[0], c[1], c[2], c[3], 0, 0});
  out->push_back({x1, y1, c[0], c[1], c[2], c[3], 0, 0});
}

}  // namespace

int AvatarRenderer::Program::loc(const char* name) const { return glGetUniformLocation(id, name); }

AvatarRenderer::~AvatarRenderer() {
  if (!avatar_) return;
  for (const Program* p : {&face_, &rigid_, &background_, &overlay_})
    if (p->id) glDeleteProgram(p->id);
  const GLuint textures[] = {tex_morph_, tex_prototypes_[0], tex_prototypes_[1], tex_mask_[0],
                             tex_mask_[1], tex_reference_[0], tex_reference_[1], tex_background_[0],
                             tex_background_[1]};
  glDeleteTextures(9, textures);
  const GLuint buffers[] = {vbo_face_, ibo_face_, vbo_rigid_, ibo_rigid_, vbo_overlay_};
  glDeleteBuffers(5, buffers);
  const GLuint arrays[] = {vao_face_, vao_rigid_, vao_empty_, vao_overlay_};
  glDeleteVertexArrays(4, arrays);
  if (fbo_) glDeleteFramebuffers(1, &fbo_);
  if (rb_colour_) glDeleteRenderbuffers(1, &rb_colour_);
}

bool AvatarRenderer::build_programs(std::string* problem) {
  const std::string h = shader_header();
  if (!link(h + shaders::kProjectGlsl + shaders::kFaceVertex, h + shaders::kBlendGlsl + shaders::kFaceFragment,
            "face", &face_.id, problem))
    return false;
  if (!link(h + shaders::kProjectGlsl + shaders::kRigidVertex, h + shaders::kRigidFragment, "rigid", &rigid_.id,
            problem))
    return false;
  if (!link(h + shaders::kFullscreenVertex, h + shaders::kBackgroundFragment, "background", &background_.id, problem))
    return false;
  if (!link(h + shaders::kOverlayVertex, h + shaders::kBlendGlsl + shaders::kOverlayFragment, "overlay",
            &overlay_.id, problem))
    return false;
  auto samplers = [](const Program& p) {
    glUseProgram(p.id);
    glUniform1i(p.loc("u_morph"), kUnitMorph);
    glUniform1i(p.loc("u_prototypes0"), kUnitPrototypes0);
    glUniform1i(p.loc("u_prototypes1"), kUnitPrototypes1);
    glUniform1i(p.loc("u_mask0"), kUnitMask0);
    glUniform1i(p.loc("u_mask1"), kUnitMask1);
    glUniform1i(p.loc("u_reference0"), kUnitReference0);
    glUniform1i(p.loc("u_reference1"), kUnitReference1);
  };
  for (const Program* p : {&face_, &rigid_, &background_, &overlay_}) samplers(*p);
  glUseProgram(0);
  return true;
}

void AvatarRenderer::upload_textures() {
  const Avatar& a = *avatar_;
  const uint32_t L = a.vertex_count(), K = a.shape_mode_count(), N = a.prototype_count();
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);

  // Morph targets: row 0 the mean shape, row k + 1 the glTF POSITION target k (metres per s.d.).
  std::vector<float> morph(size_t{3} * L * (K + 1));
  const Span<const float> mean = a.mean_shape(), modes = a.scaled_modes();
  std::copy(mean.data, mean.data + mean.size, morph.begin());
  std::copy(modes.data, modes.data + modes.size, morph.begin() + 3 * L);
  glActiveTexture(GL_TEXTURE0 + kUnitMorph);
  tex_morph_ = make_texture(GL_TEXTURE_2D);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB32F, static_cast<GLsizei>(L), static_cast<GLsizei>(K + 1), 0, GL_RGB, GL_FLOAT,
               morph.data());

  for (uint32_t v = 0; v < kViewCount; ++v) {
    const LayoutInfo lay = a.layout(v);
    // The prototype layouts of the view as one texture array, layer i = prototype i. UNORM, not
    // SRGB: the asset blends sRGB-encoded values (decision 3), exactly what the CPU does.
    glActiveTexture(GL_TEXTURE0 + kUnitPrototypes0 + v);
    tex_prototypes_[v] = make_texture(GL_TEXTURE_2D_ARRAY);
    glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_RGB8, static_cast<GLsizei>(lay.width_px),
                 static_cast<GLsizei>(lay.height_px), static_cast<GLsizei>(N), 0, GL_RGB, GL_UNSIGNED_BYTE, nullptr);
    for (uint32_t i = 0; i < N; ++i) {
      const ImageView img = a.prototype_image(v, i);
      glTexSubImage3D(GL_TEXTURE_2D_ARRAY, 0, 0, 0, static_cast<GLint>(i), static_cast<GLsizei>(img.width_px),
                      static_cast<GLsizei>(img.height_px), 1, GL_RGB, GL_UNSIGNED_BYTE, img.pixels);
    }
    const ImageView mask = a.mask_image(v);
    glActiveTexture(GL_TEXTURE0 + kUnitMask0 + v);
    tex_mask_[v] = make_texture(GL_TEXTURE_2D);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, static_cast<GLsizei>(mask.width_px), static_cast<GLsizei>(mask.height_px), 0,
                 GL_RED, GL_UNSIGNED_BYTE, mask.pixels);
    const ImageView ref = a.reference_frame(v);
    glActiveTexture(GL_TEXTURE0 + kUnitReference0 + v);
    tex_reference_[v] = make_texture(GL_TEXTURE_2D);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, static_cast<GLsizei>(ref.width_px), static_cast<GLsizei>(ref.height_px), 0,
                 GL_RGB, GL_UNSIGNED_BYTE, ref.pixels);
    // The background (the set without the subject where the asset has it, else the same frame).
    const ImageView bg = a.background_frame(v);
    glActiveTexture(GL_TEXTURE0 + kUnitBackground0 + v);
    tex_background_[v] = make_texture(GL_TEXTURE_2D);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, static_cast<GLsizei>(bg.width_px), static_cast<GLsizei>(bg.height_px), 0,
                 GL_RGB, GL_UNSIGNED_BYTE, bg.pixels);
  }
  glActiveTexture(GL_TEXTURE0);
}

void AvatarRenderer::build_meshes(Span<const float> rigid_uv0, Span<const float> rigid_uv1) {
  const Avatar& a = *avatar_;
  const uint32_t M = a.triangle_count();
  const Span<const uint32_t> tris = a.triangles();

  // Which 3-D triangles each view textures: the view's layout triangles, any index rotation.
  std::vector<uint8_t> in_view[kViewCount];
  for (uint32_t v = 0; v < kViewCount; ++v) {
    std::vector<std::array<uint32_t, 3>> keys;
    const Span<const uint32_t> lt = a.layout_triangles(v);
    for (size_t t = 0; t + 2 < lt.size; t += 3) {
      std::array<uint32_t, 3> k = {lt[t], lt[t + 1], lt[t + 2]};
      std::sort(k.begin(), k.end());
      keys.push_back(k);
    }
    std::sort(keys.begin(), keys.end());
    in_view[v].assign(M, 0);
    for (uint32_t t = 0; t < M; ++t) {
      std::array<uint32_t, 3> k = {tris[3 * t], tris[3 * t + 1], tris[3 * t + 2]};
      std::sort(k.begin(), k.end());
      in_view[v][t] = std::binary_search(keys.begin(), keys.end(), k) ? 1 : 0;
    }
  }

  // The face, one GL vertex per triangle corner: the view flags are per triangle.
  struct FaceVertex {
    int32_t corners[3];
    int32_t corner;
    float layout0[2], layout1[2], in_view[2];
  };
  std::vector<FaceVertex> face;
  face.reserve(size_t{3} * M);
  const Span<const float> lv0 = a.layout_vertices(0), lv1 = a.layout_vertices(1);
  for (uint32_t t = 0; t < M; ++t)
    for (int c = 0; c < 3; ++c) {
      const uint32_t i = tris[3 * t + c];
      face.push_back({{static_cast<int32_t>(tris[3 * t]), static_cast<int32_t>(tris[3 * t + 1]),
                       static_cast<int32_t>(tris[3 * t + 2])},
                      c,
                      {lv0[2 * i], lv0[2 * i + 1]},
                      {lv1[2 * i], lv1[2 * i + 1]},
                      {static_cast<float>(in_view[0][t]), static_cast<float>(in_view[1][t])}});
    }
  face_vertex_count_ = static_cast<uint32_t>(face.size());
  glGenVertexArrays(1, &vao_face_);
  glBindVertexArray(vao_face_);
  glGenBuffers(1, &vbo_face_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_face_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(face.size() * sizeof(FaceVertex)), face.data(), GL_STATIC_DRAW);
  const GLsizei fs = sizeof(FaceVertex);
  glEnableVertexAttribArray(0);
  glVertexAttribIPointer(0, 3, GL_INT, fs, reinterpret_cast<void*>(offsetof(FaceVertex, corners)));
  glEnableVertexAttribArray(4);
  glVertexAttribIPointer(4, 1, GL_INT, fs, reinterpret_cast<void*>(offsetof(FaceVertex, corner)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, fs, reinterpret_cast<void*>(offsetof(FaceVertex, layout0)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, fs, reinterpret_cast<void*>(offsetof(FaceVertex, layout1)));
  glEnableVertexAttribArray(3);
  glVertexAttribPointer(3, 2, GL_FLOAT, GL_FALSE, fs, reinterpret_cast<void*>(offsetof(FaceVertex, in_view)));
  glGenBuffers(1, &ibo_face_);  // the per-frame back-to-front order (sort_back_to_front)
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo_face_);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(face.size() * sizeof(uint32_t)), nullptr, GL_STREAM_DRAW);

  // The rigid part, unindexed like the face: per corner the triangle's three model-space
  // positions (for the near-plane test), the corner number and its UVs into both reference frames.
  const Span<const float> rp = a.rigid_positions();
  const Span<const uint32_t> rt = a.rigid_triangles();
  const Span<const uint8_t> rin0 = a.rigid_triangle_in_view(0), rin1 = a.rigid_triangle_in_view(1);
  const Span<const uint8_t> rw0 = a.rigid_triangle_view_weight(0), rw1 = a.rigid_triangle_view_weight(1);
  // Each view's weight for triangle k: 0 where the view does not texture it, else its
  // Avatar::rigid_triangle_view_weight (the shader takes rho times these, as the CPU does).
  const auto view_weight = [](Span<const uint8_t> in, Span<const uint8_t> w, size_t k) {
    if (k >= in.size) return 1.0f;
    return in[k] ? w[k] * (1.0f / 255.0f) : 0.0f;
  };
  std::vector<float> rigid;
  rigid.reserve(rt.size * 16);
  for (size_t t = 0; t + 2 < rt.size; t += 3)
    for (int c = 0; c < 3; ++c) {
      for (int k = 0; k < 3; ++k)
        for (int d = 0; d < 3; ++d) rigid.push_back(rp[3 * size_t{rt[t + k]} + d]);
      const size_t i = rt[t + c];
      const float in0 = view_weight(rin0, rw0, t / 3), in1 = view_weight(rin1, rw1, t / 3);
      rigid.insert(rigid.end(), {static_cast<float>(c), rigid_uv0[2 * i], rigid_uv0[2 * i + 1], rigid_uv1[2 * i],
                                 rigid_uv1[2 * i + 1], in0, in1});
    }
  rigid_vertex_count_ = static_cast<uint32_t>(rigid.size() / 16);
  glGenVertexArrays(1, &vao_rigid_);
  glBindVertexArray(vao_rigid_);
  glGenBuffers(1, &vbo_rigid_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_rigid_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(rigid.size() * sizeof(float)), rigid.data(), GL_STATIC_DRAW);
  const GLsizei rs = 16 * sizeof(float);
  auto attrib = [rs](GLuint loc, GLint n, size_t offset_floats) {
    glEnableVertexAttribArray(loc);
    glVertexAttribPointer(loc, n, GL_FLOAT, GL_FALSE, rs, reinterpret_cast<void*>(offset_floats * sizeof(float)));
  };
  attrib(0, 3, 0);
  attrib(3, 3, 3);
  attrib(4, 3, 6);
  attrib(5, 1, 9);
  attrib(1, 2, 10);
  attrib(2, 2, 12);
  attrib(6, 2, 14);
  glGenBuffers(1, &ibo_rigid_);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo_rigid_);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(size_t{rigid_vertex_count_} * sizeof(uint32_t)), nullptr,
               GL_STREAM_DRAW);
  glBindVertexArray(0);
  glGenVertexArrays(1, &vao_empty_);
  glGenVertexArrays(1, &vao_overlay_);
  glBindVertexArray(vao_overlay_);
  glGenBuffers(1, &vbo_overlay_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_overlay_);
  const GLsizei os = sizeof(OverlayVertex);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, os, reinterpret_cast<void*>(offsetof(OverlayVertex, x)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, os, reinterpret_cast<void*>(offsetof(OverlayVertex, r)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, os, reinterpret_cast<void*>(offsetof(OverlayVertex, u)));
  glBindVertexArray(0);
}

bool AvatarRenderer::init(const Avatar& avatar, Span<const float> rigid_uv0, Span<const float> rigid_uv1,
                          std::string* problem) {
  if (!avatar.loaded()) {
    *problem = "the avatar is not loaded";
    return false;
  }
  const size_t uv_size = size_t{2} * avatar.rigid_vertex_count();
  if (rigid_uv0.size != uv_size || rigid_uv1.size != uv_size) {
    *problem = "the rigid part's texture coordinates do not match its " + std::to_string(avatar.rigid_vertex_count()) +
               " vertices";
    return false;
  }
  if (avatar.shape_mode_count() > static_cast<uint32_t>(shaders::kMaxModes)) {
    *problem = "the avatar has " + std::to_string(avatar.shape_mode_count()) + " shape modes; facet-view handles up to " +
               std::to_string(shaders::kMaxModes);
    return false;
  }
  if (avatar.prototype_count() > static_cast<uint32_t>(shaders::kMaxPrototypes)) {
    *problem = "the avatar has " + std::to_string(avatar.prototype_count()) +
               " prototypes; facet-view handles up to " + std::to_string(shaders::kMaxPrototypes);
    return false;
  }
  GLint max_size = 0, max_layers = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &max_layers);
  if (avatar.vertex_count() > static_cast<uint32_t>(max_size) ||
      avatar.prototype_count() > static_cast<uint32_t>(max_layers)) {
    *problem = "the GL limits (texture size " + std::to_string(max_size) + ", array layers " +
               std::to_string(max_layers) + ") are too small for this avatar";
    return false;
  }
  avatar_ = &avatar;
  workspace_ = Workspace(avatar);
  weights_.morph.assign(avatar.shape_mode_count(), 0.0f);
  weights_.texture.assign(avatar.prototype_count(), 0.0f);
  screen_.assign(size_t{2} * avatar.vertex_count(), 0.0f);
  camera_.assign(size_t{3} * avatar.vertex_count(), 0.0f);
  face_depth_.assign(avatar.triangle_count(), 0.0f);
  face_order_.assign(avatar.triangle_count(), 0);
  rigid_depth_.assign(avatar.rigid_triangle_count(), 0.0f);
  rigid_order_.assign(avatar.rigid_triangle_count(), 0);
  if (!build_programs(problem)) return false;
  upload_textures();
  build_meshes(rigid_uv0, rigid_uv1);
  const GLenum err = glGetError();
  if (err != GL_NO_ERROR) {
    *problem = "OpenGL error " + std::to_string(err) + " while uploading the avatar";
    return false;
  }
  return true;
}

bool AvatarRenderer::ensure_target(uint32_t w, uint32_t h, std::string* problem) {
  if (fbo_ && w == width_ && h == height_) return true;
  // Colour only: occlusion is by draw order (painter's algorithm), as on the CPU.
  if (!fbo_) {
    glGenFramebuffers(1, &fbo_);
    glGenRenderbuffers(1, &rb_colour_);
  }
  glBindRenderbuffer(GL_RENDERBUFFER, rb_colour_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, static_cast<GLsizei>(w), static_cast<GLsizei>(h));
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_colour_);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    *problem = "the offscreen framebuffer (" + std::to_string(w) + "x" + std::to_string(h) + ") is incomplete";
    return false;
  }
  width_ = w;
  height_ = h;
  return true;
}

void AvatarRenderer::set_camera_uniforms(const Program& p, const FrameInput& f, const float Af[9]) const {
  const Camera& c = f.camera;
  glUniformMatrix3fv(p.loc("u_rotation"), 1, GL_TRUE, Af);  // row-major
  glUniform3f(p.loc("u_translation"), translation_[0], translation_[1], translation_[2]);
  glUniform4f(p.loc("u_intrinsics"), static_cast<float>(c.fx_px), static_cast<float>(c.fy_px),
              static_cast<float>(c.cx_px), static_cast<float>(c.cy_px));
  glUniform2f(p.loc("u_viewport"), static_cast<float>(c.width_px), static_cast<float>(c.height_px));
}

void AvatarRenderer::sort_back_to_front(const float Af[9]) {
  const Avatar& a = *avatar_;
  // Face: centroid depth of each 3-D triangle from the SDK's camera-space vertices.
  const Span<const uint32_t> tris = a.triangles();
  const uint32_t M = a.triangle_count();
  for (uint32_t t = 0; t < M; ++t)
    face_depth_[t] = (camera_[3 * tris[3 * t] + 2] + camera_[3 * tris[3 * t + 1] + 2] + camera_[3 * tris[3 * t + 2] + 2]) *
                     (1.0f / 3.0f);
  for (uint32_t t = 0; t < M; ++t) face_order_[t] = t;
  const float* fd = face_depth_.data();
  std::sort(face_order_.begin(), face_order_.end(), [fd](uint32_t x, uint32_t y) { return fd[x] > fd[y]; });
  index_scratch_.resize(size_t{3} * M);
  for (uint32_t k = 0; k < M; ++k)
    for (uint32_t c = 0; c < 3; ++c) index_scratch_[3 * k + c] = 3 * face_order_[k] + c;
  glBindVertexArray(vao_face_);  // the element buffer binding belongs to the vertex array
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo_face_);
  glBufferSubData(GL_ELEMENT_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(index_scratch_.size() * sizeof(uint32_t)),
                  index_scratch_.data());

  // Rigid part: camera z of its (static) model-space vertices, the same float arithmetic as the
  // SDK (Xc = (R P) X + t).
  const Span<const float> rp = a.rigid_positions();
  const Span<const uint32_t> rt = a.rigid_triangles();
  const uint32_t RT = a.rigid_triangle_count();
  const float tz = translation_[2];
  auto z = [&](uint32_t i) { return Af[6] * rp[3 * i] + Af[7] * rp[3 * i + 1] + Af[8] * rp[3 * i + 2] + tz; };
  for (uint32_t t = 0; t < RT; ++t) rigid_depth_[t] = z(rt[3 * t]) + z(rt[3 * t + 1]) + z(rt[3 * t + 2]);
  for (uint32_t t = 0; t < RT; ++t) rigid_order_[t] = t;
  const float* rd = rigid_depth_.data();
  std::sort(rigid_order_.begin(), rigid_order_.end(), [rd](uint32_t x, uint32_t y) { return rd[x] > rd[y]; });
  index_scratch_.resize(size_t{3} * RT);
  for (uint32_t k = 0; k < RT; ++k)
    for (uint32_t c = 0; c < 3; ++c) index_scratch_[3 * k + c] = 3 * rigid_order_[k] + c;
  glBindVertexArray(vao_rigid_);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo_rigid_);
  glBufferSubData(GL_ELEMENT_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(index_scratch_.size() * sizeof(uint32_t)),
                  index_scratch_.data());
  glBindVertexArray(0);
}

void AvatarRenderer::set_blend_uniforms(const Program& p) const {
  int layers[shaders::kMaxPrototypes];
  float w[shaders::kMaxPrototypes];
  int n = 0;
  for (size_t i = 0; i < weights_.texture.size(); ++i)
    if (weights_.texture[i] > 0.0f) layers[n] = static_cast<int>(i), w[n++] = weights_.texture[i];
  glUniform1i(p.loc("u_active_count"), n);
  if (n) {
    glUniform1iv(p.loc("u_active_layer"), n, layers);
    glUniform1fv(p.loc("u_active_weight"), n, w);
  }
}

bool AvatarRenderer::render(const FrameInput& f, const Overlays& overlays, std::string* problem) {
  const Avatar& a = *avatar_;
  // The SDK evaluates the frame: morph weights, texture weights (clamped, renormalized), rho.
  EvaluateJob job;
  job.avatar = &a;
  job.shape = f.shape;
  job.texture = f.texture;
  job.pose = f.pose;
  job.camera = f.camera;
  job.workspace = workspace_.bytes();
  job.morph_weights = weights_.morph;
  job.texture_weights = weights_.texture;
  job.screen_vertices = screen_;
  job.camera_vertices = camera_;
  job.view_blend = &weights_.blend;
  job.mirror_far_side = f.mirror_far_side;
  if (job.Run() != Status::kOk) {
    *problem = std::string("evaluating the frame failed: ") + job.error;
    return false;
  }
  if (!ensure_target(f.camera.width_px, f.camera.height_px, problem)) return false;
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glViewport(0, 0, static_cast<GLsizei>(width_), static_cast<GLsizei>(height_));
  glDisable(GL_BLEND);
  glDisable(GL_DEPTH_TEST);  // never enabled: painter's order
  glDisable(GL_CULL_FACE);
  glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  const float* rho = weights_.blend.rho;

  // Background: the background frame (else the reference frame) of the view nearer the camera
  // itself (ViewBlend::background_view), as the SDK draws it.
  glUseProgram(background_.id);
  glUniform1i(background_.loc("u_background"), weights_.blend.background_view ? kUnitBackground1 : kUnitBackground0);
  glUniform2i(background_.loc("u_output_size"), static_cast<GLint>(width_), static_cast<GLint>(height_));
  glBindVertexArray(vao_empty_);
  glDrawArrays(GL_TRIANGLES, 0, 3);

  // Model -> camera map R_cam * P(pose) (the reflection about the plane of symmetry folded in for a
  // mirrored frame), in double then float, as the SDK computes it.
  double A[9], tv[3];
  const bool mirrored = model_to_camera(a, f.camera, f.pose, f.mirror_far_side, A, tv);
  float Af[9];
  for (int i = 0; i < 9; ++i) Af[i] = static_cast<float>(A[i]);
  for (int i = 0; i < 3; ++i) translation_[i] = static_cast<float>(tv[i]);
  glBindVertexArray(0);
  sort_back_to_front(Af);

  // Front faces: glTF counter-clockwise; the pixel -> clip mapping flips y twice (camera y down,
  // clip y up), so they stay counter-clockwise in clip space; a mirrored frame's reflection turns
  // them clockwise. Occlusion: painter's order, far to near (sorted above), as the CPU
  // synthesizer paints; no depth buffer.
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glFrontFace(mirrored ? GL_CW : GL_CCW);
  if (rigid_vertex_count_) {
    glUseProgram(rigid_.id);
    set_camera_uniforms(rigid_, f, Af);
    glUniform1f(rigid_.loc("u_rho1"), rho[1]);
    glUniform4f(rigid_.loc("u_flat_colour"), 0, 0, 0, 0);
    glBindVertexArray(vao_rigid_);
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(rigid_vertex_count_), GL_UNSIGNED_INT, nullptr);
  }

  // The non-rigid face over the rigid part (as the CPU composites it), the mask as alpha.
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE);
  glUseProgram(face_.id);
  set_camera_uniforms(face_, f, Af);
  set_blend_uniforms(face_);
  glUniform1i(face_.loc("u_mode_count"), static_cast<GLint>(weights_.morph.size()));
  if (!weights_.morph.empty())
    glUniform1fv(face_.loc("u_morph_weights"), static_cast<GLsizei>(weights_.morph.size()), weights_.morph.data());
  glUniform2f(face_.loc("u_rho"), rho[0], rho[1]);
  const LayoutInfo l0 = a.layout(0), l1 = a.layout(1);
  glUniform2f(face_.loc("u_layout_size0"), static_cast<float>(l0.width_px), static_cast<float>(l0.height_px));
  glUniform2f(face_.loc("u_layout_size1"), static_cast<float>(l1.width_px), static_cast<float>(l1.height_px));
  glUniform4f(face_.loc("u_flat_colour"), 0, 0, 0, 0);
  glBindVertexArray(vao_face_);
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(face_vertex_count_), GL_UNSIGNED_INT, nullptr);

  if (overlays.wireframe) {
    glDisable(GL_BLEND);
    glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
    if (rigid_vertex_count_) {
      glUseProgram(rigid_.id);
      glUniform4f(rigid_.loc("u_flat_colour"), 0.55f, 0.55f, 0.6f, 1.0f);
      glBindVertexArray(vao_rigid_);
      glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(rigid_vertex_count_), GL_UNSIGNED_INT, nullptr);
    }
    glUseProgram(face_.id);
    glUniform4f(face_.loc("u_flat_colour"), 0.2f, 1.0f, 0.35f, 1.0f);
    glBindVertexArray(vao_face_);
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(face_vertex_count_), GL_UNSIGNED_INT, nullptr);
    glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  }
  glDisable(GL_CULL_FACE);
  if (overlays.layouts || overlays.weights) draw_overlays(f, overlays);
  glBindVertexArray(0);
  glUseProgram(0);
  const GLenum err = glGetError();
  if (err != GL_NO_ERROR) {
    *problem = "OpenGL error " + std::to_string(err) + " while drawing";
    return false;
  }
  return true;
}

void AvatarRenderer::draw_overlays(const FrameInput& f, const Overlays& o) {
  (void)f;
  const Avatar& a = *avatar_;
  const float W = static_cast<float>(width_), H = static_cast<float>(height_);
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE);
  glUseProgram(overlay_.id);
  glUniform2f(overlay_.loc("u_viewport"), W, H);
  set_blend_uniforms(overlay_);
  glBindVertexArray(vao_overlay_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_overlay_);
  auto draw = [&](const std::vector<OverlayVertex>& v, GLenum mode, int layout_view) {
    if (v.empty()) return;
    glUniform1i(overlay_.loc("u_layout_view"), layout_view);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(OverlayVertex)), v.data(), GL_STREAM_DRAW);
    glDrawArrays(mode, 0, static_cast<GLsizei>(v.size()));
  };
  const float white[4] = {1, 1, 1, 1}, mesh[4] = {0.2f, 1.0f, 0.35f, 0.35f}, panel[4] = {0, 0, 0, 0.55f};
  std::vector<OverlayVertex> tris, lines;

  // Top: the view blend rho (blue view 0, red view 1), then the weights strip; the layouts
  // stacked on the left below it. The mouth, low in the picture, stays clear.
  const float strip_h = std::max(24.0f, std::floor(H / 7.0f));
  const float strip_y0 = 14.0f, strip_y1 = strip_y0 + strip_h;
  if (o.weights) {
    tris.clear();
    const float rho1 = weights_.blend.rho[1];
    const float v0c[4] = {0.35f, 0.6f, 1.0f, 0.95f}, v1c[4] = {1.0f, 0.45f, 0.3f, 0.95f};
    push_quad(&tris, 4.0f, 4.0f, W - 4.0f, 11.0f, panel);
    const float split = 5.0f + (W - 10.0f) * (1.0f - rho1);
    push_quad(&tris, 5.0f, 5.0f, split, 10.0f, v0c);
    push_quad(&tris, split, 5.0f, W - 5.0f, 10.0f, v1c);
    // Morph weights (signed, full scale +-2 s.d.) on the left, texture weights (full scale = the
    // largest) on the right.
    const float y0 = strip_y0, y1 = strip_y1, mid = 0.5f * (y0 + y1), half = 0.5f * (y1 - y0) - 2.0f;
    push_quad(&tris, 4.0f, y0, W - 4.0f, y1, panel);
    const size_t K = weights_.morph.size(), N = weights_.texture.size();
    const float left_w = 0.4f * (W - 12.0f), right_x = 8.0f + left_w, right_w = W - 4.0f - right_x;
    const float zero[4] = {0.7f, 0.7f, 0.7f, 0.9f};
    push_quad(&tris, 6.0f, mid - 0.5f, 6.0f + left_w, mid + 0.5f, zero);
    for (size_t k = 0; k < K; ++k) {
      const float bw = left_w / static_cast<float>(K), x = 6.0f + bw * static_cast<float>(k);
      const float sv = std::clamp(weights_.morph[k] / 2.0f, -1.0f, 1.0f);
      push_quad(&tris, x + 1.0f, sv > 0 ? mid - sv * half : mid, x + bw - 1.0f, sv > 0 ? mid : mid - sv * half,
                sv > 0 ? v0c : v1c);
    }
    float wmax = 1e-6f;
    for (float w : weights_.texture) wmax = std::max(wmax, w);
    const float tc[4] = {1.0f, 0.85f, 0.25f, 0.95f};
    for (size_t i = 0; i < N; ++i) {
      const float bw = right_w / static_cast<float>(N), x = right_x + bw * static_cast<float>(i);
      const float hgt = std::max(1.0f, (y1 - y0 - 4.0f) * weights_.texture[i] / wmax);
      push_quad(&tris, x + 0.5f, y1 - 2.0f - hgt, x + bw - 0.5f, y1 - 2.0f, tc);
    }
    draw(tris, GL_TRIANGLES, -1);
  }
  if (o.layouts) {
    // Both views' blended layouts, each a quarter of the width, with their 2-D meshes.
    float y = (o.weights ? strip_y1 : 0.0f) + 4.0f;
    for (uint32_t v = 0; v < kViewCount; ++v) {
      const LayoutInfo lay = a.layout(v);
      const float pw = std::floor(W / 4.0f), sc = pw / static_cast<float>(lay.width_px);
      const float ph = std::floor(static_cast<float>(lay.height_px) * sc);
      tris.clear();
      lines.clear();
      push_quad(&tris, 4.0f, y, 4.0f + pw, y + ph, white, 0, 0, 1, 1);
      draw(tris, GL_TRIANGLES, static_cast<int>(v));
      const Span<const float> lv = a.layout_vertices(v);
      const Span<const uint32_t> lt = a.layout_triangles(v);
      for (size_t t = 0; t + 2 < lt.size; t += 3)
        for (int e = 0; e < 3; ++e) {
          const uint32_t i = lt[t + e], j = lt[t + (e + 1) % 3];
          push_line(&lines, 4.0f + lv[2 * i] * sc, y + lv[2 * i + 1] * sc, 4.0f + lv[2 * j] * sc, y + lv[2 * j + 1] * sc,
                    mesh);
        }
      const float border[4] = {1, 1, 1, 0.8f};
      push_line(&lines, 4.0f, y, 4.0f + pw, y, border);
      push_line(&lines, 4.0f + pw, y, 4.0f + pw, y + ph, border);
      push_line(&lines, 4.0f + pw, y + ph, 4.0f, y + ph, border);
      push_line(&lines, 4.0f, y + ph, 4.0f, y, border);
      draw(lines, GL_LINES, -1);
      y += ph + 4.0f;
    }
  }
  glDisable(GL_BLEND);
}

void AvatarRenderer::present(int fb_w, int fb_h) const {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  glViewport(0, 0, fb_w, fb_h);
  glClearColor(0, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  // Letterbox: keep the camera's aspect ratio.
  const double s = std::min(static_cast<double>(fb_w) / width_, static_cast<double>(fb_h) / height_);
  const int w = static_cast<int>(width_ * s), h = static_cast<int>(height_ * s);
  const int x = (fb_w - w) / 2, y = (fb_h - h) / 2;
  glBlitFramebuffer(0, 0, static_cast<GLint>(width_), static_cast<GLint>(height_), x, y, x + w, y + h,
                    GL_COLOR_BUFFER_BIT, GL_LINEAR);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void AvatarRenderer::read_rgb(std::vector<uint8_t>* rgb) const {
  std::vector<uint8_t> rgba(size_t{4} * width_ * height_);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, static_cast<GLsizei>(width_), static_cast<GLsizei>(height_), GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  rgb->resize(size_t{3} * width_ * height_);
  for (uint32_t y = 0; y < height_; ++y) {  // GL rows go bottom-up
    const uint8_t* src = rgba.data() + size_t{4} * width_ * (height_ - 1 - y);
    uint8_t* dst = rgb->data() + size_t{3} * width_ * y;
    for (uint32_t x = 0; x < width_; ++x) std::memcpy(dst + 3 * x, src + 4 * x, 3);
  }
}

void AvatarRenderer::finish() const { glFinish(); }

}  // namespace facet::samples
