// facet/avatar.hpp — the runtime form of a Facet talking-head asset: compact, immutable, one
// allocation.
//
// An Avatar is built once from a FACET_talking_head .glb (bytes or file) or from an in-memory
// format::Asset; building validates the asset (format::validate) and refuses invalid ones with the
// validator's messages, then decodes every prototype image, the masks and the reference frames into
// a single block. After that nothing in it changes: any number of threads may evaluate and
// synthesize frames from one Avatar concurrently, each with its own workspace (see
// facet/workspace.hpp). Avatars are movable, not copyable; share one with `const Avatar&` or wrap
// it in a std::shared_ptr<const Avatar>.
//
//   facet::Avatar avatar;
//   facet::Error err = facet::Avatar::load_file("subject.glb", &avatar);
//   if (!err.ok()) { std::fprintf(stderr, "%s\n", err.message.c_str()); return 1; }
//   std::printf("%u modes, %u prototypes\n", avatar.shape_mode_count(), avatar.prototype_count());
//
// Conventions are those of facet/format/asset.h (normative): model space in metres with glTF axes
// (+Y up, +Z out of the face), OpenCV pinhole cameras (Xc = R * X + t), pixel origin at the top-left
// corner of the top-left pixel, head pose X' = Ry(yaw) * Rx(pitch) * Rz(roll) * X, parameter vector
// [S (shape coefficients in standard deviations), T (texture weights, sum 1)], prototype blending
// on sRGB-encoded 8-bit values.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "facet/span.hpp"
#include "facet/status.hpp"

namespace facet {

namespace format {
struct Asset;
}

// Number of capture views of every asset: 0 = frontal, 1 = half-profile.
constexpr uint32_t kViewCount = 2;

// A pinhole camera, same convention as format::Camera (OpenCV: x right, y down, z forward).
// Xc = R * X + t maps a (posed) model-space point X (metres) to camera space; the pixel is
// (fx * Xc.x / Xc.z + cx, fy * Xc.y / Xc.z + cy). Lens distortion is not modelled: the runtime
// renders an ideal pinhole image. width_px x height_px is the size of the image the camera makes
// (the size of the synthesize output).
struct Camera {
  uint32_t width_px = 0;
  uint32_t height_px = 0;
  double fx_px = 0, fy_px = 0, cx_px = 0, cy_px = 0;
  std::array<double, 9> R{1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major, model -> camera
  std::array<double, 3> t{};                            // metres
};

namespace format {
struct Camera;
}
// The runtime camera of an asset's format::Camera (same convention; its distortion is dropped).
Camera to_camera(const format::Camera& c);

// Head pose in radians: rotates the model about its origin (the head's rotation centre) before
// the camera, X' = Ry(yaw) * Rx(pitch) * Rz(roll) * X. Yaw positive turns the face towards +X.
struct Pose {
  float yaw_rad = 0;
  float pitch_rad = 0;
  float roll_rad = 0;
};

// Geometry of one view's shape-normalized texture layout (asset.h ViewLayout). Layout pixel
// (u, v) corresponds to capture-image pixel origin_px + scale * (u, v).
struct LayoutInfo {
  uint32_t width_px = 0;
  uint32_t height_px = 0;
  std::array<double, 2> origin_px{};
  double scale = 1.0;
  uint32_t triangle_count = 0;   // triangles visible in this view
};

// A decoded 8-bit image owned by the Avatar (row-major, tightly packed rows, top row first).
struct ImageView {
  const uint8_t* pixels = nullptr;
  uint32_t width_px = 0;
  uint32_t height_px = 0;
  uint32_t channels = 0;   // 1 (mask) or 3 (RGB)
};

class Avatar {
 public:
  Avatar();
  ~Avatar();
  Avatar(Avatar&&) noexcept;
  Avatar& operator=(Avatar&&) noexcept;
  Avatar(const Avatar&) = delete;
  Avatar& operator=(const Avatar&) = delete;

  // Builds an Avatar from an asset. Runs format::validate; on any error returns kInvalidAsset with
  // the validator's report as message and leaves *out empty. Decodes all images (kInvalidAsset if
  // one does not decode to its declared size). Allocates (once for the result). Thread safety:
  // reentrant; `asset` is only read.
  static Error create(const format::Asset& asset, Avatar* out);
  // Parses a .glb (format::read_glb; kParseError for bytes that are not a Facet glb, kInvalidAsset
  // for a glb that does not validate) and builds the Avatar. Safe on untrusted bytes.
  static Error load_bytes(const uint8_t* data, size_t size, Avatar* out);
  // Reads a file and loads it as load_bytes does; every message starts with the path. kIoError for
  // a file that cannot be opened or read, or that is not a regular file (a directory, a device);
  // kParseError for one over the container's 1 GiB limit.
  static Error load_file(const std::string& path, Avatar* out);

  // True once created; every other query requires it (an empty Avatar answers 0 / empty).
  bool loaded() const { return data_ != nullptr; }

  // --- counts (all pure, thread-safe) ---
  uint32_t shape_mode_count() const;       // K, length of S and of the glTF morph weights
  uint32_t prototype_count() const;        // N, length of T, layers of each view's texture array
  uint32_t parameter_count() const;        // K + N, length of a trajectory sample
  uint32_t vertex_count() const;           // L, non-rigid vertices
  uint32_t triangle_count() const;         // M, non-rigid 3-D triangles (shape topology)
  uint32_t rigid_vertex_count() const;
  uint32_t rigid_triangle_count() const;
  uint32_t reference_prototype() const;    // index of the neutral prototype I_1
  uint32_t phoneme_class_count() const;
  uint32_t silence_class() const;
  float frame_rate_hz() const;             // trajectory frame rate of the asset
  float smoothness() const;                // lambda of the trajectory cost
  uint32_t smoothness_order() const;       // order of the difference operator W (1 or 2)
  // Bytes of the per-thread workspace that EvaluateJob and SynthesizeJob need (independent of
  // the output size). Use facet::Workspace or any buffer aligned to 64 bytes.
  size_t workspace_bytes() const;
  // Bytes of the Avatar's single block (decoded images included).
  size_t memory_bytes() const;

