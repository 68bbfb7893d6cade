// Internal: the single immutable block behind facet::Avatar, and the layout of the per-thread
// workspace carved from a caller-owned buffer. Not installed.
#pragma once

#include <cstddef>
#include <cstdint>

#include "facet/avatar.hpp"
#include "row_tree.h"

namespace facet {

// Bytes after the last texel of every image the rigid part samples (reference frames, canvases):
// its AVX-512 kernel loads 128 bytes from a texel (synthesize.cpp, bilinear16_rgb).
constexpr size_t kSamplerPaddingBytes = 128;

struct ViewData {
  Camera camera;
  LayoutInfo layout;
  float capture_yaw_rad = 0;
  const float* layout_vertices = nullptr;     // 2L
  const uint32_t* layout_triangles = nullptr; // 3 * layout.triangle_count
  const uint8_t* triangle_in_view = nullptr;  // M: 1 if the 3-D triangle is textured in this view
  // Per 3-D triangle, the layout texel spans its samples can touch (found at load): rows
  // triangle_span_row0[t] ... + (start[t + 1] - start[t]) - 1, an [x0, x1] pair each in
  // triangle_spans from pair start[t] (x0 > x1: none in that row).
  const uint32_t* triangle_span_start = nullptr;  // M + 1
  const int32_t* triangle_span_row0 = nullptr;    // M
  const int32_t* triangle_spans = nullptr;        // 2 * start[M]
  // M: 1 if the mask is 255 on every texel the triangle's bilinear samples read (its exact
  // footprint, avatar.cpp footprint_opaque), so that its pixels take the blended colour as they are
  // (alpha 255) wherever it is drawn from this view.
  const uint8_t* triangle_opaque = nullptr;
  const uint8_t* mask = nullptr;              // W x H
  const uint8_t* prototypes = nullptr;        // N images of W x H x 3, prototype_stride apart
  size_t prototype_stride = 0;                // >= W * H * 3 + 32 (padded, see avatar.cpp)
  const uint8_t* reference = nullptr;         // ref_w x ref_h x 3
  const uint8_t* background = nullptr;        // ref_w x ref_h x 3, or null (the asset has none)
  uint32_t reference_width_px = 0;
  uint32_t reference_height_px = 0;
};

// A rigid canvas of view b (Avatar::Data::rigid_canvas). `other` is null when no triangle is on it;
// else it is view b's reference size (RGB, padded) and each triangle on it has its texel spans in
// view b's reference frame as the view layouts' triangles have theirs.
struct RigidCanvasData {
  const uint8_t* on = nullptr;          // RT: 1 if the triangle is on the canvas
  const uint8_t* other = nullptr;       // ref_w(b) x ref_h(b) x 3
  const uint32_t* span_start = nullptr; // RT + 1
  const int32_t* span_row0 = nullptr;   // RT
  const int32_t* spans = nullptr;       // 2 * span_start[RT]
};

struct Avatar::Data {
  size_t block_bytes = 0;
  uint32_t mode_count = 0;        // K
  uint32_t prototype_count = 0;   // N
  uint32_t vertex_count = 0;      // L
  uint32_t triangle_count = 0;    // M
  uint32_t rigid_vertex_count = 0;
  uint32_t rigid_triangle_count = 0;
  uint32_t reference_prototype = 0;
  uint32_t class_count = 0;
  uint32_t silence_class = 0;
  uint32_t smoothness_order = 2;
  uint32_t inventory_count = 0;
  uint32_t stripped_count = 0;
  uint32_t folded_count = 0;
  float frame_rate_hz = 25.0f;
  float smoothness = 1.0f;

  const float* mean = nullptr;               // 3L
  const float* scaled_modes = nullptr;       // K x 3L
  const float* eigenvalues = nullptr;        // K
  const uint32_t* triangles = nullptr;       // 3M
  const float* rigid_positions = nullptr;    // 3R
  const uint32_t* rigid_triangles = nullptr; // 3RT
  const float* rigid_uv[2] = {nullptr, nullptr};  // 2R each, normalized
  // RT each: 1 if the rigid triangle faces the view's capture camera (its UVs there show it).
  const uint8_t* rigid_in_view[2] = {nullptr, nullptr};
  // RT each: the view's weight for the rigid triangle, 0..255 (avatar.cpp: 255 unless the asset's
  // background frames show that the triangle lies mostly on the set in that view).
  const uint8_t* rigid_view_weight[2] = {nullptr, nullptr};
  // Per view b, the canvas (found at load, avatar.cpp): the rigid triangles both views texture,
  // the other view's reference frame warped there into view b's, so that a frame whose dominant
  // view is b blends the two once and samples the blend once per pixel.
  RigidCanvasData rigid_canvas[2];
  const float* prototype_coefficients = nullptr;  // N x K
  const float* class_means = nullptr;        // C x D
  const float* class_variances = nullptr;    // C x D
  const float* smoothness_weights = nullptr; // D (1 where the asset gives none)
  const float* shape_precisions = nullptr;   // C x K x K inverse shape covariances, or null (diagonal)
  // The dominance model (all null without one): C x D targets, C x D weights, C x 3 timing.
  const float* dominance_targets = nullptr;
  const float* dominance_weights = nullptr;
  const float* dominance_timing = nullptr;
  // The texture by shape (all null / 0 without one): R x D table rows, K scales, k, blend, and
  // the k-d tree over the rows built at load (row_tree.h).
  const float* shape_texture_table = nullptr;
  const float* shape_texture_scale = nullptr;
  const uint32_t* shape_texture_order = nullptr;
  const RowTreeNode* shape_texture_nodes = nullptr;
  uint32_t shape_texture_rows = 0;
  uint32_t shape_texture_neighbours = 0;
  float shape_texture_blend = 1.0f;
  const char* strings = nullptr;             // NUL-terminated strings
  const uint32_t* class_name_offsets = nullptr;      // C
  // Inventory sorted by symbol (strcmp) and, separately, by symbol without stress marks (case
  // kept) and by that symbol in lower case; equal keys in inventory order.
  const uint32_t* inventory_symbol = nullptr;        // offsets into strings
  const uint32_t* inventory_class = nullptr;
  const uint32_t* stripped_symbol = nullptr;
  const uint32_t* stripped_class = nullptr;
  const uint32_t* folded_symbol = nullptr;
  const uint32_t* folded_class = nullptr;

