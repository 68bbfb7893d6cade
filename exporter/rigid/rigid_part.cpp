// Step 8 — rigid part and background (paper section 5).
#include "facet/exporter/rigid_part.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace facet::exporter {

Status build_rigid_part(const std::array<cv::Vec3d, kLandmarkCount>& landmarks,
                        const std::map<int, cv::Vec3d>& mean_non_rigid,
                        const std::array<ModelCamera, 2>& cameras, format::RigidPart* out,
                        const cv::Mat& silhouette) {
  std::vector<cv::Vec3d> pos;
  std::vector<int32_t> ids;
  for (int i = 0; i < kLandmarkCount; ++i) {
    auto it = mean_non_rigid.find(i);
    pos.push_back(it != mean_non_rigid.end() ? it->second : landmarks[static_cast<size_t>(i)]);
    ids.push_back(i);
  }
  // Forehead: the brows lifted by 0.7 of the eye-corner distance and set back by 0.15 of it.
  const double iod = cv::norm(landmarks[36] - landmarks[45]);
  if (!(iod > 1e-4)) return Status::error("rigid", "degenerate reference shape (eye corners coincide)");
  for (int id = 17; id <= 26; ++id) {
    const cv::Vec3d b = landmarks[static_cast<size_t>(id)];
    pos.push_back(b + cv::Vec3d(0, 0.7 * iod, -0.15 * iod));
    ids.push_back(-1);
  }
  // Beyond the jaw line on both sides (towards the ears), at the height of landmarks 0 and 16.
  for (int id : {0, 16}) {
    const cv::Vec3d p = landmarks[static_cast<size_t>(id)];
    const double side = id == 0 ? -1.0 : 1.0;
    pos.push_back(p + cv::Vec3d(side * 0.12 * iod, 0.25 * iod, -0.3 * iod));
    ids.push_back(-1);
  }
  // The shell: points along the subject's outline in the frontal reference frame, on the plane
  // through the ear-level jaw points (0, 16) that faces the frontal camera.
  const size_t first_shell = pos.size();
  if (!silhouette.empty()) {
    std::vector<std::vector<cv::Point>> contours;
    cv::Mat m = silhouette.clone();
    cv::findContours(m, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    size_t best = 0;
    for (size_t i = 1; i < contours.size(); ++i)
      if (cv::contourArea(contours[i]) > cv::contourArea(contours[best])) best = i;
    if (!contours.empty() && cv::contourArea(contours[best]) > 0.01 * static_cast<double>(silhouette.total())) {
      const std::vector<cv::Point>& c = contours[best];
      const ModelCamera& cam = cameras[0];
      const cv::Matx33d Rt = cam.R.t();
      const cv::Vec3d centre = -(Rt * cam.t);                        // camera centre, model space
      const cv::Vec3d axis(cam.R(2, 0), cam.R(2, 1), cam.R(2, 2));  // its optical axis
      const cv::Vec3d on_plane = 0.5 * (landmarks[0] + landmarks[16]);
      const double step = std::max(4.0, cv::arcLength(c, true) / kShellPoints);
      double walked = step;
      for (size_t i = 0; i < c.size(); ++i) {
        const cv::Point& a = c[i];
        const cv::Point& b = c[(i + 1) % c.size()];
        walked += std::hypot(b.x - a.x, b.y - a.y);
        if (walked < step) continue;
        walked = 0;
        const cv::Point2d n = undistort_to_normalized(cam.intrinsics, cv::Point2d(a.x + 0.5, a.y + 0.5));
        const cv::Vec3d ray = Rt * cv::Vec3d(n.x, n.y, 1.0);
        const double den = axis.dot(ray);
        if (std::abs(den) < 1e-9) continue;
        const double lambda = axis.dot(on_plane - centre) / den;
        if (!(lambda > 0)) continue;
        pos.push_back(centre + lambda * ray);
        ids.push_back(-1);
      }
    }
  }
  // Delaunay in the frontal projection.
  std::vector<cv::Point2d> px;
  for (const auto& X : pos) px.push_back(project(cameras[0], X));
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const auto& p : px) {
    x0 = std::min(x0, p.x);
    y0 = std::min(y0, p.y);
    x1 = std::max(x1, p.x);
    y1 = std::max(y1, p.y);
  }
  const cv::Rect2f rect(static_cast<float>(x0 - 10), static_cast<float>(y0 - 10),
                        static_cast<float>(x1 - x0 + 20), static_cast<float>(y1 - y0 + 20));
  cv::Subdiv2D subdiv(cv::Rect(cvFloor(rect.x), cvFloor(rect.y), cvCeil(rect.width), cvCeil(rect.height)));
  for (const auto& p : px) subdiv.insert(cv::Point2f(static_cast<float>(p.x), static_cast<float>(p.y)));
  format::RigidPart r;
  for (const auto& X : pos)
    for (int c = 0; c < 3; ++c) r.positions.push_back(static_cast<float>(X[c]));
  r.landmark_ids = ids;
  // getTriangleList gives coordinates; map them back to our vertices (the outer virtual vertices
  // of Subdiv2D match none and drop out).
  std::vector<cv::Vec6f> tris;
  subdiv.getTriangleList(tris);
  auto nearest = [&px](float x, float y) {
    int best = -1;
    double bd = 1e-2;
    for (size_t i = 0; i < px.size(); ++i) {
      const double d = std::hypot(px[i].x - x, px[i].y - y);
      if (d < bd) {
        bd = d;
        best = static_cast<int>(i);
      }
    }
    return best;
  };
  for (const cv::Vec6f& t : tris) {
    const int a = nearest(t[0], t[1]), b = nearest(t[2], t[3]), c = nearest(t[4], t[5]);
    if (a < 0 || b < 0 || c < 0 || a == b || b == c || a == c) continue;
    std::array<uint32_t, 3> tri{static_cast<uint32_t>(a), static_cast<uint32_t>(b), static_cast<uint32_t>(c)};
    const double cr = (px[tri[1]] - px[tri[0]]).cross(px[tri[2]] - px[tri[0]]);
    if (std::abs(cr) < 1e-6) continue;
    // With a shell, a triangle whose centre lies on the set (across a concave stretch of the
    // outline, e.g. between the ear and the neck) is left out.
    if (pos.size() > first_shell) {
      const cv::Point2d g = (px[tri[0]] + px[tri[1]] + px[tri[2]]) / 3.0;
      const int gx = static_cast<int>(std::floor(g.x)), gy = static_cast<int>(std::floor(g.y));
      if (gx < 0 || gy < 0 || gx >= silhouette.cols || gy >= silhouette.rows || silhouette.at<uint8_t>(gy, gx) == 0) continue;
    }
    if (cr > 0) std::swap(tri[1], tri[2]);   // counter-clockwise on screen
    r.triangles.insert(r.triangles.end(), tri.begin(), tri.end());
  }
  if (r.triangles.empty()) return Status::error("rigid", "the rigid mesh has no triangles");
  for (int v = 0; v < 2; ++v) {
    const ModelCamera& cam = cameras[static_cast<size_t>(v)];
    std::vector<float>& uv = v == 0 ? r.uv0 : r.uv1;
    for (const auto& X : pos) {
      const cv::Point2d p = project(cam, X);
      uv.push_back(static_cast<float>(std::clamp(p.x / cam.intrinsics.width_px, 0.0, 1.0)));
      uv.push_back(static_cast<float>(std::clamp(p.y / cam.intrinsics.height_px, 0.0, 1.0)));
    }
  }
  *out = std::move(r);
  return Status::success();
}