  // --- model data (spans into the Avatar; valid while it lives) ---
  Span<const float> mean_shape() const;            // 3L, model space, metres
  // K x 3L, row k = u_k * sqrt(eigenvalue_k) (metres per standard deviation): exactly the glTF
  // POSITION morph target k, so the glTF morph weight of mode k equals s_k.
  Span<const float> scaled_modes() const;
  Span<const float> eigenvalues() const;           // K, m^2
  Span<const uint32_t> triangles() const;          // 3M indices into the non-rigid vertices
  Span<const float> rigid_positions() const;       // 3 per rigid vertex, model space, metres
  Span<const uint32_t> rigid_triangles() const;
  // One flag per rigid triangle: 1 if the view's reference frame textures it (the triangle faces
  // the view's capture camera and its texture coordinates there lie in [0, 1]). Synthesis mixes a
  // rigid triangle's views by rho over the views that texture it (by rho over both if neither).
  Span<const uint8_t> rigid_triangle_in_view(uint32_t view) const;
  // One weight per rigid triangle, 0..255: how much of the view's texture the triangle takes,
  // rho times weight / 255 over the views that texture it. 255, except where the asset has
  // background frames and the triangle's texels in the view mostly show the set (a head-shell
  // triangle out beyond the subject's outline there): the share of its texels that show the
  // subject, over 0.9, so that between the views the view that shows the subject paints it.
  Span<const uint8_t> rigid_triangle_view_weight(uint32_t view) const;
  // K coefficients (standard deviations) of prototype i; empty span if i >= N.
  Span<const float> prototype_shape_coefficients(uint32_t prototype) const;

  // --- per-view data (empty / zero for view >= kViewCount) ---
  Camera capture_camera(uint32_t view) const;      // the calibrated capture camera of the view
  LayoutInfo layout(uint32_t view) const;
  Span<const float> layout_vertices(uint32_t view) const;    // 2L, layout pixels
  Span<const uint32_t> layout_triangles(uint32_t view) const; // 3 per triangle visible in view
  // Prototype i of the view, shape-normalized, layout-sized RGB. Layer i of the GPU texture array
  // is prototype i: the texture weight T[i] multiplies it.
  ImageView prototype_image(uint32_t view, uint32_t prototype) const;
  ImageView mask_image(uint32_t view) const;       // layout-sized, 1 channel, feathered edge
  ImageView reference_frame(uint32_t view) const;  // capture-sized RGB (the rigid part's texture)
  // The background synthesis draws for the view: the asset's background frame (the set without
  // the subject) where it has one, else the reference frame. Capture-sized RGB.
  ImageView background_frame(uint32_t view) const;
  bool has_background_frames() const;   // both views have a background frame of their own
  // The head's plane of symmetry in model space, normal . X = offset (unit normal), found at load
  // from the mirror pairs of the landmarks (brows, nose wings, eyes, lips). The capture views see
  // one side of it; a camera on the other side sees what they never captured, and a job with
  // mirror_far_side draws that frame as the mirror image of the captured side (evaluate.hpp).
  // False (nothing written) when the asset has fewer than 4 such pairs or view 1's camera lies on
  // the plane; then no frame is mirrored.
  bool mirror_plane(double normal[3], double* offset) const;

  // --- phonemes ---
  // Class of a phoneme symbol: the inventory's exact match; else, with the stress marks and digits
  // dropped (' , U+02C8 U+02CC 0-9), the first inventory entry that matches the same way; else,
  // also ignoring ASCII case, the first such entry; -1 if none (the planner then uses silence).
  // "AA1" finds "AA", "'a" finds "a", "E1" finds "E" before "e", "aa1" finds "aa" (or, where the
  // inventory has no "aa", "AA"). No allocation.
  // Thread-safe.
  int32_t phoneme_class(const char* symbol) const;
  const char* phoneme_class_name(uint32_t cls) const;   // "" if out of range
  Span<const float> class_mean(uint32_t cls) const;      // D = K + N
  Span<const float> class_variance(uint32_t cls) const;  // D, > 0
  // D multipliers of smoothness(): dimension d is planned with smoothness() * weight[d] (all 1 for
  // an asset without phonemes.smoothnessWeights).
  Span<const float> smoothness_weights() const;
  // The asset's dominance model (FACET_talking_head 1.3; facet/plan.hpp, "Dominance planning"):
  // per class D targets, D weights (> 0) and 3 timing values (plateau fraction, rate before, rate
  // after); empty spans for an asset without one (or a class out of range).
  bool has_dominance_model() const;
  Span<const float> dominance_target(uint32_t cls) const;   // D
  Span<const float> dominance_weight(uint32_t cls) const;   // D
  Span<const float> dominance_timing(uint32_t cls) const;   // 3
  // Whether the asset has a texture by shape (FACET_talking_head 1.4; facet/plan.hpp,
  // PlanOptions::shape_texture), which the planners apply to the texture weights.
  bool has_shape_texture() const;

  // Implementation detail: the single immutable block.
  struct Data;
  const Data* data() const { return data_; }

 private:
  Data* data_ = nullptr;   // one allocation holding the header and every array
};

}  // namespace facet
