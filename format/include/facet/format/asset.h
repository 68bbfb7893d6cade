// facet/format/asset.h — the data model of a Facet talking-head asset (glTF extension
// FACET_talking_head, version 1.0), as plain, editable, offline structs.
//
// An Asset is what the exporter fills and what `write_glb` packs; `read_glb` gives it back.
// The runtime (facet::sdk) turns a validated Asset into its own compact immutable form.
//
//   facet::format::Asset asset = ...;            // filled by the exporter
//   std::vector<uint8_t> glb;
//   facet::format::Error err = facet::format::write_glb(asset, &glb);
//   if (!err.ok()) { /* err.code, err.message, err.pointer */ }
//
// Coordinate conventions (normative, see docs/extensions/FACET_talking_head/README.md):
// - Model space: glTF axes, metres, +Y up, +Z out of the face (towards the frontal camera),
//   +X to the subject's left. Origin: the head's rotation centre.
// - Cameras: OpenCV pinhole convention (x right, y down, z forward). A camera's extrinsics map a
//   model-space point X to camera space as  Xc = R * X + t  (R row-major, t in metres).
//   View 0 is the frontal camera, view 1 the half-profile camera (~45 degrees yaw).
// - Pixel coordinates: origin at the top-left corner of the top-left pixel, x right, y down;
//   pixel centres at (i + 0.5, j + 0.5).
// - Head pose (yaw, pitch, roll, radians) rotates the model about its origin before the camera:
//   X' = Ry(yaw) * Rx(pitch) * Rz(roll) * X  (glTF axes; yaw positive turns the face towards +X).
// - Parameter vector of one frame: [S (mode_count shape coefficients, in standard deviations),
//   T (prototype_count texture weights, sum 1)]. T weights the prototypes of both views alike;
//   the view blend rho (paper eq. 14) comes from the pose.
// - Prototype blending happens on sRGB-encoded 8-bit values (not linear light), so the CPU
//   synthesizer and a GPU shader sampling UNORM (not SRGB) textures agree.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace facet::format {

// Version of the FACET_talking_head extension that this library reads (newer minor versions are
// read with a warning). 1.1 added phonemes.smoothnessWeights and phonemes.shapeCovariances, 1.2
// the views' backgroundFrame, 1.3 the phonemes' dominance model (dominanceTargets,
// dominanceWeights, dominanceTiming), 1.4 the phonemes' texture by shape (shapeTextureTable,
// shapeTextureScale, shapeTextureNeighbours, shapeTextureBlend).
constexpr uint32_t kExtensionVersionMajor = 1;
constexpr uint32_t kExtensionVersionMinor = 4;
// The oldest minor version that can hold an asset; the writer declares 1.1 only for an asset that
// uses smoothnessWeights or shapeCovariances, 1.2 only for one with a background frame, 1.3
// only for one with a dominance model and 1.4 only for one with a texture by shape, so assets without them stay readable as 1.0 by older
// readers.
constexpr uint32_t kExtensionVersionMinorBase = 0;
constexpr const char* kExtensionName = "FACET_talking_head";

// An encoded image as stored in the glTF (PNG or JPEG bytes) with its declared size.
struct Image {
  std::string name;
  std::string mime_type;          // "image/png" or "image/jpeg"
  uint32_t width_px = 0;          // declared; the decoded image MUST have this size
  uint32_t height_px = 0;
  uint32_t channels = 3;          // declared channel count after decoding: 1 (mask), 3 or 4
  std::vector<uint8_t> encoded;   // the file bytes
};

// One calibrated capture camera.
struct Camera {
  std::string name;
  uint32_t image_width_px = 0;
  uint32_t image_height_px = 0;
  double fx_px = 0, fy_px = 0, cx_px = 0, cy_px = 0;
  std::array<double, 5> distortion{};   // OpenCV k1 k2 p1 p2 k3 of the original camera
  std::array<double, 9> R{1, 0, 0, 0, 1, 0, 0, 0, 1};  // model -> camera, row-major
  std::array<double, 3> t{};            // metres
};

// The per-view texture layout: the mean shape projected into the view, cropped to a
// rectangle; all prototypes of the view are warped (at export) onto this layout.
struct ViewLayout {
  uint32_t width_px = 0;                // layout image size (e.g. 256 x 192)
  uint32_t height_px = 0;
  // Layout pixel (u, v) corresponds to capture-image pixel  origin + scale * (u, v).
  std::array<double, 2> origin_px{};
  double scale = 1.0;
  // 2-D mean-shape mesh in layout pixels: 2 floats per non-rigid vertex (vertex_count * 2).
  std::vector<float> vertices_px;
  // Triangles visible in this view (indices into the non-rigid vertices), 3 per triangle.
  std::vector<uint32_t> triangles;
  // Coverage mask of the non-rigid part in layout pixels (1 channel, 255 inside, feathered edge).
  Image mask;
  // prototype_count shape-normalized prototype images, each width_px x height_px, RGB.
  std::vector<Image> prototypes;
  // The reference (neutral) capture frame of this view, full camera size, RGB; gives the rigid
  // part and, without a background frame, the background (paper section 5).
  Image reference_frame;
  // Optional (empty `encoded`: none): the set without the subject (a clean plate) seen by this
  // camera, full camera size, RGB; the background, so that a turned head does not uncover the
  // captured head of the reference frame.
  Image background_frame;
};

// The non-rigid 3-D point distribution model (paper section 2.2, eq. 4-8).
struct ShapeModel {
  uint32_t vertex_count = 0;            // L
  uint32_t mode_count = 0;              // K (N_s in the paper)
  std::vector<float> mean;              // 3L, model space, metres
  std::vector<float> modes;             // K x 3L, row k = unit eigenvector u_k (orthonormal)
  std::vector<float> eigenvalues;       // K, m^2, positive, non-increasing
  std::vector<uint32_t> triangles;      // 3-D mesh topology, 3 per triangle
  // For each vertex the iBUG-68 landmark index it stands for, or -1 for a vertex added to
  // densify the mesh.
  std::vector<int32_t> landmark_ids;    // L
};

