// Step 4c — triangulation of the non-rigid landmarks into the 3-D mesh (paper section 2, 2.2.1).
#include "facet/exporter/mesh_topology.h"

#include <algorithm>
#include <map>

namespace facet::exporter {
namespace {

std::vector<double> arc_params(const std::vector<uint32_t>& chain,
                               const std::vector<cv::Point2d>& pos) {
  std::vector<double> t(chain.size(), 0.0);
  for (size_t i = 1; i < chain.size(); ++i) t[i] = t[i - 1] + cv::norm(pos[chain[i]] - pos[chain[i - 1]]);
  const double total = t.back() > 0 ? t.back() : 1.0;
  for (double& v : t) v /= total;
  return t;
}

}  // namespace

void stitch_polylines(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b,
                      const std::vector<cv::Point2d>& pos,
                      std::vector<std::array<uint32_t, 3>>* tris) {
  const std::vector<double> ta = arc_params(a, pos), tb = arc_params(b, pos);
  size_t i = 0, j = 0;
  while (i + 1 < a.size() || j + 1 < b.size()) {
    const bool advance_a = (j + 1 >= b.size()) || (i + 1 < a.size() && ta[i + 1] <= tb[j + 1]);
    std::array<uint32_t, 3> t = advance_a ? std::array<uint32_t, 3>{a[i], a[i + 1], b[j]}
                                          : std::array<uint32_t, 3>{a[i], b[j + 1], b[j]};
    if (advance_a) ++i; else ++j;
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    tris->push_back(t);
  }
}

std::vector<cv::Point2d> MeshTopology::evaluate_2d(
    const std::array<cv::Point2d, kLandmarkCount>& lm) const {
  std::vector<cv::Point2d> out;
  out.reserve(vertices.size());
  for (const MeshVertex& v : vertices) {
    cv::Point2d p(0, 0);
    for (const auto& [id, w] : v.combination) p += w * lm[static_cast<size_t>(id)];
    out.push_back(p);
  }
  return out;
}

std::vector<cv::Vec3d> MeshTopology::evaluate_3d(const std::array<cv::Vec3d, kLandmarkCount>& lm) const {
  std::vector<cv::Vec3d> out;
  out.reserve(vertices.size());
  for (const MeshVertex& v : vertices) {
    cv::Vec3d p(0, 0, 0);
    for (const auto& [id, w] : v.combination) p += w * lm[static_cast<size_t>(id)];
    out.push_back(p);
  }
  return out;
}

bool MeshTopology::vertex_visible(size_t vertex, const ViewLandmarks& lm) const {
  if (!lm.present) return false;
  for (const auto& c : vertices[vertex].combination)
    if (!lm.visible[static_cast<size_t>(c.first)]) return false;
  return true;
}

MeshTopology mouth_mesh_topology(const ViewLandmarks& reference) {
  MeshTopology m;
  std::map<int, uint32_t> index_of;   // iBUG id -> vertex
  const LandmarkSet set = default_landmark_set();
  for (int id : set.non_rigid) {
    index_of[id] = static_cast<uint32_t>(m.vertices.size());
    m.vertices.push_back({id, {{id, 1.0}}});
  }
  auto add = [&m](std::vector<std::pair<int, double>> c) {
    m.vertices.push_back({-1, std::move(c)});
    return static_cast<uint32_t>(m.vertices.size() - 1);
  };
  // Skin above the upper lip: halfway between the nose base / cheek and the lip contour, so these
  // vertices move half as much as the lip (the skin stretches between a rigid and a moving part).
  const uint32_t cheek_r = add({{3, 0.5}, {48, 0.5}});
  const uint32_t phil_r = add({{31, 0.5}, {49, 0.5}});
  const uint32_t phil_c = add({{33, 0.5}, {51, 0.5}});
  const uint32_t phil_l = add({{35, 0.5}, {53, 0.5}});
  const uint32_t cheek_l = add({{13, 0.5}, {54, 0.5}});
  // Chin: between the lower lip centre and the jaw's lowest point.
  const uint32_t chin = add({{57, 0.5}, {8, 0.5}});
  const std::vector<cv::Point2d> pos = m.evaluate_2d(reference.points);
  auto ids = [&index_of](std::initializer_list<int> l) {
    std::vector<uint32_t> v;
    for (int id : l) v.push_back(index_of.at(id));
    return v;
  };
  std::vector<std::array<uint32_t, 3>>& t = m.triangles;
  // Upper skin band: cheek/philtrum chain against the outer upper lip.
  std::vector<uint32_t> top = {index_of.at(4), cheek_r, phil_r, phil_c, phil_l, cheek_l, index_of.at(12)};
  stitch_polylines(top, ids({48, 49, 50, 51, 52, 53, 54}), pos, &t);
  // Jaw and chin against the outer lower lip: jaw 4..8..12 to the chin vertex ring.
  stitch_polylines(ids({4, 5, 6, 7, 8}), {index_of.at(48), index_of.at(59), index_of.at(58), chin}, pos, &t);
  stitch_polylines(ids({8, 9, 10, 11, 12}), {chin, index_of.at(56), index_of.at(55), index_of.at(54)}, pos, &t);
  t.push_back({chin, index_of.at(58), index_of.at(57)});
  t.push_back({chin, index_of.at(57), index_of.at(56)});
  // Lip bands and the cavity.
  stitch_polylines(ids({48, 49, 50, 51, 52, 53, 54}), ids({60, 61, 62, 63, 64}), pos, &t);
  stitch_polylines(ids({48, 59, 58, 57, 56, 55, 54}), ids({60, 67, 66, 65, 64}), pos, &t);
  stitch_polylines(ids({60, 61, 62, 63, 64}), ids({60, 67, 66, 65, 64}), pos, &t);
  // One winding for all: counter-clockwise on screen (positive signed area with y down is
  // clockwise, so we want negative cross products).
  for (auto& tri : t) {
    const cv::Point2d a = pos[tri[0]], b = pos[tri[1]], c = pos[tri[2]];
    if ((b - a).cross(c - a) > 0) std::swap(tri[1], tri[2]);
  }
  return m;
}

}  // namespace facet::exporter
