// GLSL 3.30 core sources of facet-view. They reproduce the SDK's CPU synthesizer
// (facet/synthesize.hpp) on the GPU, the way an engine would run a Facet asset:
//  - face.vert: the morph targets (paper eq. 8) evaluated per vertex from the SDK's morph weights,
//    the head pose and the pinhole camera (eq. 12-13), and the per-triangle view weight (eq. 14);
//  - face.frag: the shape-normalized prototypes of each view as a texture array blended by the
//    SDK's texture weights (eq. 15-16 in the shared layout), the two views mixed, the feathered mask
//    as alpha;
//  - rigid.*: the rigid head part from the two reference frames; background.frag: the background
//    frame of the dominant view, nearest-sampled exactly as the CPU scales it.
// Texture coordinates are `noperspective`: the paper's warp is piecewise affine in the image, not
// perspective-correct, and the CPU synthesizer maps each triangle affinely.
#pragma once

namespace facet::samples::shaders {

constexpr int kMaxModes = 128;
constexpr int kMaxPrototypes = 64;

// Shared by the face and rigid vertex shaders: model space -> pixels -> clip space (w = 1, so
// every varying interpolates linearly in the image).
constexpr const char* kProjectGlsl = R"(
uniform mat3 u_rotation;      // model -> camera R of facet::model_to_camera (pose, maybe reflection)
uniform vec3 u_translation;   // its t, metres
uniform vec4 u_intrinsics;    // fx, fy, cx, cy in pixels of the output image
uniform vec2 u_viewport;      // output width, height in pixels
vec4 project(vec3 model) {
  vec3 c = u_rotation * model + u_translation;
  float z = max(c.z, 1e-4);
  vec2 px = vec2(u_intrinsics.x * c.x / z + u_intrinsics.z, u_intrinsics.y * c.y / z + u_intrinsics.w);
  // Pixels have their origin at the top-left corner; clip space y points up.
  vec2 ndc = vec2(2.0 * px.x / u_viewport.x - 1.0, 1.0 - 2.0 * px.y / u_viewport.y);
  return vec4(ndc, 0.0, 1.0);   // no depth test: occlusion is by draw order
}
// The CPU's near plane (1e-4 m): a triangle with a corner at or behind it is not drawn.
bool behind_near(vec3 a, vec3 b, vec3 c) {
  return (u_rotation * a + u_translation).z <= 1e-4 || (u_rotation * b + u_translation).z <= 1e-4 ||
         (u_rotation * c + u_translation).z <= 1e-4;
}
const vec4 kOutside = vec4(2.0, 2.0, 2.0, 1.0);
)";

// The face is drawn unindexed, one GL vertex per triangle corner, each carrying its triangle's
// three vertex indices: like the CPU, a triangle with any corner at or behind the near plane is
// dropped whole (all three corners are sent outside the clip volume on the same side).
constexpr const char* kFaceVertex = R"(
layout(location = 0) in ivec3 a_corners;   // the triangle's three non-rigid vertex indices
layout(location = 4) in int a_corner;      // which of them this GL vertex is (0, 1, 2)
layout(location = 1) in vec2 a_layout0;    // layout pixels of the vertex in view 0
layout(location = 2) in vec2 a_layout1;    // ... in view 1
layout(location = 3) in vec2 a_in_view;    // 1 where the triangle is textured in view 0 / view 1
uniform sampler2D u_morph;                 // RGB32F, L x (K + 1): row 0 the mean, row k + 1 target k
uniform int u_mode_count;
uniform float u_morph_weights[MAX_MODES];
uniform vec2 u_rho;                        // view blend (eq. 14)
uniform vec2 u_layout_size0;
uniform vec2 u_layout_size1;
noperspective out vec2 v_uv0;
noperspective out vec2 v_uv1;
flat out float v_view1;                    // weight of view 1 for this triangle (of 256, as the CPU)
vec3 morphed(int v) {
  vec3 p = texelFetch(u_morph, ivec2(v, 0), 0).xyz;
  for (int k = 0; k < u_mode_count; ++k)
    p += u_morph_weights[k] * texelFetch(u_morph, ivec2(v, k + 1), 0).xyz;
  return p;
}
void main() {
  vec3 p0 = morphed(a_corners.x), p1 = morphed(a_corners.y), p2 = morphed(a_corners.z);
  vec3 p = a_corner == 0 ? p0 : (a_corner == 1 ? p1 : p2);
  gl_Position = behind_near(p0, p1, p2) ? kOutside : project(p);
  v_uv0 = a_layout0 / u_layout_size0;
  v_uv1 = a_layout1 / u_layout_size1;
  // rho restricted to the views that texture the triangle; else any view that does; else the
  // dominant view.
  vec2 r = a_in_view * u_rho;
  if (r.x + r.y <= 0.0) r = a_in_view;
  if (r.x + r.y <= 0.0) r = u_rho.x >= u_rho.y ? vec2(1.0, 0.0) : vec2(0.0, 1.0);
  v_view1 = floor(r.y / (r.x + r.y) * 256.0 + 0.5) / 256.0;
}
)";

