// Step 4 (3-D PDM): triangulation and symmetry fill against known 3-D points, Procrustes, PCA of
// shapes with two known degrees of freedom, and the mesh topology.
#include "facet/exporter/pdm.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "facet/exporter/mesh_topology.h"
#include "facet/exporter/procrustes.h"
#include "facet/exporter/shape_fit.h"
#include "facet/exporter/triangulation.h"
#include "synthetic_face.h"

namespace fe = facet::exporter;
namespace ft = facet::exporter::testing;

namespace {

// Model space -> view-1 camera space of the test rig.
cv::Vec3d to_cam1(const ft::TestRig& t, const cv::Vec3d& X) { return fe::to_camera(t.cameras[0], X); }

}  // namespace

TEST(Triangulation, RecoversKnownPointsAndFillsBySymmetry) {
  const ft::TestRig t = ft::test_rig();
  const auto X = ft::face_landmarks(0.4, 0.2);
  fe::ViewLandmarks v1 = ft::observe(t.cameras[0], X, 0.0);
  fe::ViewLandmarks v2 = ft::observe(t.cameras[1], X, 0.0);
  // The far side of the jaw and the far brow end are hidden from the half-profile camera.
  for (int id : {0, 1, 2, 17}) v2.visible[static_cast<size_t>(id)] = 0;
  fe::Shape3D s;
  ASSERT_TRUE(fe::triangulate_landmarks(t.rig, v1, v2, &s).ok());
  EXPECT_EQ(s.count(fe::PointSource::kTriangulated), 64);
  EXPECT_EQ(s.count(fe::PointSource::kSymmetry), 4);
  for (int i = 0; i < fe::kLandmarkCount; ++i) {
    const double err = cv::norm(s.points[static_cast<size_t>(i)] - to_cam1(t, X[static_cast<size_t>(i)]));
    // Exact correspondences: triangulation to 1e-6 m; symmetry fill exact for a symmetric face.
    EXPECT_LT(err, 1e-5) << "landmark " << i;
  }
  EXPECT_LT(fe::reprojection_rms(t.rig, s, v1, v2), 1e-3);

  // With 0.3 px landmark noise the median 3-D error stays well under a millimetre.
  v1 = ft::observe(t.cameras[0], X, 0.3, 5);
  v2 = ft::observe(t.cameras[1], X, 0.3, 6);
  ASSERT_TRUE(fe::triangulate_landmarks(t.rig, v1, v2, &s).ok());
  std::vector<double> errs;
  for (int i = 0; i < fe::kLandmarkCount; ++i)
    errs.push_back(cv::norm(s.points[static_cast<size_t>(i)] - to_cam1(t, X[static_cast<size_t>(i)])));
  std::nth_element(errs.begin(), errs.begin() + 34, errs.end());
  EXPECT_LT(errs[34], 0.5e-3);

  v2.present = false;
  EXPECT_FALSE(fe::triangulate_landmarks(t.rig, v1, v2, &s).ok());
}

