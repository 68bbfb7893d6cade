// Step 4c — triangulation of the non-rigid landmarks into the 3-D mesh (paper section 2, 2.2.1).
#include "facet/exporter/mesh_topology.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include <opencv2/imgproc.hpp>

namespace facet::exporter {

std::vector<std::array<uint32_t, 3>> delaunay_triangles(const std::vector<cv::Point2d>& pos) {
  std::vector<std::array<uint32_t, 3>> out;
  if (pos.size() < 3) return out;
  double x0 = pos[0].x, y0 = pos[0].y, x1 = x0, y1 = y0;
  for (const auto& p : pos) x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x), y1 = std::max(y1, p.y);
  const double margin = 1.0 + 0.1 * std::max(x1 - x0, y1 - y0);
  cv::Subdiv2D sub(cv::Rect(static_cast<int>(std::floor(x0 - margin)), static_cast<int>(std::floor(y0 - margin)),
                            static_cast<int>(std::ceil(x1 - x0 + 2 * margin)), static_cast<int>(std::ceil(y1 - y0 + 2 * margin))));
  std::map<int, uint32_t> vertex_of;   // Subdiv2D vertex id -> ours
  for (size_t i = 0; i < pos.size(); ++i)
    vertex_of.emplace(sub.insert(cv::Point2f(static_cast<float>(pos[i].x), static_cast<float>(pos[i].y))),
                      static_cast<uint32_t>(i));
  std::vector<cv::Vec6f> list;
  sub.getTriangleList(list);
  for (const cv::Vec6f& tri : list) {
    std::array<uint32_t, 3> t{};
    bool ours = true;
    for (int k = 0; k < 3 && ours; ++k) {
      int edge = 0, vertex = 0;
      const int where = sub.locate(cv::Point2f(tri[2 * k], tri[2 * k + 1]), edge, vertex);
      const auto it = vertex_of.find(vertex);
      ours = where == cv::Subdiv2D::PTLOC_VERTEX && it != vertex_of.end();
      if (ours) t[static_cast<size_t>(k)] = it->second;
    }
    if (ours && t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) out.push_back(t);
  }
  return out;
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
  // Skin around the lips, out to where a quarter of the mouth width around the lips reaches: the
  // philtrum 0.9 of the way from the lip contour to the nose base, so these vertices move less
  // than the lip (the skin stretches between a rigid and a moving part), and the cheeks beside
  // the corners. A cheek vertex: half of it follows the lip corners (half a mouth width beyond the
  // corner on the line through both), half the rigid face (the same point of the reference frame
  // as a fixed blend of the eye corners and the nose wing on that side), so it drops half as far
  // as the corner when the mouth opens and keeps pace with it when the mouth widens. The cheeks
  // are not placed towards the jaw outline (landmarks 2 / 14): that outline is an occluding
  // contour, a different curve on the face in each view, so its triangulated points lie
  // centimetres off the surface and a vertex between them and the lips put its texture at
  // different places in the two views. The added vertices' depth is refined from both views at
  // export (depth_groups; pipeline).
  const auto cheek = [&reference](int corner, int other, int eye_out, int eye_in, int wing) {
    const cv::Point2d q = 1.5 * reference.points[static_cast<size_t>(corner)] - 0.5 * reference.points[static_cast<size_t>(other)];
    const cv::Point2d a = reference.points[static_cast<size_t>(eye_out)], b = reference.points[static_cast<size_t>(eye_in)];
    const cv::Point2d c = reference.points[static_cast<size_t>(wing)];
    const double den = (b - a).cross(c - a);
    if (std::abs(den) < 1e-9) return std::vector<std::pair<int, double>>{{corner, 1.5}, {other, -0.5}};
    const double wb = (q - a).cross(c - a) / den, wc = (b - a).cross(q - a) / den;
    return std::vector<std::pair<int, double>>{
        {corner, 0.75}, {other, -0.25}, {eye_out, 0.5 * (1 - wb - wc)}, {eye_in, 0.5 * wb}, {wing, 0.5 * wc}};
  };
  const uint32_t cheek_r = add(cheek(48, 54, 36, 39, 31));
  const uint32_t phil_r = add({{31, 0.9}, {49, 0.1}});
  const uint32_t phil_c = add({{33, 0.9}, {51, 0.1}});
  const uint32_t phil_l = add({{35, 0.9}, {53, 0.1}});
  const uint32_t cheek_l = add(cheek(54, 48, 45, 42, 35));
  // Chin: between the lower lip centre and the jaw's lowest point.
  const uint32_t chin = add({{57, 0.5}, {8, 0.5}});
  m.depth_groups = {{cheek_r, cheek_l}, {phil_r, phil_l}, {phil_c}, {chin}};
  // The cavity: halfway between the inner lips at their centre and at both sides, set back by
  // kCavityDepth nose depths. The inner-lip polygon alone is a membrane at the lips' depth, so at
  // a view between the cameras each camera's teeth (a few millimetres behind the lips) land at a
  // different place on it; with its middle set back the teeth move with the parallax they have.
  // The two-view depth criterion of the other added vertices does not find this depth (it chose
  // 6 mm in front of the lips at the sides and 27 mm behind at the centre, where the dark of the
  // throat matches in both views), so it is fixed (docs/exporter-decisions.md).
  const auto cavity = [](int up, int low) {
    return std::vector<std::pair<int, double>>{{up, 0.5}, {low, 0.5}, {33, kCavityDepth}, {30, -kCavityDepth}};
  };
  const uint32_t cav_r = add(cavity(61, 67));
  const uint32_t cav_c = add(cavity(62, 66));
  const uint32_t cav_l = add(cavity(63, 65));
  m.cavity_vertices = {cav_r, cav_c, cav_l};
  const std::vector<cv::Point2d> pos = m.evaluate_2d(reference.points);
  // Triangles: the Delaunay triangulation of the reference positions, so that no two triangles
  // overlap in the reference frame (a stitch of the contours by arc length folded over the upper
  // lip near its corners, and the folded triangles dropped out of the layouts), with the mouth
  // opened first: everything below the upper lip (the lower lip, the jaw and the chin) moves down
  // until the inner lips are 0.35 of the mouth width apart at their centres. On a closed or
  // nearly closed reference mouth the triangulation otherwise joins the upper lip's outer contour
  // to the lower lip's inner contour across the opening (4 such triangles on the demo subject),
  // so that opening the mouth stretched the upper lip's texture over the teeth; opened, the lip
  // bands and the cavity are triangulated apart (held-out mouth PSNR at view 2 +0.8 dB,
  // docs/exporter-decisions.md). Inner lips that still touch are parted by a pixel, so that no
  // vertex coincides with another.
  std::vector<cv::Point2d> tp = pos;
  {
    const double width = cv::norm(pos[index_of.at(54)] - pos[index_of.at(48)]);
    const double opening = pos[index_of.at(66)].y - pos[index_of.at(62)].y;
    const double drop = std::max(0.0, 0.35 * width - opening);
    for (int id : {55, 56, 57, 58, 59, 65, 66, 67, 4, 5, 6, 7, 8, 9, 10, 11, 12}) tp[index_of.at(id)].y += drop;
    tp[chin].y += drop;
  }
  for (const auto& [up, low] : {std::pair{61, 67}, std::pair{62, 66}, std::pair{63, 65}}) {
    cv::Point2d& lo = tp[index_of.at(low)];
    const cv::Point2d& hi = tp[index_of.at(up)];
    if (lo.y < hi.y + 1.0) lo.y = hi.y + 1.0;
  }
  // The cavity vertices are left out of the Delaunay triangulation (which would join them to the
  // outer lip corners across the inner contour's thin ends); the inner-lip polygon's triangles
  // are replaced by a fixed triangulation of the polygon around them: the upper contour, the
  // three cavity vertices and the lower contour as three rows, 12 triangles.
  std::vector<cv::Point2d> outer(tp.begin(), tp.begin() + cav_r);
  m.triangles = delaunay_triangles(outer);
  std::vector<std::array<uint32_t, 3>>& t = m.triangles;
  {
    const auto v = [&index_of](int id) { return index_of.at(id); };
    std::vector<cv::Point2f> polygon;
    for (int id = 60; id <= 67; ++id) polygon.emplace_back(tp[v(id)]);
    t.erase(std::remove_if(t.begin(), t.end(),
                           [&](const std::array<uint32_t, 3>& tri) {
                             for (uint32_t k : tri)
                               if (m.vertices[k].landmark < 60) return false;
                             const cv::Point2d c = (tp[tri[0]] + tp[tri[1]] + tp[tri[2]]) / 3.0;
                             return cv::pointPolygonTest(polygon, cv::Point2f(c), false) > 0;
                           }),
            t.end());
    const std::array<std::array<uint32_t, 3>, 12> cavity_triangles = {{
        {v(60), v(61), cav_r}, {v(60), cav_r, v(67)}, {v(61), v(62), cav_c}, {v(61), cav_c, cav_r},
        {v(62), v(63), cav_l}, {v(62), cav_l, cav_c}, {v(63), v(64), cav_l}, {v(64), v(65), cav_l},
        {cav_l, v(65), v(66)}, {cav_l, v(66), cav_c}, {cav_c, v(66), v(67)}, {cav_c, v(67), cav_r}}};
    for (const auto& [c, up, low] : {std::tuple{cav_r, 61, 67}, std::tuple{cav_c, 62, 66}, std::tuple{cav_l, 63, 65}})
      tp[c] = 0.5 * (tp[v(up)] + tp[v(low)]);
    t.insert(t.end(), cavity_triangles.begin(), cavity_triangles.end());
  }
  // One winding for all: counter-clockwise on screen (positive signed area with y down is
  // clockwise, so we want negative cross products), the cavity's as for parted lips.
  for (auto& tri : t) {
    const cv::Point2d a = tp[tri[0]], b = tp[tri[1]], c = tp[tri[2]];
    if ((b - a).cross(c - a) > 0) std::swap(tri[1], tri[2]);
  }
  return m;
}

}  // namespace facet::exporter