namespace {

// The pixels whose centres the triangles of `px` cover (255), in an image of `size`.
cv::Mat mesh_footprint(cv::Size size, const std::vector<cv::Point2d>& px, const std::vector<std::array<uint32_t, 3>>& triangles) {
  cv::Mat footprint = cv::Mat::zeros(size, CV_8U);
  for (const auto& t : triangles) {
    if (t[0] >= px.size() || t[1] >= px.size() || t[2] >= px.size()) continue;
    std::vector<cv::Point> poly;
    bool finite = true;
    for (uint32_t v : t) {
      finite = finite && std::isfinite(px[v].x) && std::isfinite(px[v].y);
      // Pixel centres at (0.5, 0.5): the integer raster of OpenCV is offset by half a pixel.
      if (finite) poly.emplace_back(cvRound(px[v].x - 0.5), cvRound(px[v].y - 0.5));
    }
    if (finite) cv::fillConvexPoly(footprint, poly, cv::Scalar(255));
  }
  return footprint;
}

}  // namespace

cv::Mat subject_mask(const cv::Mat& frame, const cv::Mat& plate) {
  if (frame.empty() || plate.size() != frame.size() || plate.type() != CV_8UC3 || frame.type() != CV_8UC3) return {};
  cv::Mat diff, subject;
  cv::absdiff(frame, plate, diff);
  std::vector<cv::Mat> ch;
  cv::split(diff, ch);
  cv::compare(cv::max(cv::max(ch[0], ch[1]), ch[2]), 16, subject, cv::CMP_GT);
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5));
  cv::morphologyEx(subject, subject, cv::MORPH_OPEN, k);
  cv::morphologyEx(subject, subject, cv::MORPH_CLOSE, k);
  return subject;
}

