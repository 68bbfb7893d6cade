// Internal: the procedural head of the synthetic subject — geometry, its articulation-driven
// deformation, and the 68 iBUG landmarks as points of that geometry.
//
// The head surface is one grid in (theta, phi) (yaw and elevation about the model origin, the head's
// rotation centre): a radius function r(theta, phi) of an ellipsoid plus depth features (nose, eye
// sockets, brow, cheekbones, lips, chin). The mouth is a slit in that grid along phi = kMouthPhi:
// the grid row there exists twice (upper and lower lip rim), so the lips part when the jaw turns.
// Separate meshes: ears, neck, upper and lower teeth, tongue and a dark mouth cavity behind the lips.
// Model space as facet/format/asset.h: metres, +Y up, +Z out of the face, +X the subject's left.
//
// Thread safety: a HeadModel is immutable after construction; deform() and the landmark queries may
// run on several threads at once.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "facet/exporter/corpus.h"
#include "vec3.h"

namespace facet::exporter::synth {

// Per-vertex coefficients of the articulation model (filled from the surface parameters).
struct DeformCoefficients {
  float horizontal = 0;   // lip-corner spread / rounding in x
  float z_spread = 0;     // corners pulled back by spreading
  float z_round = 0;      // protrusion by rounding
  float upper_raise = 0;  // upper lip raised (teeth showing)
  float lower_drop = 0;   // lower lip lowered
  float tongue = 0;       // tongue tip raising / protrusion
  float jaw = 0;          // fraction of the jaw rotation
  float jaw_closure = 0;  // change of that fraction per unit lip closure
};

class HeadModel {
 public:
  // `seed` varies the subject's proportions and skin tone a little (deterministically).
  explicit HeadModel(uint64_t seed);

  // All vertices of all parts, concatenated.
  const std::vector<Vec3>& rest_positions() const { return rest_; }
  const std::vector<float>& uv() const { return uv_; }              // 2 per vertex, atlas
  const std::vector<float>& occlusion() const { return ao_; }       // per vertex, 0..1
  const std::vector<uint32_t>& closed_triangles() const { return closed_; }   // back-face culled
  const std::vector<uint32_t>& open_triangles() const { return open_; }       // double sided
  const std::vector<uint8_t>& is_skin() const { return skin_; }    // 1 for the head grid, ears and neck

  // Model-space positions of every vertex for an articulation (before head motion).
  void deform(const Articulation& a, std::vector<Vec3>* out) const;

  // The 68 iBUG landmarks in model space for an articulation. Points 0-16 are the jaw outline as
  // seen from a camera at `camera_centre_model` (the occluding contour of the deformed surface along
  // 17 fixed surface curves); all others are fixed points of the surface.
  // `hint` (may be null): the contour parameters of a nearby solution (from `contour`, e.g. at rest
  // for the same camera); the search then runs in a window around them. `contour` (may be null)
  // receives this solution's parameters.
  void landmarks(const Articulation& a, const Vec3& camera_centre_model, std::array<Vec3, 68>* out,
                 const std::array<double, 17>* hint = nullptr, std::array<double, 17>* contour = nullptr) const;

  // Rest (theta, phi) parameter helpers used by the skin texture so that painted features (lips,
  // eyes, brows) and landmarks coincide.
  static constexpr double kMouthPhi = -0.55;
  double mouth_half_width_rad() const { return mouth_half_theta_; }
  double upper_lip_height(double x) const;   // vermilion height in rad of phi at x = theta / half width
  double lower_lip_height(double x) const;
  // Eye: centre (theta, phi) of the eye at side s (-1 subject's right = image left, +1 left).
  double eye_theta(int side) const { return side * eye_theta_; }
  static constexpr double kEyePhi = 0.0;
  static constexpr double kEyeHalfWidth = 0.165;  // rad of theta
  static constexpr double kEyeUnitPhi = 0.06;     // rad of phi per unit of lid height
  static double upper_lid(double ex);             // lid height (units of kEyeUnitPhi), ex in [-1, 1] from outer
  static double lower_lid(double ex);
  static double brow_centre_phi(double t);        // t = 0 inner .. 1 outer
  static double brow_half_thickness(double t);
  static constexpr double kBrowInnerTheta = 0.11;
  static constexpr double kBrowOuterTheta = 0.58;
  static double hairline_phi(double abs_theta);
  // The rest radius (distance from the origin) of the surface along (theta, phi).
  double rest_radius(double theta, double phi) const;
  // A point of the deformed head surface; side: +1 upper rim of the slit, -1 lower rim, 0 elsewhere.
  Vec3 surface_point(double theta, double phi, int side, const Articulation& a) const;
  // Atlas regions (v ranges) for the textures.
  static constexpr int kAtlasWidth = 2048;
  static constexpr int kSkinRows = 1024;
  static constexpr int kAtlasHeight = 1280;
  static constexpr double kPhiTop = 1.5707963267948966;
  static constexpr double kPhiBottom = -1.5707963267948966;
  // Where the inner mouth textures lie in the atlas (pixels).
  static constexpr int kUpperTeethY0 = 1024, kLowerTeethY0 = 1152, kTeethRows = 128, kTeethWidth = 1024;
  static constexpr int kTongueX0 = 1024, kTongueWidth = 512;
  static constexpr int kMucosaX0 = 1536, kMucosaWidth = 512;
  double skin_tone_shift() const { return tone_; }

 private:
  Vec3 rest_point(double theta, double phi) const;
  DeformCoefficients skin_coefficients(double theta, double phi, int side) const;
  Vec3 apply(const Vec3& rest, const DeformCoefficients& c, const Articulation& a) const;
  void add_vertex(const Vec3& p, float u, float v, float ao, const DeformCoefficients& c, bool skin);
  void build_head_grid();
  void build_ears();
  void build_neck();
  void build_mouth_interior();

  // Subject proportions.
  double width_ = 0.074, height_up_ = 0.118, height_down_ = 0.125, depth_front_ = 0.094, depth_back_ = 0.102;
  double nose_ = 1.0, lips_ = 1.0, chin_ = 1.0, tone_ = 0.0;
  double mouth_half_theta_ = 0.28;
  double eye_theta_ = 0.37;
  Vec3 jaw_pivot_{0, -0.012, -0.005};
  double lip_front_z_ = 0.09, mouth_y_ = -0.05;

  std::vector<Vec3> rest_;
  std::vector<float> uv_;
  std::vector<float> ao_;
  std::vector<DeformCoefficients> coeff_;
  std::vector<uint8_t> skin_;
  std::vector<uint32_t> closed_, open_;
};

}  // namespace facet::exporter::synth