// The recovery rules beyond the paper: a half-profile annotation off its epipolar line is no
// correspondence; a point hidden in both views but annotated consistently is triangulated from the
// annotations; a point with no usable second view and no usable partner lies on its frontal ray
// at the depth of the nearest recovered landmark.
TEST(Triangulation, EpipolarGateOccludedAndEstimatedPoints) {
  const ft::TestRig t = ft::test_rig();
  const auto X = ft::face_landmarks(0.3, 0.0);
  fe::ViewLandmarks v1 = ft::observe(t.cameras[0], X, 0.0);
  fe::ViewLandmarks v2 = ft::observe(t.cameras[1], X, 0.0);
  // 56 (lower lip, partner 58): view-2 annotation moved 12 px vertically, far off the (nearly
  // horizontal) epipolar line -> gated out, then filled by symmetry from 58.
  v2.points[56].y += 12.0;
  EXPECT_GT(fe::epipolar_distance_px(t.rig, v1.points[56], v2.points[56]), fe::kEpipolarGatePx);
  EXPECT_LT(fe::epipolar_distance_px(t.rig, v1.points[50], v2.points[50]), 1e-6);
  // 62 (inner upper lip): hidden in both views, annotated at the true projections.
  v1.visible[62] = 0;
  v2.visible[62] = 0;
  // 5 and its partner 11: frontal only, and the view-2 positions are wrong (off the epipolar line).
  for (int id : {5, 11}) {
    v2.visible[static_cast<size_t>(id)] = 0;
    v2.points[static_cast<size_t>(id)].y -= 30.0;
  }
  fe::Shape3D s;
  ASSERT_TRUE(fe::triangulate_landmarks(t.rig, v1, v2, &s).ok());
  EXPECT_EQ(s.source[56], fe::PointSource::kSymmetry);
  EXPECT_LT(cv::norm(s.points[56] - to_cam1(t, X[56])), 1e-5);
  EXPECT_EQ(s.source[62], fe::PointSource::kOccluded);
  EXPECT_LT(cv::norm(s.points[62] - to_cam1(t, X[62])), 1e-5);
  for (int id : {5, 11}) {
    const size_t ii = static_cast<size_t>(id);
    EXPECT_EQ(s.source[ii], fe::PointSource::kEstimated) << id;
    // On the frontal ray: reprojects exactly into view 1.
    double uv[2];
    fe::project_camera_point(t.rig.views[0], s.points[ii].val, uv);
    EXPECT_NEAR(uv[0], v1.points[ii].x, 1e-6);
    EXPECT_NEAR(uv[1], v1.points[ii].y, 1e-6);
    EXPECT_GT(s.points[ii][2], 0.3);
  }
  EXPECT_EQ(s.count(fe::PointSource::kMissing), 0);
  // The gated view-2 annotation does not count in the reprojection error.
  EXPECT_LT(fe::reprojection_rms(t.rig, s, v1, v2), 1e-3);
}