cv::Mat background_without_subject(const cv::Mat& reference, const cv::Mat& plate, const format::RigidPart& rigid,
                                   int view, const ModelCamera& camera, const std::vector<cv::Point2d>& face_px,
                                   const std::vector<std::array<uint32_t, 3>>& face_triangles, int grow_px) {
  if (reference.empty() || plate.size() != reference.size() || plate.type() != reference.type()) return reference.clone();
  cv::Mat covered = mesh_footprint(reference.size(), face_px, face_triangles);
  const std::vector<float>& uv = view == 0 ? rigid.uv0 : rigid.uv1;
  std::vector<cv::Point2d> px;
  for (size_t i = 0; 3 * i + 2 < rigid.positions.size(); ++i)
    px.push_back(project(camera, cv::Vec3d(rigid.positions[3 * i], rigid.positions[3 * i + 1], rigid.positions[3 * i + 2])));
  std::vector<std::array<uint32_t, 3>> drawn;
  for (size_t t = 0; t + 2 < rigid.triangles.size(); t += 3) {
    const std::array<uint32_t, 3> tri{rigid.triangles[t], rigid.triangles[t + 1], rigid.triangles[t + 2]};
    bool textured = true;
    for (uint32_t i : tri)
      textured = textured && uv[2 * i] >= 0 && uv[2 * i] <= 1 && uv[2 * i + 1] >= 0 && uv[2 * i + 1] <= 1;
    if (textured && (px[tri[1]] - px[tri[0]]).cross(px[tri[2]] - px[tri[0]]) < 0) drawn.push_back(tri);
  }
  cv::bitwise_or(covered, mesh_footprint(reference.size(), px, drawn), covered);
  const int g = std::abs(grow_px);
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * g + 1, 2 * g + 1));
  if (grow_px > 0) cv::dilate(covered, covered, k);
  if (grow_px < 0) cv::erode(covered, covered, k);
  cv::Mat out = reference.clone();
  plate.copyTo(out, covered);
  return out;
}

int lift_mouth_off_the_set(const cv::Mat& reference, const cv::Mat& plate, const std::vector<cv::Point2d>& mesh_px,
                           const std::vector<std::array<uint32_t, 3>>& triangles, const std::vector<cv::Mat>& others,
                           double set_share, cv::Mat* out) {
  *out = reference.clone();
  if (reference.empty() || plate.size() != reference.size() || plate.type() != reference.type() || reference.type() != CV_8UC3)
    return 0;
  // The non-rigid mesh's footprint, grown by 2 px, and in how many of the others each pixel is the set.
  cv::Mat footprint = mesh_footprint(reference.size(), mesh_px, triangles);
  cv::dilate(footprint, footprint, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
  cv::Mat set_count = cv::Mat::zeros(reference.size(), CV_32S);
  int counted = 0;
  for (const cv::Mat& m : others) {
    if (m.size() != reference.size() || m.type() != CV_8U) continue;
    cv::Mat s32;
    cv::Mat set = m == 0;
    set.convertTo(s32, CV_32S, 1.0 / 255.0);
    set_count += s32;
    ++counted;
  }
  if (counted == 0) return 0;
  const double need = set_share * counted;
  int replaced = 0;
  for (int y = 0; y < reference.rows; ++y) {
    const uint8_t* f = footprint.ptr<uint8_t>(y);
    const int32_t* c = set_count.ptr<int32_t>(y);
    const cv::Vec3b* pl = plate.ptr<cv::Vec3b>(y);
    cv::Vec3b* o = out->ptr<cv::Vec3b>(y);
    for (int x = 0; x < reference.cols; ++x)
      if (f[x] && static_cast<double>(c[x]) >= need && o[x] != pl[x]) {
        o[x] = pl[x];
        ++replaced;
      }
  }
  return replaced;
}

}  // namespace facet::exporter