// The rigid head part (paper section 5): its own glTF primitive.
struct RigidPart {
  std::vector<float> positions;         // 3 per vertex, model space, metres
  std::vector<uint32_t> triangles;      // 3 per triangle
  std::vector<float> uv0;               // 2 per vertex, normalized [0,1], into view 0's reference frame
  std::vector<float> uv1;               // 2 per vertex, normalized [0,1], into view 1's reference frame
  std::vector<int32_t> landmark_ids;    // per vertex, iBUG index or -1
};

// Phoneme classes and their trajectory Gaussians (paper section 4, after Ezzat et al. 2002).
struct PhonemeModel {
  std::vector<std::string> class_names;           // C classes; includes the silence class
  uint32_t silence_class = 0;                     // index into class_names
  // Phoneme symbol (espeak-ng / alignment symbol) -> class index.
  std::vector<std::pair<std::string, uint32_t>> inventory;
  uint32_t parameter_count = 0;                   // D = mode_count + prototype_count
  std::vector<float> means;                       // C x D
  std::vector<float> variances;                   // C x D, diagonal covariances, > 0
  float smoothness = 1.0f;                        // lambda of the trajectory cost
  uint32_t smoothness_order = 2;                  // order of the difference operator W (1 or 2)
  // Optional, D values > 0: dimension d is planned with lambda = smoothness * smoothness_weights[d]
  // (empty: every dimension with lambda = smoothness). Lets one lambda serve parameters of very
  // different scales (PDM coefficients in metres, texture weights on the simplex).
  std::vector<float> smoothness_weights;
  // Optional, C x K x K (row-major per class): the full covariance of each class's shape part
  // (dimensions 0..K-1), symmetric positive definite, its diagonal the class's shape variances.
  // When present the shape dimensions are planned together with these (empty: diagonal).
  std::vector<float> shape_covariances;
  // Optional (1.3), all three or none: a dominance (coarticulation) trajectory model, planned
  // instead of the Gaussians above when present (docs/extensions/FACET_talking_head/README.md,
  // "Dominance planning").
  // C x D class targets; C x D dominance weights (> 0); C x 3 timing per class: the plateau as a
  // fraction of the phoneme's duration (0 .. 0.5), the fall-off rate before and after the
  // phoneme's centre (> 0, per (duration + 80 ms)).
  std::vector<float> dominance_targets;
  std::vector<float> dominance_weights;
  std::vector<float> dominance_timing;
  // Optional (1.4), all four or none: the texture by shape
  // (docs/extensions/FACET_talking_head/README.md, "Texture by shape"). After planning, each
  // frame's texture weights become blend * planned + (1 - blend) * the inverse-distance mean of
  // the texture weights of the `neighbours` rows of the table nearest to the planned shape
  // (distance over the shape coefficients divided by `scale`).
  // R x D rows [shape K | texture N] (training frames); K values > 0; 1 <= neighbours <= R;
  // blend in [0, 1].
  std::vector<float> shape_texture_table;
  std::vector<float> shape_texture_scale;
  uint32_t shape_texture_neighbours = 0;
  float shape_texture_blend = 0.0f;
};

// Who and what the asset was made from.
struct Subject {
  std::string name;
  std::string language;                           // "en", "cmn", ...
  std::string landmark_markup = "ibug68";
  std::string generator;                          // tool and version that wrote it
};

// A whole Facet asset.
struct Asset {
  uint32_t version_major = kExtensionVersionMajor;
  uint32_t version_minor = kExtensionVersionMinorBase;  // the writer raises it to what the content needs
  Subject subject;
  float frame_rate_hz = 25.0f;
  uint32_t prototype_count = 0;                   // N
  ShapeModel shape;
  RigidPart rigid;
  std::array<Camera, 2> cameras;                  // view 0 frontal, view 1 half-profile
  std::array<ViewLayout, 2> views;
  // N x K shape coefficients (standard deviations) of each prototype frame.
  std::vector<float> prototype_shape_coefficients;
  std::vector<uint32_t> prototype_frame_ids;      // N, corpus frame index of each prototype
  uint32_t reference_prototype = 0;               // index of the neutral prototype (I_1)
  PhonemeModel phonemes;
  bool draco_rigid = false;                       // write the rigid primitive with Draco
  // Root-level glTF extensions other than FACET_talking_head, as the text of one JSON object
  // ({"EXT_a": {...}, ...}); read_glb keeps them here and write_glb writes them back (and lists
  // them in extensionsUsed). Empty when there are none.
  std::string other_extensions_json;
};

// The lowest minor version that holds what `a` carries (1.4 with a texture by shape, 1.3 with a
// dominance model, 1.2 with a background frame, 1.1 with smoothnessWeights or shapeCovariances,
// else kExtensionVersionMinorBase). The writer declares at least this; the validator warns
// (FACET_VERSION_BELOW_CONTENT) for an asset that declares less, since a reader of the declared
// version may ignore those properties.
inline uint32_t content_minor_version(const Asset& a) {
  if (!a.phonemes.shape_texture_table.empty()) return 4;
  if (!a.phonemes.dominance_targets.empty()) return 3;
  if (!a.views[0].background_frame.encoded.empty() || !a.views[1].background_frame.encoded.empty()) return 2;
  if (!a.phonemes.smoothness_weights.empty() || !a.phonemes.shape_covariances.empty()) return 1;
  return kExtensionVersionMinorBase;
}

}  // namespace facet::format
