// Deterministic synthetic Facet asset (see synthetic_asset.h for what it contains and why).
#include "facet/format/synthetic_asset.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <glm/glm.hpp>

#include "facet/format/image_codec.h"

namespace facet::format {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Head ellipsoid semi-axes (x: half width, y: half height, z: depth from the centre), metres.
constexpr double kHeadA = 0.075, kHeadB = 0.10, kHeadC = 0.09;
constexpr double kCameraDistanceM = 0.6;
constexpr double kHalfProfileYawRad = kPi / 4.0;

// A small deterministic generator (SplitMix64) so the asset does not depend on <random>'s
// implementation-defined distributions.
struct SplitMix {
  uint64_t state;
  uint64_t next() {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }  // [0,1)
};

double surface_z(double x, double y) {
  const double q = 1.0 - (x * x) / (kHeadA * kHeadA) - (y * y) / (kHeadB * kHeadB);
  return kHeadC * std::sqrt(std::max(q, 0.0));
}

// Camera looking at the origin from distance d, turned by `yaw` about +Y (yaw > 0 moves it to +X).
Camera make_camera(const std::string& name, double yaw, uint32_t w, uint32_t h) {
  Camera c;
  c.name = name;
  c.image_width_px = w;
  c.image_height_px = h;
  c.fx_px = c.fy_px = 2.5 * w;
  c.cx_px = 0.5 * w;
  c.cy_px = 0.5 * h;
  // World-from-glTF-camera rotation Ry(yaw); OpenCV camera axes = glTF camera axes with Y, Z
  // flipped (F = diag(1,-1,-1)). So R (model -> OpenCV camera) = F * Ry(yaw)^T, t = -R * C.
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  const glm::dmat3 ry_t(cy, 0, sy, 0, 1, 0, -sy, 0, cy);  // column-major: this is Ry(yaw)^T
  const glm::dmat3 f(1, 0, 0, 0, -1, 0, 0, 0, -1);
  const glm::dmat3 r = f * ry_t;
  const glm::dvec3 centre(kCameraDistanceM * sy, 0.0, kCameraDistanceM * cy);
  const glm::dvec3 t = -(r * centre);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c.R[static_cast<size_t>(i * 3 + j)] = r[j][i];  // row-major
  c.t = {t.x, t.y, t.z};
  return c;
}

glm::dvec2 project(const Camera& c, const glm::dvec3& x) {
  const glm::dvec3 xc(c.R[0] * x.x + c.R[1] * x.y + c.R[2] * x.z + c.t[0],
                      c.R[3] * x.x + c.R[4] * x.y + c.R[5] * x.z + c.t[1],
                      c.R[6] * x.x + c.R[7] * x.y + c.R[8] * x.z + c.t[2]);
  return {c.fx_px * xc.x / xc.z + c.cx_px, c.fy_px * xc.y / xc.z + c.cy_px};
}

double edge(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& p) {
  return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
}

Image make_png(const std::string& name, const std::vector<uint8_t>& px, uint32_t w, uint32_t h, uint32_t ch) {
  Image img;
  img.name = name;
  img.mime_type = "image/png";
  img.width_px = w;
  img.height_px = h;
  img.channels = ch;
  encode_png(px.data(), w, h, ch, &img.encoded);
  return img;
}

// Rasterizes the layout's visible triangles: per pixel the covering triangle (or -1) and its
// barycentric coordinates, so mask and textures can be computed per pixel.
struct Raster {
  std::vector<int32_t> tri;
  std::vector<glm::vec3> bary;
};

Raster rasterize(const ViewLayout& v) {
  Raster r;
  const size_t n = size_t{v.width_px} * v.height_px;
  r.tri.assign(n, -1);
  r.bary.assign(n, glm::vec3(0.0f));
  for (size_t t = 0; t + 2 < v.triangles.size(); t += 3) {
    glm::dvec2 p[3];
    for (int k = 0; k < 3; ++k) {
      const uint32_t i = v.triangles[t + static_cast<size_t>(k)];
      p[k] = glm::dvec2(v.vertices_px[2 * i], v.vertices_px[2 * i + 1]);
    }
    const double area = edge(p[0], p[1], p[2]);
    if (std::fabs(area) < 1e-12) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({p[0].x, p[1].x, p[2].x}))));
    const int x1 = std::min(static_cast<int>(v.width_px) - 1, static_cast<int>(std::ceil(std::max({p[0].x, p[1].x, p[2].x}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({p[0].y, p[1].y, p[2].y}))));
    const int y1 = std::min(static_cast<int>(v.height_px) - 1, static_cast<int>(std::ceil(std::max({p[0].y, p[1].y, p[2].y}))));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const glm::dvec2 q(x + 0.5, y + 0.5);
        const double w0 = edge(p[1], p[2], q) / area, w1 = edge(p[2], p[0], q) / area, w2 = edge(p[0], p[1], q) / area;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const size_t idx = static_cast<size_t>(y) * v.width_px + static_cast<size_t>(x);
        r.tri[idx] = static_cast<int32_t>(t / 3);
        r.bary[idx] = glm::vec3(static_cast<float>(w0), static_cast<float>(w1), static_cast<float>(w2));
      }
    }
  }
  return r;
}

}  // namespace

