// facet/exporter/mesh_topology.h — step 4c: the vertices and triangles of the non-rigid 3-D mesh
// (paper section 2: "triangular mesh is added to 3-D PDM to create a topology structure fixed 3-D
// PDM geometry model"; the 2-D meshes of each view come from it, section 2 and 4).
//
// Vertices are the non-rigid landmarks plus a few added vertices, each a fixed combination of
// landmarks with weights summing to 1 (e.g. halfway between the nose base and the upper lip, or
// half a mouth width beyond a lip corner), so they are known wherever their landmarks are; the
// exporter may add a depth term (a multiple of nose base minus nose tip) found from both views.
// Triangles are the Delaunay triangulation of the vertices (but the cavity's) in the frontal view
// of the reference shape with its mouth opened (the lower lip, jaw and chin moved down), so none
// overlaps another there and no triangle joins the two lips across the opening; it covers the jaw
// to the lower lip, both lip bands, the mouth cavity between the inner lips (so teeth and tongue
// are warped with the mouth; triangulated in three rows around the cavity's vertices), and the
// skin above the upper lip up to the added vertices. Winding is counter-clockwise
// on screen in the frontal view of the opened reference shape; moving the lower part down keeps
// every triangle's winding but the cavity's, which are degenerate where the reference lips touch.
//
//   MeshTopology mesh = mouth_mesh_topology(reference_frontal_landmarks);
//   std::vector<cv::Point2d> v2d = mesh.evaluate_2d(frame_landmarks);
//
// Thread safety: pure functions; a MeshTopology is immutable plain data.
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "facet/exporter/landmarks.h"

namespace facet::exporter {

struct MeshVertex {
  int landmark = -1;                                // iBUG id, or -1 for an added vertex
  std::vector<std::pair<int, double>> combination;  // (iBUG id, weight), weights sum to 1
};

struct MeshTopology {
  std::vector<MeshVertex> vertices;
  std::vector<std::array<uint32_t, 3>> triangles;
  // Added vertices whose depth the exporter may move, each group (mirror pairs) by one amount.
  std::vector<std::vector<uint32_t>> depth_groups;
  // Added vertices inside the mouth cavity (right, centre, left), kCavityDepth behind the lips.
  std::vector<uint32_t> cavity_vertices;

  // Vertex positions from 68 landmark positions (2-D or 3-D).
  std::vector<cv::Point2d> evaluate_2d(const std::array<cv::Point2d, kLandmarkCount>& lm) const;
  std::vector<cv::Vec3d> evaluate_3d(const std::array<cv::Vec3d, kLandmarkCount>& lm) const;
  // Whether every landmark a vertex needs is visible.
  bool vertex_visible(size_t vertex, const ViewLandmarks& lm) const;
};

// How far the cavity's added vertices lie behind the inner lips, as a multiple of the nose's
// depth (nose base 33 - nose tip 30, about 24 mm on the default subject): 6 mm there.
inline constexpr double kCavityDepth = 0.25;

// The default mesh over jaw 4-12 and mouth 48-67 (29 landmarks) plus 9 added vertices: above the
// upper lip, in the cheeks beside the lip corners, on the chin, and three in the mouth cavity
// halfway between the inner lips, kCavityDepth behind them; triangulated on `reference` (frontal
// 2-D landmarks of the reference frame); deterministic.
MeshTopology mouth_mesh_topology(const ViewLandmarks& reference);

// Delaunay triangulation of 2-D points (indices into `positions`); points closer than float
// precision to another are left out of every triangle.
std::vector<std::array<uint32_t, 3>> delaunay_triangles(const std::vector<cv::Point2d>& positions);

}  // namespace facet::exporter