constexpr const char* kBlendGlsl = R"(
uniform int u_active_count;                       // prototypes with a non-zero texture weight
uniform int u_active_layer[MAX_PROTOTYPES];
uniform float u_active_weight[MAX_PROTOTYPES];
vec3 blend_prototypes(sampler2DArray prototypes, vec2 uv) {
  vec3 c = vec3(0.0);
  for (int i = 0; i < u_active_count; ++i)
    c += u_active_weight[i] * textureLod(prototypes, vec3(uv, float(u_active_layer[i])), 0.0).rgb;
  return c;
}
)";

constexpr const char* kFaceFragment = R"(
uniform sampler2DArray u_prototypes0;   // layer i = prototype i of view 0 (sRGB-encoded UNORM)
uniform sampler2DArray u_prototypes1;
uniform sampler2D u_mask0;
uniform sampler2D u_mask1;
uniform vec4 u_flat_colour;             // alpha > 0: draw this colour (mesh overlay)
noperspective in vec2 v_uv0;
noperspective in vec2 v_uv1;
flat in float v_view1;
out vec4 o_colour;
void main() {
  if (u_flat_colour.a > 0.0) {
    o_colour = u_flat_colour;
    return;
  }
  vec3 c = vec3(0.0);
  float a = 0.0;
  if (v_view1 < 1.0) {
    c += (1.0 - v_view1) * blend_prototypes(u_prototypes0, v_uv0);
    a += (1.0 - v_view1) * textureLod(u_mask0, v_uv0, 0.0).r;
  }
  if (v_view1 > 0.0) {
    c += v_view1 * blend_prototypes(u_prototypes1, v_uv1);
    a += v_view1 * textureLod(u_mask1, v_uv1, 0.0).r;
  }
  if (a < 0.5 / 255.0) discard;   // outside the mask: leave the rigid part as it is
  o_colour = vec4(c, a);
}
)";

constexpr const char* kRigidVertex = R"(
layout(location = 0) in vec3 a_p0;         // the triangle's three corners, model space, metres
layout(location = 3) in vec3 a_p1;
layout(location = 4) in vec3 a_p2;
layout(location = 5) in float a_corner;    // which of them this GL vertex is (0, 1, 2)
layout(location = 1) in vec2 a_uv0;        // normalized, into view 0's reference frame
layout(location = 2) in vec2 a_uv1;
layout(location = 6) in vec2 a_in_view;    // views 0 and 1: 0 if not textured, else the view weight
noperspective out vec2 v_uv0;
noperspective out vec2 v_uv1;
flat out vec2 v_in_view;
void main() {
  vec3 p = a_corner < 0.5 ? a_p0 : (a_corner < 1.5 ? a_p1 : a_p2);
  gl_Position = behind_near(a_p0, a_p1, a_p2) ? kOutside : project(p);
  v_uv0 = a_uv0;
  v_uv1 = a_uv1;
  v_in_view = a_in_view;
}
)";