Asset make_synthetic_asset(const SyntheticAssetOptions& options) {
  SyntheticAssetOptions o = options;
  o.prototype_count = std::clamp<uint32_t>(o.prototype_count, 1, 256);
  o.grid_columns = std::clamp<uint32_t>(o.grid_columns, 2, 256);
  o.grid_rows = std::clamp<uint32_t>(o.grid_rows, 2, 256);
  o.layout_width_px = std::clamp<uint32_t>(o.layout_width_px, 8, 4096);
  o.layout_height_px = std::clamp<uint32_t>(o.layout_height_px, 8, 4096);
  o.frame_width_px = std::clamp<uint32_t>(o.frame_width_px, 16, 8192);
  o.frame_height_px = std::clamp<uint32_t>(o.frame_height_px, 16, 8192);
  o.phoneme_class_count = std::clamp<uint32_t>(o.phoneme_class_count, 2, 6);
  const uint32_t cols = o.grid_columns, rows = o.grid_rows;
  const uint32_t L = cols * rows;
  o.mode_count = std::clamp<uint32_t>(o.mode_count, 1, std::min<uint32_t>(3 * L, 64));
  const uint32_t K = o.mode_count, N = o.prototype_count;
  SplitMix rng{o.seed * 0x2545F4914F6CDD1Dull + 12345};

  Asset a;
  a.subject.name = "synthetic";
  a.subject.language = "en";
  a.subject.landmark_markup = "ibug68";
  a.subject.generator = "facet_format synthetic asset (seed " + std::to_string(o.seed) + ")";
  a.frame_rate_hz = 25.0f;
  a.prototype_count = N;
  a.draco_rigid = o.draco_rigid;

  // --- Shape: mouth patch grid, x in [-4, 4] cm, y in [-7, -2] cm, on the ellipsoid. ---
  ShapeModel& s = a.shape;
  s.vertex_count = L;
  s.mode_count = K;
  s.mean.resize(3 * size_t{L});
  std::vector<glm::dvec3> pos(L);
  for (uint32_t r = 0; r < rows; ++r) {
    for (uint32_t c = 0; c < cols; ++c) {
      const double x = -0.04 + 0.08 * c / (cols - 1);
      const double y = -0.02 - 0.05 * r / (rows - 1);
      const uint32_t i = r * cols + c;
      pos[i] = glm::dvec3(x, y, surface_z(x, y));
      s.mean[3 * i] = static_cast<float>(pos[i].x);
      s.mean[3 * i + 1] = static_cast<float>(pos[i].y);
      s.mean[3 * i + 2] = static_cast<float>(pos[i].z);
    }
  }
  // Counter-clockwise seen from +Z (outward).
  for (uint32_t r = 0; r + 1 < rows; ++r) {
    for (uint32_t c = 0; c + 1 < cols; ++c) {
      const uint32_t i00 = r * cols + c, i01 = i00 + 1, i10 = i00 + cols, i11 = i10 + 1;
      s.triangles.insert(s.triangles.end(), {i00, i10, i01, i01, i10, i11});
    }
  }
  // Landmarks: the mouth (48-67) and jaw (4-12) points at their nominal places, each on the
  // nearest unused grid vertex.
  s.landmark_ids.assign(L, -1);
  auto claim = [&](int id, double x, double y) {
    double best = 1e30;
    int best_i = -1;
    for (uint32_t i = 0; i < L; ++i) {
      if (s.landmark_ids[i] != -1) continue;
      const double d = (pos[i].x - x) * (pos[i].x - x) + (pos[i].y - y) * (pos[i].y - y);
      if (d < best) best = d, best_i = static_cast<int>(i);
    }
    if (best_i >= 0) s.landmark_ids[static_cast<size_t>(best_i)] = id;
  };
  for (int k = 0; k < 12; ++k) {  // outer lip 48..59, starting at the right mouth corner
    const double ang = kPi - 2.0 * kPi * k / 12.0;
    claim(48 + k, 0.025 * std::cos(ang), -0.045 + 0.012 * std::sin(ang));
  }
  for (int k = 0; k < 8; ++k) {  // inner lip 60..67
    const double ang = kPi - 2.0 * kPi * k / 8.0;
    claim(60 + k, 0.017 * std::cos(ang), -0.045 + 0.004 * std::sin(ang));
  }
  for (int k = 0; k < 9; ++k) claim(4 + k, -0.04 + 0.01 * k, -0.07);  // jaw 4..12

  // Modes: smooth fields, Gram-Schmidt orthonormalized in double precision.
  std::vector<std::vector<double>> fields;
  for (uint32_t k = 0; k < K; ++k) {
    std::vector<double> f(3 * size_t{L}, 0.0);
    for (uint32_t i = 0; i < L; ++i) {
      const double x = pos[i].x / 0.04, y = (pos[i].y + 0.045) / 0.025;  // both about [-1, 1]
      double dx = 0, dy = 0, dz = 0;
      switch (k) {
        case 0: dy = -std::max(0.0, -y) - 0.2; break;                         // jaw opens
        case 1: dx = x * std::exp(-y * y); break;                              // lips spread
        case 2: dz = std::exp(-(x * x + y * y) * 2.0); break;                  // protrusion
        default: {
          const double fq = 1.0 + (k - 3) / 3;
          const int axis = static_cast<int>((k - 3) % 3);
          const double v = std::sin(kPi * fq * (x + 0.37 * k)) * std::cos(kPi * 0.5 * fq * y + 0.2 * k);
          (axis == 0 ? dx : axis == 1 ? dy : dz) = v;
        }
      }
      f[3 * i] = dx;
      f[3 * i + 1] = dy;
      f[3 * i + 2] = dz;
    }
    for (const auto& g : fields) {
      double d = 0;
      for (size_t j = 0; j < f.size(); ++j) d += f[j] * g[j];
      for (size_t j = 0; j < f.size(); ++j) f[j] -= d * g[j];
    }
    double n2 = 0;
    for (double v : f) n2 += v * v;
    double n = std::sqrt(n2);
    if (n < 1e-9) {  // a degenerate field: replace by a unit vector along one coordinate
      std::fill(f.begin(), f.end(), 0.0);
      f[k % f.size()] = 1.0;
      for (const auto& g : fields) {
        double d = 0;
        for (size_t j = 0; j < f.size(); ++j) d += f[j] * g[j];
        for (size_t j = 0; j < f.size(); ++j) f[j] -= d * g[j];
      }
      n2 = 0;
      for (double v : f) n2 += v * v;
      n = std::sqrt(n2);
    }
    for (double& v : f) v /= n;
    fields.push_back(f);
  }
  s.modes.resize(size_t{K} * 3 * L);
  for (uint32_t k = 0; k < K; ++k)
    for (size_t j = 0; j < 3 * size_t{L}; ++j) s.modes[k * 3 * size_t{L} + j] = static_cast<float>(fields[k][j]);
  // Standard deviations: 6 mm for the jaw, then decreasing (per whole field, in metres).
  s.eigenvalues.resize(K);
  for (uint32_t k = 0; k < K; ++k) {
    const double sd = 0.006 / (1.0 + 0.6 * k);
    s.eigenvalues[k] = static_cast<float>(sd * sd);
  }

  // --- Prototype shape coefficients (standard deviations): prototype 0 is neutral. ---
  a.reference_prototype = 0;
  a.prototype_shape_coefficients.assign(size_t{N} * K, 0.0f);
  a.prototype_frame_ids.resize(N);
  for (uint32_t p = 0; p < N; ++p) {
    a.prototype_frame_ids[p] = 17 * p + static_cast<uint32_t>(o.seed % 11);
    if (p == 0) continue;
    for (uint32_t k = 0; k < K; ++k)
      a.prototype_shape_coefficients[size_t{p} * K + k] = static_cast<float>((rng.uniform() * 2.0 - 1.0) * 2.0 / (1.0 + k));
    // Jaw opening grows with the prototype index so prototypes look different.
    a.prototype_shape_coefficients[size_t{p} * K] = static_cast<float>(-1.0 + 3.0 * p / std::max<uint32_t>(N - 1, 1));
  }

  // --- Cameras and layouts. ---
  a.cameras[0] = make_camera("frontal", 0.0, o.frame_width_px, o.frame_height_px);
  a.cameras[1] = make_camera("half_profile", kHalfProfileYawRad, o.frame_width_px, o.frame_height_px);
  for (int vi = 0; vi < 2; ++vi) {
    ViewLayout& v = a.views[static_cast<size_t>(vi)];
    const Camera& cam = a.cameras[static_cast<size_t>(vi)];
    v.width_px = o.layout_width_px;
    v.height_px = o.layout_height_px;
    std::vector<glm::dvec2> p(L);
    glm::dvec2 lo(1e30), hi(-1e30);
    for (uint32_t i = 0; i < L; ++i) {
      p[i] = project(cam, glm::dvec3(s.mean[3 * i], s.mean[3 * i + 1], s.mean[3 * i + 2]));
      lo = glm::min(lo, p[i]);
      hi = glm::max(hi, p[i]);
    }
    // Crop rectangle with a 4 % margin, scaled so it fills the layout in its larger dimension.
    const glm::dvec2 ext = hi - lo;
    const double scale = std::max(ext.x / (0.92 * v.width_px), ext.y / (0.92 * v.height_px));
    const glm::dvec2 centre = 0.5 * (lo + hi);
    v.scale = scale;
    v.origin_px = {centre.x - 0.5 * v.width_px * scale, centre.y - 0.5 * v.height_px * scale};
    v.vertices_px.resize(2 * size_t{L});
    for (uint32_t i = 0; i < L; ++i) {
      v.vertices_px[2 * i] = static_cast<float>((p[i].x - v.origin_px[0]) / scale);
      v.vertices_px[2 * i + 1] = static_cast<float>((p[i].y - v.origin_px[1]) / scale);
    }
    // Visible triangles: front-facing in the image (y down, so a CCW-outward triangle has
    // negative signed area in pixel coordinates).
    for (size_t t = 0; t < s.triangles.size(); t += 3) {
      const uint32_t i0 = s.triangles[t], i1 = s.triangles[t + 1], i2 = s.triangles[t + 2];
      const glm::dvec2 a2(v.vertices_px[2 * i0], v.vertices_px[2 * i0 + 1]);
      const glm::dvec2 b2(v.vertices_px[2 * i1], v.vertices_px[2 * i1 + 1]);
      const glm::dvec2 c2(v.vertices_px[2 * i2], v.vertices_px[2 * i2 + 1]);
      if (edge(a2, b2, c2) < 0) v.triangles.insert(v.triangles.end(), {i0, i1, i2});
    }
  }

  // --- Images. ---
  const char* view_names[2] = {"frontal", "half_profile"};
  std::vector<uint32_t> tint(N);
  for (uint32_t p = 0; p < N; ++p) tint[p] = static_cast<uint32_t>(rng.next() & 0xFFFFFF);
  for (int vi = 0; vi < 2; ++vi) {
    ViewLayout& v = a.views[static_cast<size_t>(vi)];
    const Raster ras = rasterize(v);
    const size_t W = v.width_px, H = v.height_px;
    // Mask: 255 inside, feathered to 128 on pixels next to the outside.
    std::vector<uint8_t> mask(W * H, 0);
    for (size_t y = 0; y < H; ++y) {
      for (size_t x = 0; x < W; ++x) {
        if (ras.tri[y * W + x] < 0) continue;
        bool border = x == 0 || y == 0 || x + 1 == W || y + 1 == H || ras.tri[y * W + x - 1] < 0 ||
                      ras.tri[y * W + x + 1] < 0 || ras.tri[(y - 1) * W + x] < 0 || ras.tri[(y + 1) * W + x] < 0;
        mask[y * W + x] = border ? 128 : 255;
      }
    }
    v.mask = make_png(std::string(view_names[vi]) + "_mask", mask, v.width_px, v.height_px, 1);
    // Per-pixel position in the mean shape (model-space x, y) by barycentric interpolation.
    std::vector<glm::vec2> xy(W * H, glm::vec2(0.0f));
    for (size_t i = 0; i < W * H; ++i) {
      const int32_t t = ras.tri[i];
      if (t < 0) continue;
      const auto* tri = &v.triangles[static_cast<size_t>(t) * 3];
      glm::vec2 q(0.0f);
      for (int k = 0; k < 3; ++k) q += ras.bary[i][k] * glm::vec2(s.mean[3 * tri[k]], s.mean[3 * tri[k] + 1]);
      xy[i] = q;
    }
    std::vector<uint8_t> rgb(W * H * 3);
    for (uint32_t p = 0; p < N; ++p) {
      const float open = a.prototype_shape_coefficients[size_t{p} * K];  // jaw, in sd
      const float half_gap = std::max(0.0f, 0.002f + 0.002f * open);    // metres
      const float tr = static_cast<float>((tint[p] >> 16) & 0xFF) / 255.0f;
      const float tg = static_cast<float>((tint[p] >> 8) & 0xFF) / 255.0f;
      const float stripe_f = 300.0f + 40.0f * static_cast<float>(p % 7);
      for (size_t i = 0; i < W * H; ++i) {
        const float x = xy[i].x, y = xy[i].y + 0.045f;
        float r = 0.85f, g = 0.64f, b = 0.52f;  // skin
        const float lip_w = 0.025f * (1.0f - 0.3f * std::max(-1.0f, std::min(open, 2.0f)) * 0.3f);
        const float ex = x / lip_w;
        if (ras.tri[i] >= 0 && std::fabs(ex) < 1.0f) {
          const float outer = 0.012f * std::sqrt(1.0f - ex * ex);
          const float inner = half_gap * std::sqrt(1.0f - ex * ex);
          if (std::fabs(y) < inner) {
            r = 0.15f, g = 0.05f, b = 0.06f;  // mouth cavity
            if (std::fabs(y) < 0.4f * inner && std::fabs(ex) < 0.6f) r = g = b = 0.92f;  // teeth
          } else if (std::fabs(y) < outer + inner) {
            r = 0.72f, g = 0.30f, b = 0.32f;  // lips
          }
        }
        const float stripe = 0.04f * std::sin(stripe_f * (x + 0.5f * y));
        r = std::clamp(r + stripe + 0.06f * (tr - 0.5f), 0.0f, 1.0f);
        g = std::clamp(g + stripe + 0.06f * (tg - 0.5f), 0.0f, 1.0f);
        b = std::clamp(b + stripe, 0.0f, 1.0f);
        if (ras.tri[i] < 0) r = g = b = 0.0f;
        rgb[3 * i] = static_cast<uint8_t>(std::lround(r * 255.0f));
        rgb[3 * i + 1] = static_cast<uint8_t>(std::lround(g * 255.0f));
        rgb[3 * i + 2] = static_cast<uint8_t>(std::lround(b * 255.0f));
      }
      char name[64];
      std::snprintf(name, sizeof(name), "%s_prototype_%02u", view_names[vi], p);
      v.prototypes.push_back(make_png(name, rgb, v.width_px, v.height_px, 3));
    }
    // Reference frame: background gradient, the head's silhouette, and the reference prototype
    // pasted through the layout mapping.
    const Camera& cam = a.cameras[static_cast<size_t>(vi)];
    std::vector<uint8_t> ref_px;
    decode_image(v.prototypes[a.reference_prototype], &ref_px);
    const size_t FW = cam.image_width_px, FH = cam.image_height_px;
    std::vector<uint8_t> frame(FW * FH * 3), plate(FW * FH * 3);
    // Camera centre in model space: C = -R^T t.
    const glm::dvec3 cc(-(cam.R[0] * cam.t[0] + cam.R[3] * cam.t[1] + cam.R[6] * cam.t[2]),
                        -(cam.R[1] * cam.t[0] + cam.R[4] * cam.t[1] + cam.R[7] * cam.t[2]),
                        -(cam.R[2] * cam.t[0] + cam.R[5] * cam.t[1] + cam.R[8] * cam.t[2]));
    for (size_t y = 0; y < FH; ++y) {
      for (size_t x = 0; x < FW; ++x) {
        // Ray through the pixel centre (model space), intersected with the ellipsoid.
        const glm::dvec3 dc((x + 0.5 - cam.cx_px) / cam.fx_px, (y + 0.5 - cam.cy_px) / cam.fy_px, 1.0);
        const glm::dvec3 d(cam.R[0] * dc.x + cam.R[3] * dc.y + cam.R[6] * dc.z,
                           cam.R[1] * dc.x + cam.R[4] * dc.y + cam.R[7] * dc.z,
                           cam.R[2] * dc.x + cam.R[5] * dc.y + cam.R[8] * dc.z);
        const glm::dvec3 sc(1.0 / kHeadA, 1.0 / kHeadB, 1.0 / kHeadC);
        const glm::dvec3 o2 = cc * sc, d2 = d * sc;
        const double qa = glm::dot(d2, d2), qb = 2.0 * glm::dot(o2, d2), qc = glm::dot(o2, o2) - 1.0;
        const double disc = qb * qb - 4.0 * qa * qc;
        double r = 0.30 + 0.2 * y / FH, g = 0.35 + 0.2 * y / FH, b = 0.45 + 0.1 * x / FW;
        plate[3 * (y * FW + x)] = static_cast<uint8_t>(std::lround(r * 255.0));
        plate[3 * (y * FW + x) + 1] = static_cast<uint8_t>(std::lround(g * 255.0));
        plate[3 * (y * FW + x) + 2] = static_cast<uint8_t>(std::lround(b * 255.0));
        if (disc >= 0) {
          const double tt = (-qb - std::sqrt(disc)) / (2.0 * qa);
          const glm::dvec3 hit = cc + tt * d;
          const double shade = 0.75 + 0.25 * std::max(0.0, hit.z / kHeadC);
          r = 0.85 * shade, g = 0.64 * shade, b = 0.52 * shade;
        }
        // Layout pixel of this capture pixel.
        const double u = (x + 0.5 - v.origin_px[0]) / v.scale, w = (y + 0.5 - v.origin_px[1]) / v.scale;
        if (u >= 0 && w >= 0 && u < static_cast<double>(W) && w < static_cast<double>(H)) {
          const size_t li = static_cast<size_t>(w) * W + static_cast<size_t>(u);
          if (mask[li] == 255) {
            r = ref_px[3 * li] / 255.0, g = ref_px[3 * li + 1] / 255.0, b = ref_px[3 * li + 2] / 255.0;
          }
        }
        frame[3 * (y * FW + x)] = static_cast<uint8_t>(std::lround(std::clamp(r, 0.0, 1.0) * 255.0));
        frame[3 * (y * FW + x) + 1] = static_cast<uint8_t>(std::lround(std::clamp(g, 0.0, 1.0) * 255.0));
        frame[3 * (y * FW + x) + 2] = static_cast<uint8_t>(std::lround(std::clamp(b, 0.0, 1.0) * 255.0));
      }
    }
    v.reference_frame = make_png(std::string(view_names[vi]) + "_reference_frame", frame, cam.image_width_px,
                                 cam.image_height_px, 3);
    if (o.background_frames)
      v.background_frame = make_png(std::string(view_names[vi]) + "_background_frame", plate, cam.image_width_px,
                                    cam.image_height_px, 3);
  }

  // --- Rigid part: the rest of the head as a coarse ellipsoid cap behind and above the mouth. ---
  RigidPart& rp = a.rigid;
  const uint32_t lat = 8, lon = 12;
  for (uint32_t i = 0; i <= lat; ++i) {
    const double th = kPi * i / lat;  // from the top (+Y) down
    for (uint32_t j = 0; j < lon; ++j) {
      const double ph = 2.0 * kPi * j / lon;
      const glm::dvec3 x(kHeadA * std::sin(th) * std::sin(ph), kHeadB * std::cos(th), kHeadC * std::sin(th) * std::cos(ph));
      rp.positions.insert(rp.positions.end(), {static_cast<float>(x.x), static_cast<float>(x.y), static_cast<float>(x.z)});
      for (int vi = 0; vi < 2; ++vi) {
        const Camera& cam = a.cameras[static_cast<size_t>(vi)];
        const glm::dvec2 pp = project(cam, x);
        auto& uv = vi == 0 ? rp.uv0 : rp.uv1;
        uv.push_back(static_cast<float>(std::clamp(pp.x / cam.image_width_px, 0.0, 1.0)));
        uv.push_back(static_cast<float>(std::clamp(pp.y / cam.image_height_px, 0.0, 1.0)));
      }
      rp.landmark_ids.push_back(-1);
    }
  }
  for (uint32_t i = 0; i < lat; ++i) {
    for (uint32_t j = 0; j < lon; ++j) {
      const uint32_t a0 = i * lon + j, a1 = i * lon + (j + 1) % lon, b0 = a0 + lon, b1 = a1 + lon;
      if (i != 0) rp.triangles.insert(rp.triangles.end(), {a0, b0, a1});
      if (i + 1 != lat) rp.triangles.insert(rp.triangles.end(), {a1, b0, b1});
    }
  }
  // Nose tip (30): the vertex nearest (0, 0, c); the outer eye corners (36, 45).
  auto nearest_rigid = [&](double x, double y, double z) {
    size_t best = 0;
    double bd = 1e30;
    for (size_t i = 0; i < rp.landmark_ids.size(); ++i) {
      const double dx = rp.positions[3 * i] - x, dy = rp.positions[3 * i + 1] - y, dz = rp.positions[3 * i + 2] - z;
      const double d = dx * dx + dy * dy + dz * dz;
      if (d < bd && rp.landmark_ids[i] == -1) bd = d, best = i;
    }
    return best;
  };
  rp.landmark_ids[nearest_rigid(0, 0, kHeadC)] = 30;
  rp.landmark_ids[nearest_rigid(-0.04, 0.03, 0.07)] = 36;
  rp.landmark_ids[nearest_rigid(0.04, 0.03, 0.07)] = 45;

  // --- Phoneme model. ---
  PhonemeModel& ph = a.phonemes;
  const char* all_classes[6] = {"sil", "aa", "iy", "uw", "m", "f"};
  for (uint32_t c = 0; c < o.phoneme_class_count; ++c) ph.class_names.push_back(all_classes[c]);
  ph.silence_class = 0;
  const std::pair<const char*, uint32_t> symbols[] = {
      {"_", 0}, {"_:", 0}, {"a", 1}, {"A:", 1}, {"aI", 1}, {"i:", 2}, {"I", 2}, {"E", 2},
      {"u:", 3}, {"U", 3}, {"O:", 3}, {"m", 4}, {"b", 4}, {"p", 4}, {"f", 5}, {"v", 5}};
  for (const auto& sym : symbols) {
    // Symbols of classes left out fall back to "aa" (a vowel-like default).
    const uint32_t cls = sym.second < o.phoneme_class_count ? sym.second : 1;
    ph.inventory.emplace_back(sym.first, cls);
  }
  const uint32_t C = o.phoneme_class_count;
  ph.parameter_count = K + N;
  ph.means.assign(size_t{C} * ph.parameter_count, 0.0f);
  ph.variances.assign(size_t{C} * ph.parameter_count, 0.0f);
  // Typical jaw / spread / protrusion per class, in standard deviations.
  const float shape_means[6][3] = {{0, 0, 0}, {2.0f, 0, 0}, {0.5f, 1.5f, -0.5f}, {0.3f, -1.5f, 1.5f}, {-0.8f, 0, 0}, {0.2f, 0.3f, -0.3f}};
  for (uint32_t c = 0; c < C; ++c) {
    float* mu = &ph.means[size_t{c} * ph.parameter_count];
    float* var = &ph.variances[size_t{c} * ph.parameter_count];
    for (uint32_t k = 0; k < K; ++k) {
      mu[k] = k < 3 ? shape_means[c][k] : 0.0f;
      var[k] = 0.25f + 0.05f * static_cast<float>(k);
    }
    // Texture weights: most mass on the prototype whose jaw opening is nearest the class mean.
    uint32_t best = 0;
    float bd = 1e30f;
    for (uint32_t p = 0; p < N; ++p) {
      const float d = std::fabs(a.prototype_shape_coefficients[size_t{p} * K] - mu[0]);
      if (d < bd) bd = d, best = p;
    }
    const float rest = N > 1 ? 0.2f / static_cast<float>(N - 1) : 0.0f;
    for (uint32_t p = 0; p < N; ++p) {
      mu[K + p] = N == 1 ? 1.0f : (p == best ? 0.8f : rest);
      var[K + p] = 0.01f;
    }
  }
  ph.smoothness = 2.0f;
  ph.smoothness_order = 2;
  if (o.dominance_model) {
    ph.dominance_targets = ph.means;
    ph.dominance_weights.assign(ph.means.size(), 1.0f);
    if (C > 4)
      for (uint32_t k = 0; k < K; ++k) ph.dominance_weights[size_t{4} * ph.parameter_count + k] = 4.0f;
    for (uint32_t c = 0; c < C; ++c) ph.dominance_timing.insert(ph.dominance_timing.end(), {0.3f, 4.0f, 4.0f});
  }
  if (o.shape_texture && K > 0 && N > 1) {
    for (uint32_t p = 0; p < N; ++p) {
      for (uint32_t k = 0; k < K; ++k) ph.shape_texture_table.push_back(a.prototype_shape_coefficients[size_t{p} * K + k]);
      for (uint32_t q = 0; q < N; ++q) ph.shape_texture_table.push_back(q == p ? 1.0f : 0.0f);
    }
    for (uint32_t k = 0; k < K; ++k) ph.shape_texture_scale.push_back(std::sqrt(a.shape.eigenvalues[k]));
    ph.shape_texture_neighbours = 2;
    ph.shape_texture_blend = 0.5f;
  }
  return a;
}

}  // namespace facet::format