// Landmarks noisier than the fixed gate expects (a detector's 2-4 px rather than the synthetic
// subject's 0.7): the gate widens with the measured spread, and a frame where neither eye keeps
// two correspondences loses only the symmetry fill, not the whole export.
// The landmarks' noise comes back from their epipolar distances: 1.5 px per view and axis over
// 40 frames, within a tenth; the face contour is left out (its half-profile points are silhouettes).
TEST(Triangulation, LandmarkNoiseFromEpipolarDistances) {
  const ft::TestRig t = ft::test_rig();
  std::vector<std::array<fe::ViewLandmarks, 2>> frames;
  for (int i = 0; i < 40; ++i) {
    const auto X = ft::face_landmarks(0.3 * (i % 4) / 3.0, 0.0);
    frames.push_back({ft::observe(t.cameras[0], X, 1.5, 100 + 2 * i), ft::observe(t.cameras[1], X, 1.5, 101 + 2 * i)});
    for (int id = 0; id <= 16; ++id) frames.back()[1].points[static_cast<size_t>(id)].x += 40.0;   // silhouettes
  }
  std::vector<const std::array<fe::ViewLandmarks, 2>*> ptrs;
  for (const auto& f : frames) ptrs.push_back(&f);
  const auto medians = fe::landmark_epipolar_medians(t.rig, ptrs);
  ASSERT_EQ(medians.size(), 68u - 16u);   // every landmark but the contour (0-7, 9-16)
  EXPECT_EQ(medians.front().first, 8);
  const double typical = fe::typical_epipolar_distance_px(medians);
  EXPECT_NEAR(fe::landmark_noise_px(typical), 1.5, 0.15);
  EXPECT_EQ(fe::typical_epipolar_distance_px({}), -1.0);
  EXPECT_EQ(fe::landmark_noise_px(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(fe::fit_prior_weight_px(0.1, 0.69), 0.69);
  EXPECT_DOUBLE_EQ(fe::fit_prior_weight_px(0.1, 0.0), 0.1);
  EXPECT_DOUBLE_EQ(fe::fit_huber_px(3.0, 0.69), 3.0);   // the synthetic subject: as before
  EXPECT_DOUBLE_EQ(fe::fit_huber_px(3.0, 4.0), 12.0);
}

TEST(Triangulation, GateForNoiseAndNoSymmetryPlane) {
  EXPECT_DOUBLE_EQ(fe::epipolar_gate_for_noise(0.5), fe::kEpipolarGatePx);
  EXPECT_DOUBLE_EQ(fe::epipolar_gate_for_noise(std::nan("")), fe::kEpipolarGatePx);
  EXPECT_NEAR(fe::epipolar_gate_for_noise(1.88), 3 * 1.88 / 0.6745, 1e-12);   // the --noise 2 corpus
  const ft::TestRig t = ft::test_rig();
  const auto X = ft::face_landmarks(0.3, 0.0);
  fe::ViewLandmarks v1 = ft::observe(t.cameras[0], X, 0.0);
  fe::ViewLandmarks v2 = ft::observe(t.cameras[1], X, 0.0);
  // Every point of the right eye (36-41) but one is off its epipolar line by 5 px in view 2.
  for (int id = 36; id <= 40; ++id) v2.points[static_cast<size_t>(id)].y += 5.0;
  // 17 (a brow end) is seen in view 1 only: it needs the symmetry plane.
  v2.visible[17] = 0;
  fe::Shape3D s;
  ASSERT_TRUE(fe::triangulate_landmarks(t.rig, v1, v2, &s).ok());   // used to fail: no pupils
  EXPECT_EQ(s.source[36], fe::PointSource::kEstimated);
  EXPECT_NE(s.source[17], fe::PointSource::kSymmetry);
  EXPECT_NE(s.source[17], fe::PointSource::kMissing);
  // A gate wide enough for 5 px takes them as correspondences, and the plane is back.
  ASSERT_TRUE(fe::triangulate_landmarks(t.rig, v1, v2, &s, fe::epipolar_gate_for_noise(2.0)).ok());
  EXPECT_EQ(s.source[36], fe::PointSource::kTriangulated);
  EXPECT_EQ(s.source[17], fe::PointSource::kSymmetry);
}

TEST(Procrustes, RecoversRigidMotion) {
  const auto X = ft::face_landmarks(0, 0);
  cv::Matx33d R;
  cv::Rodrigues(cv::Vec3d(0.05, -0.1, 0.02), R);
  const cv::Vec3d tr(0.01, -0.004, 0.02);
  std::vector<cv::Vec3d> a, b;
  for (const auto& p : X) {
    a.push_back(p);
    b.push_back(R * p + tr);
  }
  fe::RigidTransform T;
  ASSERT_TRUE(fe::procrustes(a, b, false, &T).ok());
  EXPECT_LT(cv::norm(cv::Mat(T.R - R)), 1e-9);
  EXPECT_LT(cv::norm(T.t - tr), 1e-9);
  for (auto& p : b) p *= 1.1;
  ASSERT_TRUE(fe::procrustes(a, b, true, &T).ok());
  EXPECT_NEAR(T.scale, 1.1, 1e-9);
}

TEST(Pdm, FindsTheTwoDegreesOfFreedomOfTheShapes) {
  const ft::TestRig t = ft::test_rig();
  fe::ViewLandmarks ref = ft::observe(t.cameras[0], ft::face_landmarks(0, 0));
  const fe::MeshTopology mesh = fe::mouth_mesh_topology(ref);
  std::vector<Eigen::VectorXd> shapes;
  for (int i = 0; i < 32; ++i) {
    const double jaw = (i % 8) / 7.0, smile = (i / 8) / 3.0 - 0.5;
    const auto v = mesh.evaluate_3d(ft::face_landmarks(jaw, smile));
    Eigen::VectorXd V(3 * static_cast<Eigen::Index>(v.size()));
    for (size_t k = 0; k < v.size(); ++k)
      for (int c = 0; c < 3; ++c) V[3 * static_cast<Eigen::Index>(k) + c] = v[k][c];
    shapes.push_back(V);
  }
  fe::PointDistributionModel pdm;
  ASSERT_TRUE(fe::build_pdm(shapes, 0.95, 0, &pdm).ok());
  EXPECT_GE(pdm.mode_count(), 1);
  EXPECT_LE(pdm.mode_count(), 3);
  ASSERT_TRUE(fe::build_pdm(shapes, 0.999999, 0, &pdm).ok());
  // Orthonormal modes, eigenvalues sorted, exact reconstruction of a training shape.
  const Eigen::MatrixXd I = pdm.modes.transpose() * pdm.modes;
  EXPECT_LT((I - Eigen::MatrixXd::Identity(I.rows(), I.cols())).norm(), 1e-9);
  for (int k = 1; k < pdm.mode_count(); ++k) EXPECT_LE(pdm.eigenvalues[k], pdm.eigenvalues[k - 1]);
  const Eigen::VectorXd back = pdm.reconstruct(pdm.coefficients.row(5).transpose());
  EXPECT_LT((back - shapes[5]).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_FALSE(fe::build_pdm(shapes, 0.95, 40, &pdm).ok());
}

// Three modes of known spread under white noise: the 95 % rule takes noise modes as well once
// the noise is large enough, the noise threshold keeps the three, and the threshold grows with
// the noise's variance.
TEST(Pdm, NoiseThresholdKeepsTheModesAboveTheNoise) {
  const Eigen::Index dims = 114;   // 38 vertices, as the quality subject's mesh
  const int n = 32;
  cv::RNG rng(7);
  Eigen::MatrixXd U(dims, 3);
  for (Eigen::Index i = 0; i < dims; ++i)
    for (int k = 0; k < 3; ++k) U(i, k) = rng.gaussian(1.0);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(U);
  U = qr.householderQ() * Eigen::MatrixXd::Identity(dims, 3);
  auto make = [&](double noise_m) {
    std::vector<Eigen::VectorXd> shapes;
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd V = Eigen::VectorXd::Zero(dims);
      const double sd[3] = {0.02, 0.01, 0.004};
      for (int k = 0; k < 3; ++k) V += rng.gaussian(sd[k]) * U.col(k);
      for (Eigen::Index j = 0; j < dims; ++j) V[j] += rng.gaussian(noise_m);
      shapes.push_back(V);
    }
    return shapes;
  };
  auto above = [](const std::vector<Eigen::VectorXd>& shapes, double threshold) {
    fe::PointDistributionModel pdm;
    EXPECT_TRUE(fe::build_pdm(shapes, 1.0, static_cast<int>(shapes.size()) - 1, &pdm).ok());
    int k = 0;
    while (k < pdm.mode_count() && pdm.eigenvalues[k] > threshold) ++k;
    return k;
  };
  const std::vector<Eigen::VectorXd> quiet = make(0.0002), noisy = make(0.0008);
  const double t_quiet = fe::noise_eigenvalue_threshold(quiet), t_noisy = fe::noise_eigenvalue_threshold(noisy);
  EXPECT_EQ(above(quiet, t_quiet), 3);
  EXPECT_EQ(above(noisy, t_noisy), 3);
  EXPECT_NEAR(t_noisy / t_quiet, 16.0, 4.0);   // the noise's variance, 4^2
  fe::PointDistributionModel p95;
  ASSERT_TRUE(fe::build_pdm(noisy, 0.95, 0, &p95).ok());
  EXPECT_GT(p95.mode_count(), 3);               // what the threshold is for
  // Noise alone: nothing above it.
  std::vector<Eigen::VectorXd> pure;
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd V(dims);
    for (Eigen::Index j = 0; j < dims; ++j) V[j] = rng.gaussian(0.001);
    pure.push_back(V);
  }
  EXPECT_EQ(above(pure, fe::noise_eigenvalue_threshold(pure)), 0);
  EXPECT_EQ(fe::noise_eigenvalue_threshold({quiet[0], quiet[1], quiet[2]}), 0.0);
  // More shapes than coordinates (e.g. many prototypes on a small mesh): the aspect ratio is the
  // coordinates over the shapes, and the two modes are still the ones kept.
  std::vector<Eigen::VectorXd> tall;
  for (int i = 0; i < 120; ++i) {
    Eigen::VectorXd V(12);
    for (Eigen::Index j = 0; j < 12; ++j) V[j] = rng.gaussian(0.001);
    V.head(6) += Eigen::VectorXd::Constant(6, rng.gaussian(0.02));
    V.tail(6) += Eigen::VectorXd::Constant(6, rng.gaussian(0.0009));   // eigenvalue ~5e-6: between the
                                                                      // threshold and the one of beta = 1
    tall.push_back(V);
  }
  fe::PointDistributionModel pt;
  ASSERT_TRUE(fe::build_pdm(tall, 1.0, 12, &pt).ok());
  const double t_tall = fe::noise_eigenvalue_threshold(tall);
  int k = 0;
  while (k < pt.mode_count() && pt.eigenvalues[k] > t_tall) ++k;
  EXPECT_EQ(k, 2);
}

TEST(MeshTopology, CoversTheMouthIncludingTheCavity) {
  const ft::TestRig t = ft::test_rig();
  const fe::ViewLandmarks ref = ft::observe(t.cameras[0], ft::face_landmarks(0.5, 0));
  const fe::MeshTopology mesh = fe::mouth_mesh_topology(ref);
  EXPECT_EQ(mesh.vertices.size(), 38u);
  const std::set<uint32_t> cavity_vertices(mesh.cavity_vertices.begin(), mesh.cavity_vertices.end());
  EXPECT_EQ(cavity_vertices.size(), 3u);
  std::set<uint32_t> used;
  std::map<std::pair<uint32_t, uint32_t>, int> edges;
  int cavity = 0;
  const std::vector<cv::Point2d> pos = mesh.evaluate_2d(ref.points);
  for (const auto& tri : mesh.triangles) {
    bool inner = true;
    for (int k = 0; k < 3; ++k) {
      used.insert(tri[static_cast<size_t>(k)]);
      const uint32_t a = tri[static_cast<size_t>(k)], b = tri[static_cast<size_t>((k + 1) % 3)];
      edges[{std::min(a, b), std::max(a, b)}]++;
      inner &= mesh.vertices[tri[static_cast<size_t>(k)]].landmark >= 60 || cavity_vertices.count(tri[static_cast<size_t>(k)]);
    }
    cavity += inner;
    // Counter-clockwise on screen: negative cross product with y down.
    EXPECT_LT((pos[tri[1]] - pos[tri[0]]).cross(pos[tri[2]] - pos[tri[0]]), 0.0);
  }
  EXPECT_EQ(used.size(), mesh.vertices.size());
  EXPECT_GE(cavity, 12);   // the inner-lip polygon (8 points) around 3 cavity vertices needs 12
  // A manifold disk: every edge in one or two triangles, and V - E + F = 1.
  for (const auto& [e, n] : edges) EXPECT_LE(n, 2) << e.first << "-" << e.second;
  EXPECT_EQ(static_cast<long>(mesh.vertices.size()) - static_cast<long>(edges.size()) +
                static_cast<long>(mesh.triangles.size()), 1);
}

// On a closed reference mouth, the lip bands and the cavity are triangulated apart: no triangle
// joins the upper lip to the lower lip except those of the cavity between the inner contours
// (a triangle from the upper lip's outer contour to the lower lip's inner contour would stretch
// the upper lip's texture over the teeth whenever the mouth opens).
TEST(MeshTopology, ClosedReferenceKeepsTheLipsApartFromEachOther) {
  const ft::TestRig t = ft::test_rig();
  fe::ViewLandmarks ref = ft::observe(t.cameras[0], ft::face_landmarks(0, 0));
  // Lips closed (the lower inner contour on the upper one) and half as thick as the test face's:
  // the shape on which a plain Delaunay triangulation joins the lips across the opening.
  for (const auto& [up, low] : {std::pair{61, 67}, std::pair{62, 66}, std::pair{63, 65}})
    ref.points[static_cast<size_t>(low)].y = ref.points[static_cast<size_t>(up)].y;
  for (const auto& [out, in] : {std::pair{50, 61}, std::pair{51, 62}, std::pair{52, 63}, std::pair{49, 61}, std::pair{53, 63},
                                std::pair{58, 67}, std::pair{57, 66}, std::pair{56, 65}, std::pair{59, 67}, std::pair{55, 65}})
    ref.points[static_cast<size_t>(out)].y += 0.5 * (ref.points[static_cast<size_t>(in)].y - ref.points[static_cast<size_t>(out)].y);
  const fe::MeshTopology mesh = fe::mouth_mesh_topology(ref);
  const std::vector<cv::Point2d> pos = mesh.evaluate_2d(ref.points);
  const auto upper = [](int id) { return (id >= 49 && id <= 53) || (id >= 61 && id <= 63); };
  const auto lower = [](int id) { return (id >= 55 && id <= 59) || (id >= 65 && id <= 67); };
  const auto in_cavity = [&mesh](uint32_t v) {
    return std::find(mesh.cavity_vertices.begin(), mesh.cavity_vertices.end(), v) != mesh.cavity_vertices.end();
  };
  int cavity = 0;
  for (const auto& tri : mesh.triangles) {
    bool has_upper = false, has_lower = false, inner = true;
    for (uint32_t v : tri) {
      const int id = mesh.vertices[v].landmark;
      has_upper |= upper(id);
      has_lower |= lower(id);
      inner &= id >= 60 || in_cavity(v);
    }
    cavity += inner;
    if (!inner) {
      EXPECT_FALSE(has_upper && has_lower) << mesh.vertices[tri[0]].landmark << " " << mesh.vertices[tri[1]].landmark
                                           << " " << mesh.vertices[tri[2]].landmark;
      // Triangulated on the opened mouth, the triangles keep their winding on the closed one
      // (counter-clockwise on screen: negative cross product with y down).
      EXPECT_LT((pos[tri[1]] - pos[tri[0]]).cross(pos[tri[2]] - pos[tri[0]]), 0.0)
          << mesh.vertices[tri[0]].landmark << " " << mesh.vertices[tri[1]].landmark << " " << mesh.vertices[tri[2]].landmark;
    }
  }
  EXPECT_EQ(cavity, 12);   // the inner-lip polygon (8 points) and the 3 cavity vertices, on their own
}

// The added vertices do not lean on the jaw outline above the chin (landmarks 0-3, 13-16: an
// occluding contour, a different curve of the face in each view), and those whose depth the
// exporter refines come in mirror pairs or lie on the face's middle.
TEST(MeshTopology, AddedVerticesAvoidTheJawOutlineAndComeInMirrorGroups) {
  const ft::TestRig t = ft::test_rig();
  const fe::MeshTopology mesh = fe::mouth_mesh_topology(ft::observe(t.cameras[0], ft::face_landmarks(0.5, 0)));
  const auto model = ft::face_landmarks(0.5, 0);
  const std::vector<cv::Vec3d> v = mesh.evaluate_3d(model);
  for (const fe::MeshVertex& mv : mesh.vertices) {
    double sum = 0;
    for (const auto& [id, w] : mv.combination) {
      sum += w;
      const bool jaw_outline = id <= 3 || (id >= 13 && id <= 16);
      if (mv.landmark < 0) {
        EXPECT_FALSE(jaw_outline) << "added vertex uses landmark " << id;
      }
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
  }
  ASSERT_EQ(mesh.depth_groups.size(), 4u);
  const double mouth_width = cv::norm(model[48] - model[54]);
  for (const auto& g : mesh.depth_groups) {
    ASSERT_FALSE(g.empty());
    for (uint32_t k : g) {
      ASSERT_LT(k, mesh.vertices.size());
      EXPECT_EQ(mesh.vertices[k].landmark, -1);
    }
    if (g.size() == 2) {   // mirror images across the face's middle (x = 0 in the test face)
      EXPECT_NEAR(v[g[0]][0], -v[g[1]][0], 0.02 * mouth_width);
      EXPECT_NEAR(v[g[0]][1], v[g[1]][1], 0.02 * mouth_width);
      EXPECT_GT(std::abs(v[g[0]][0]), 0.1 * mouth_width);
    } else {
      EXPECT_NEAR(v[g[0]][0], 0.0, 0.02 * mouth_width);
    }
  }
  // The cavity vertices: halfway between the inner lips (right, centre, left), set back by
  // kCavityDepth times nose base - nose tip, mirror images of each other at the sides.
  ASSERT_EQ(mesh.cavity_vertices.size(), 3u);
  const cv::Vec3d back = fe::kCavityDepth * (model[33] - model[30]);
  const int pairs[3][2] = {{61, 67}, {62, 66}, {63, 65}};
  for (size_t k = 0; k < 3; ++k) {
    const uint32_t c = mesh.cavity_vertices[k];
    EXPECT_EQ(mesh.vertices[c].landmark, -1);
    EXPECT_LT(cv::norm(v[c] - (0.5 * (model[pairs[k][0]] + model[pairs[k][1]]) + back)), 1e-9);
    for (const auto& g : mesh.depth_groups) EXPECT_EQ(std::count(g.begin(), g.end(), c), 0);
  }
  EXPECT_NEAR(v[mesh.cavity_vertices[0]][0], -v[mesh.cavity_vertices[2]][0], 0.02 * mouth_width);
  EXPECT_NEAR(v[mesh.cavity_vertices[1]][0], 0.0, 0.02 * mouth_width);
  EXPECT_GT(cv::norm(back), 0.0);
  // In the reference frame the cheek vertices lie half a mouth width beyond the corners on the
  // line through them; they drop half as far as the corners and keep pace when the mouth widens.
  const auto& cheeks = mesh.depth_groups[0];
  const fe::ViewLandmarks ref = ft::observe(t.cameras[0], ft::face_landmarks(0.5, 0));
  const std::vector<cv::Point2d> p = mesh.evaluate_2d(ref.points);
  EXPECT_LT(cv::norm(p[cheeks[0]] - (1.5 * ref.points[48] - 0.5 * ref.points[54])), 1e-9);
  EXPECT_LT(cv::norm(p[cheeks[1]] - (1.5 * ref.points[54] - 0.5 * ref.points[48])), 1e-9);
  fe::ViewLandmarks moved = ref;
  moved.points[48].y += 4.0, moved.points[54].y += 4.0;
  const std::vector<cv::Point2d> dropped = mesh.evaluate_2d(moved.points);
  EXPECT_NEAR(dropped[cheeks[0]].y - p[cheeks[0]].y, 2.0, 1e-9);
  EXPECT_NEAR(dropped[cheeks[1]].y - p[cheeks[1]].y, 2.0, 1e-9);
  moved = ref;
  moved.points[48].x -= 3.0, moved.points[54].x += 3.0;
  const std::vector<cv::Point2d> wider = mesh.evaluate_2d(moved.points);
  EXPECT_NEAR(wider[cheeks[0]].x - p[cheeks[0]].x, -3.0, 1e-9);
  EXPECT_NEAR(wider[cheeks[1]].x - p[cheeks[1]].x, 3.0, 1e-9);
}

// No two triangles overlap on screen, neither in the reference nor with the jaw closed or wide
// open (an overlap folds the texture over itself, and the layouts drop the hidden triangles).
// The cavity's triangles count once the mouth is open; closed, their set-back vertices lie behind
// the lower lip, which hides them.
TEST(MeshTopology, TrianglesDoNotOverlapOnScreen) {
  const ft::TestRig t = ft::test_rig();
  const fe::MeshTopology mesh = fe::mouth_mesh_topology(ft::observe(t.cameras[0], ft::face_landmarks(0.5, 0)));
  const auto has_cavity_vertex = [&mesh](const std::array<uint32_t, 3>& tri) {
    for (uint32_t v : tri)
      if (std::find(mesh.cavity_vertices.begin(), mesh.cavity_vertices.end(), v) != mesh.cavity_vertices.end()) return true;
    return false;
  };
  for (const double jaw : {0.0, 0.5, 1.0}) {
    for (const double smile : {-0.5, 0.0, 0.5}) {
      const std::vector<cv::Point2d> pos = mesh.evaluate_2d(ft::observe(t.cameras[0], ft::face_landmarks(jaw, smile)).points);
      double x0 = pos[0].x, y0 = pos[0].y, x1 = x0, y1 = y0;
      for (const auto& q : pos) x0 = std::min(x0, q.x), y0 = std::min(y0, q.y), x1 = std::max(x1, q.x), y1 = std::max(y1, q.y);
      const cv::Rect2d box(x0, y0, x1 - x0, y1 - y0);
      size_t samples = 0, covered = 0, overlapping = 0;
      for (double y = box.y + 0.25; y < box.y + box.height; y += 0.5) {
        for (double x = box.x + 0.25; x < box.x + box.width; x += 0.5) {
          int inside = 0;
          for (const auto& tri : mesh.triangles) {
            if (jaw == 0.0 && has_cavity_vertex(tri)) continue;
            const cv::Point2d a = pos[tri[0]], b = pos[tri[1]], c = pos[tri[2]], p(x, y);
            // Strictly inside (by a hundredth of a pixel), counter-clockwise with y down.
            const double area = (b - a).cross(c - a);
            if (std::abs(area) < 1e-9) continue;
            const double s0 = (b - a).cross(p - a) / area, s1 = (c - b).cross(p - b) / area, s2 = (a - c).cross(p - c) / area;
            const double m = 0.01 / std::sqrt(std::abs(area));
            inside += s0 > m && s1 > m && s2 > m;
          }
          ++samples;
          covered += inside > 0;
          overlapping += inside > 1;
        }
      }
      EXPECT_GT(covered, samples / 3) << "jaw " << jaw << " smile " << smile;
      EXPECT_EQ(overlapping, 0u) << "jaw " << jaw << " smile " << smile << ": " << overlapping << " of " << covered
                                 << " covered samples in more than one triangle";
    }
  }
}