constexpr const char* kRigidFragment = R"(
uniform sampler2D u_reference0;
uniform sampler2D u_reference1;
uniform float u_rho1;   // rho[1]
uniform vec4 u_flat_colour;
noperspective in vec2 v_uv0;
noperspective in vec2 v_uv1;
flat in vec2 v_in_view;
out vec4 o_colour;
void main() {
  if (u_flat_colour.a > 0.0) {
    o_colour = u_flat_colour;
    return;
  }
  // As the CPU: rho times the view weights over the views that texture the triangle (both by
  // rho if neither does), view 1's weight quantized to 1/256.
  float r0 = v_in_view.x * (1.0 - u_rho1), r1 = v_in_view.y * u_rho1;
  float w1 = r0 + r1 > 0.0 ? r1 / (r0 + r1) : u_rho1;
  w1 = floor(w1 * 256.0 + 0.5) / 256.0;
  vec3 c = vec3(0.0);
  if (w1 < 1.0) c += (1.0 - w1) * textureLod(u_reference0, v_uv0, 0.0).rgb;
  if (w1 > 0.0) c += w1 * textureLod(u_reference1, v_uv1, 0.0).rgb;
  o_colour = vec4(c, 1.0);
}
)";

constexpr const char* kFullscreenVertex = R"(
void main() {
  vec2 p = vec2(float((gl_VertexID & 1) * 4 - 1), float((gl_VertexID & 2) * 2 - 1));
  gl_Position = vec4(p, 0.0, 1.0);
}
)";

// The CPU scales the reference frame to the output by nearest sampling of pixel centres:
// source = floor((2 x + 1) * ref_width / (2 * out_width)), rows counted from the top.
constexpr const char* kBackgroundFragment = R"(
uniform sampler2D u_background;
uniform ivec2 u_output_size;
out vec4 o_colour;
void main() {
  ivec2 ref = textureSize(u_background, 0);
  int x = int(gl_FragCoord.x);
  int y = u_output_size.y - 1 - int(gl_FragCoord.y);
  ivec2 s = ivec2(((2 * x + 1) * ref.x) / (2 * u_output_size.x), ((2 * y + 1) * ref.y) / (2 * u_output_size.y));
  o_colour = vec4(texelFetch(u_background, s, 0).rgb, 1.0);
}
)";

// Overlays: flat-coloured 2-D geometry in output pixels, and the blended layout of a view.
constexpr const char* kOverlayVertex = R"(
layout(location = 0) in vec2 a_pixel;
layout(location = 1) in vec4 a_colour;
layout(location = 2) in vec2 a_uv;
uniform vec2 u_viewport;
out vec4 v_colour;
out vec2 v_uv;
void main() {
  gl_Position = vec4(2.0 * a_pixel.x / u_viewport.x - 1.0, 1.0 - 2.0 * a_pixel.y / u_viewport.y, 0.0, 1.0);
  v_colour = a_colour;
  v_uv = a_uv;
}
)";

constexpr const char* kOverlayFragment = R"(
uniform int u_layout_view;   // -1: flat colour; 0 / 1: the blended layout of that view
uniform sampler2DArray u_prototypes0;
uniform sampler2DArray u_prototypes1;
uniform sampler2D u_mask0;
uniform sampler2D u_mask1;
in vec4 v_colour;
in vec2 v_uv;
out vec4 o_colour;
void main() {
  if (u_layout_view < 0) {
    o_colour = v_colour;
    return;
  }
  vec3 c = u_layout_view == 0 ? blend_prototypes(u_prototypes0, v_uv) : blend_prototypes(u_prototypes1, v_uv);
  float m = u_layout_view == 0 ? textureLod(u_mask0, v_uv, 0.0).r : textureLod(u_mask1, v_uv, 0.0).r;
  o_colour = vec4(mix(vec3(0.08), c, 0.35 + 0.65 * m), 1.0);
}
)";

}  // namespace facet::samples::shaders