  ViewData views[kViewCount];
  size_t workspace_bytes = 0;

  // The head's plane of symmetry in model space, mirror_normal . X = mirror_offset (avatar.cpp,
  // found at load from the landmarks' mirror pairs), and the side of it view 1's capture camera
  // lies on (+1 or -1). Frames seen from the other side may be drawn mirrored (EvaluateJob::
  // mirror_far_side). mirror_available false: none found, nothing is mirrored.
  bool mirror_available = false;
  double mirror_normal[3] = {1, 0, 0};
  double mirror_offset = 0;
  double mirror_view1_side = 1;
};

// View 1's camera must lie at least this far from the plane of symmetry (metres) for the far side
// to be defined (Avatar::Data::mirror_available).
constexpr double kMirrorMinCameraOffsetM = 1e-3;

// Largest output frame side (camera width_px / height_px) a job accepts.
constexpr uint32_t kMaxFrameSidePx = 16384;

// The occlusion test's screen grid has at most this many cells per side.
constexpr uint32_t kOcclusionGridSide = 32;
// Its per-triangle and cell-ordered arrays carry this many elements after the last, so that a
// vector kernel may load or store 8 lanes from any position (the lanes past the end masked off).
constexpr uint32_t kOcclusionPadding = 8;
// The occlusion test's per-triangle table (evaluate.cpp), one 4-byte array each.
enum OcclusionArray : uint32_t {
  kCentroidX, kCentroidY, kCentroidInvZ,  // screen centroid and its 1/z
  kBoxX0, kBoxX1, kBoxY0, kBoxY1,         // screen bounding box
  kInvArea,                               // 1 / signed screen area (0: hides nothing)
  kCells,                                 // grid cells its box overlaps, 4 packed bytes (~0: none)
  kCellOf,                                // grid cell of its centroid
  kOcclusionArrayCount
};

// Where each scratch array of a job lives inside the workspace (byte offsets, 64-aligned).
struct WorkspaceLayout {
  size_t model_vertices = 0;    // 3L float
  size_t camera_vertices = 0;   // 3L float
  size_t screen_vertices = 0;   // 2L float
  size_t triangle_front = 0;    // M + kOcclusionPadding uint8
  size_t triangle_depth = 0;    // M float
  size_t triangle_order = 0;    // M uint32
  size_t texture_weights = 0;   // N float
  size_t rigid_camera = 0;      // 3R float
  size_t rigid_screen = 0;      // 2R float
  size_t rigid_depth = 0;       // RT float
  size_t rigid_order = 0;       // RT uint32
  size_t blended[kViewCount] = {0, 0};    // W x H x 3 uint8 per view
  size_t row_spans[kViewCount] = {0, 0};  // 2H int32 per view
  size_t opaque_rows = 0;       // 2 kMaxFrameSidePx int16: per output row, pixels the face covers opaquely
  size_t canvas = 0;            // the larger ref_w x ref_h x 3 of views with a canvas, + kSamplerPaddingBytes (0: none)
  size_t canvas_rows = 0;       // 2 ref_h int32 (the larger of those views)
  size_t accumulator = 0;       // N uint16: the quantized weights of the active prototypes
  size_t blend_rows = 0;        // N pointers: their rows
  size_t active_weights = 0;    // N ActiveWeight
  size_t occlusion_table[kOcclusionArrayCount] = {};  // M + kOcclusionPadding 4-byte values each
  size_t occlusion_cell_start = 0;  // kOcclusionGridSide^2 + 1 uint32
  size_t occlusion_sorted = 0;      // M + kOcclusionPadding uint32: triangles ordered by cell
  size_t occlusion_sorted_xyz[3] = {0, 0, 0};  // M + kOcclusionPadding float each: their centroids
  size_t occlusion_inv_z = 0;       // L float: 1/z of each vertex
  size_t total = 0;
};

WorkspaceLayout workspace_layout(const Avatar::Data& d);

template <class T>
inline T* carve(Span<std::byte> ws, size_t offset) {
  return reinterpret_cast<T*>(ws.data + offset);
}

// Drops stress marks and digits (', ,, ˈ, ˌ, 0-9) and, with fold_case, lower-cases ASCII, into out
// (capacity cap, NUL-terminated). Returns false if it does not fit or nothing is left.
bool normalize_phoneme_key(const char* symbol, char* out, size_t cap, bool fold_case);

}  // namespace facet
