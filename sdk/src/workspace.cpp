// facet::Workspace and the layout of the per-thread scratch memory of the per-frame jobs.
#include "facet/workspace.hpp"

#include <algorithm>
#include <new>

#include "avatar_data.h"

namespace facet {
namespace {
size_t align_up(size_t v, size_t a) { return (v + a - 1) / a * a; }
}  // namespace

// ---- workspace ----
WorkspaceLayout workspace_layout(const Avatar::Data& d) {
  WorkspaceLayout w;
  size_t off = 0;
  auto take = [&off](size_t bytes) {
    off = align_up(off, kWorkspaceAlignment);
    const size_t at = off;
    off += bytes;
    return at;
  };
  const size_t L = d.vertex_count, M = d.triangle_count, R = d.rigid_vertex_count, RT = d.rigid_triangle_count;
  w.model_vertices = take(3 * L * sizeof(float));
  w.camera_vertices = take(3 * L * sizeof(float));
  w.screen_vertices = take(2 * L * sizeof(float));
  w.triangle_front = take(M + kOcclusionPadding);
  w.triangle_depth = take(M * sizeof(float));
  w.triangle_order = take(M * sizeof(uint32_t));
  w.texture_weights = take(d.prototype_count * sizeof(float));
  w.rigid_camera = take(3 * R * sizeof(float));
  w.rigid_screen = take(2 * R * sizeof(float));
  w.rigid_depth = take(RT * sizeof(float));
  w.rigid_order = take(RT * sizeof(uint32_t));
  for (size_t v = 0; v < kViewCount; ++v) {
    const LayoutInfo& l = d.views[v].layout;
    w.blended[v] = take(size_t{l.width_px} * l.height_px * 3);
    w.row_spans[v] = take(2 * size_t{l.height_px} * sizeof(int32_t));
  }
  w.opaque_rows = take(2 * size_t{kMaxFrameSidePx} * sizeof(int16_t));
  size_t canvas_bytes = 0, canvas_rows = 0;
  for (size_t b = 0; b < kViewCount; ++b)
    if (d.rigid_canvas[b].other) {
      const ViewData& v = d.views[b];
      canvas_bytes = std::max(canvas_bytes, size_t{v.reference_width_px} * v.reference_height_px * 3 + kSamplerPaddingBytes);
      canvas_rows = std::max(canvas_rows, size_t{v.reference_height_px});
    }
  if (canvas_bytes) {
    w.canvas = take(canvas_bytes);
    w.canvas_rows = take(2 * canvas_rows * sizeof(int32_t));
  }
  w.accumulator = take(d.prototype_count * sizeof(uint16_t));
  w.blend_rows = take(d.prototype_count * sizeof(const uint8_t*));
  w.active_weights = take(d.prototype_count * 2 * sizeof(uint32_t));
  for (size_t& a : w.occlusion_table) a = take((M + kOcclusionPadding) * sizeof(float));
  w.occlusion_cell_start = take((size_t{kOcclusionGridSide} * kOcclusionGridSide + 1) * sizeof(uint32_t));
  w.occlusion_sorted = take((M + kOcclusionPadding) * sizeof(uint32_t));
  for (size_t& a : w.occlusion_sorted_xyz) a = take((M + kOcclusionPadding) * sizeof(float));
  w.occlusion_inv_z = take(L * sizeof(float));
  w.total = align_up(off, kWorkspaceAlignment);
  return w;
}

Workspace::Workspace(const Avatar& avatar) {
  size_ = avatar.workspace_bytes();
  if (size_) data_ = static_cast<std::byte*>(::operator new(size_, std::align_val_t(kWorkspaceAlignment)));
}
Workspace::~Workspace() {
  if (data_) ::operator delete(static_cast<void*>(data_), std::align_val_t(kWorkspaceAlignment));
}
Workspace::Workspace(Workspace&& o) noexcept : data_(o.data_), size_(o.size_) {
  o.data_ = nullptr;
  o.size_ = 0;
}
Workspace& Workspace::operator=(Workspace&& o) noexcept {
  if (this != &o) {
    if (data_) ::operator delete(static_cast<void*>(data_), std::align_val_t(kWorkspaceAlignment));
    data_ = o.data_;
    size_ = o.size_;
    o.data_ = nullptr;
    o.size_ = 0;
  }
  return *this;
}

}  // namespace facet
