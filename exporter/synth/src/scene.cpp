// The scene of the synthetic subject (scene.h).
#include "scene.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "random.h"

namespace facet::exporter::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kCameraDistance_m = 0.80;
// Focal length per pixel of image height (1250 px at 480 rows: the head fills about 80 % of it).
constexpr double kFocalPerRow = 1250.0 / 480.0;

struct Light {
  Vec3 direction;     // towards the light, world space
  double rgb[3];
};

// A warm key light from the upper left of the frontal camera, a cool fill from the right, a faint
// rim from behind, and sky-like ambient light.
const Light kLights[3] = {
    {normalize(Vec3(-0.55, 0.55, 0.75)), {0.78, 0.74, 0.68}},
    {normalize(Vec3(0.80, 0.05, 0.45)), {0.26, 0.28, 0.32}},
    {normalize(Vec3(0.10, 0.50, -0.85)), {0.20, 0.20, 0.22}},
};
constexpr double kAmbient[3] = {0.24, 0.24, 0.27};

}  // namespace

PinholeCamera orbit_camera(double yaw_deg, int width, int height) {
  PinholeCamera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = kFocalPerRow * height;
  c.cx = 0.5 * width;
  c.cy = 0.5 * height;
  // Frontal camera: x = +X, y = -Y, z = -Z (it looks along -Z at the face). Yawed: turned about +Y.
  Mat3 flip;
  flip.m[4] = -1;
  flip.m[8] = -1;
  const Mat3 turn = rot_y(yaw_deg * kPi / 180.0);
  c.R = flip * turn.transposed();
  const Vec3 centre = turn * Vec3(0, 0, kCameraDistance_m);
  c.t = (c.R * centre) * -1.0;
  return c;
}

HeadMotion::HeadMotion(uint64_t seed) {
  SplitMix rng(seed * 0xD1B54A32D192ED03ull + 5);
  // yaw, pitch, roll (radians), tx, ty, tz (metres): amplitudes of the slowest wave.
  const double amp[6] = {0.030, 0.022, 0.014, 0.0025, 0.0020, 0.0030};
  for (int d = 0; d < 6; ++d)
    for (int k = 0; k < 3; ++k) {
      Wave& w = waves_[d][k];
      w.amplitude = amp[d] * (0.35 + 0.4 * rng.uniform()) / (1.0 + k);
      w.frequency = (0.07 + 0.12 * rng.uniform()) * (1.0 + 1.7 * k);
      w.phase = 2 * kPi * rng.uniform();
    }
}

HeadPose HeadMotion::at(double t) const {
  double v[6] = {};
  for (int d = 0; d < 6; ++d)
    for (const Wave& w : waves_[d]) v[d] += w.amplitude * std::sin(2 * kPi * w.frequency * t + w.phase);
  HeadPose p;
  p.yaw = v[0];
  p.pitch = v[1];
  p.roll = v[2];
  p.translation = Vec3(v[3], v[4], v[5]);
  return p;
}

std::vector<uint8_t> make_backdrop(int width, int height, int view, uint64_t seed) {
  std::vector<uint8_t> rgb(static_cast<size_t>(width) * height * 3);
  const uint64_t s = seed * 31 + static_cast<uint64_t>(view) * 7 + 3;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double fy = (y + 0.5) / height, fx = (x + 0.5) / width;
      // Coarse mottling: bilinear value noise on a 12 x 9 lattice.
      const double gx = fx * 12, gy = fy * 9;
      const int ix = static_cast<int>(gx), iy = static_cast<int>(gy);
      const double tx = gx - ix, ty = gy - iy;
      const double n = (1 - ty) * ((1 - tx) * hash01(ix, iy, s) + tx * hash01(ix + 1, iy, s)) +
                       ty * ((1 - tx) * hash01(ix, iy + 1, s) + tx * hash01(ix + 1, iy + 1, s));
      const double vignette = 1.0 - 0.25 * ((fx - 0.5) * (fx - 0.5) + (fy - 0.45) * (fy - 0.45));
      const double shade = (0.80 - 0.22 * fy + 0.05 * (n - 0.5)) * vignette;
      uint8_t* p = &rgb[(static_cast<size_t>(y) * width + x) * 3];
      p[0] = static_cast<uint8_t>(std::clamp(shade * 0.62, 0.0, 1.0) * 255 + 0.5);
      p[1] = static_cast<uint8_t>(std::clamp(shade * 0.68, 0.0, 1.0) * 255 + 0.5);
      p[2] = static_cast<uint8_t>(std::clamp(shade * 0.74, 0.0, 1.0) * 255 + 0.5);
    }
  return rgb;
}

void vertex_normals(const std::vector<Vec3>& pos, const HeadModel& model, std::vector<Vec3>* normals) {
  normals->assign(pos.size(), Vec3());
  for (const std::vector<uint32_t>* list : {&model.closed_triangles(), &model.open_triangles()}) {
    const std::vector<uint32_t>& idx = *list;
    for (size_t i = 0; i + 2 < idx.size(); i += 3) {
      const Vec3& a = pos[idx[i]];
      const Vec3 n = cross(pos[idx[i + 1]] - a, pos[idx[i + 2]] - a);
      (*normals)[idx[i]] += n;
      (*normals)[idx[i + 1]] += n;
      (*normals)[idx[i + 2]] += n;
    }
  }
  for (Vec3& n : *normals) n = normalize(n);
}

bool project(const PinholeCamera& c, const Vec3& w, double* x, double* y, double* depth) {
  const Vec3 p = c.R * w + c.t;
  *depth = p.z;
  if (p.z <= 1e-6) return false;
  *x = c.fx * p.x / p.z + c.cx;
  *y = c.fy * p.y / p.z + c.cy;
  return true;
}

ViewRenderer::ViewRenderer(const HeadModel& model, const Texture& atlas) : model_(model), atlas_(atlas) {}

void ViewRenderer::render(const std::vector<Vec3>& world, const std::vector<Vec3>& normals, const PinholeCamera& cam,
                          const std::vector<uint8_t>& backdrop, std::vector<uint8_t>* bgr) {
  const size_t n = world.size();
  vertices_.resize(n);
  const Vec3 eye = cam.centre();
  const std::vector<float>& uv = model_.uv();
  const std::vector<float>& ao = model_.occlusion();
  const std::vector<uint8_t>& skin = model_.is_skin();
  double minx = std::numeric_limits<double>::infinity(), miny = minx, maxx = -minx, maxy = -minx;
  for (size_t i = 0; i < n; ++i) {
    RasterVertex& rv = vertices_[i];
    const Vec3 p = cam.R * world[i] + cam.t;
    if (p.z <= 1e-6) {
      rv.inv_w = 0;
      continue;
    }
    rv.inv_w = static_cast<float>(1.0 / p.z);
    const double x = cam.fx * p.x / p.z + cam.cx, y = cam.fy * p.y / p.z + cam.cy;
    rv.x = static_cast<float>(x);
    rv.y = static_cast<float>(y);
    minx = std::min(minx, x);
    maxx = std::max(maxx, x);
    miny = std::min(miny, y);
    maxy = std::max(maxy, y);
    rv.u = uv[2 * i];
    rv.v = uv[2 * i + 1];
    Vec3 nn = normals[i];
    const Vec3 to_eye = normalize(eye - world[i]);
    if (dot(nn, to_eye) < 0 && !skin[i]) nn = nn * -1.0;   // double-sided inner parts face the camera
    const double occ = ao[i];
    double diffuse[3] = {kAmbient[0] * occ, kAmbient[1] * occ, kAmbient[2] * occ};
    double spec = 0;
    for (int k = 0; k < 3; ++k) {
      const Light& L = kLights[k];
      const double d = dot(nn, L.direction);
      // Wrapped diffuse: light bleeds a little further round in red (a cheap subsurface look).
      const double wr = std::max(0.0, (d + 0.25) / 1.25), wg = std::max(0.0, (d + 0.10) / 1.10);
      const double wb = std::max(0.0, (d + 0.08) / 1.08);
      diffuse[0] += L.rgb[0] * wr * (0.35 + 0.65 * occ);
      diffuse[1] += L.rgb[1] * wg * (0.35 + 0.65 * occ);
      diffuse[2] += L.rgb[2] * wb * (0.35 + 0.65 * occ);
      if (k == 0 && d > 0) {
        const Vec3 h = normalize(L.direction + to_eye);
        // max(0, n.h)^28 on skin, ^60 elsewhere, by squaring.
        const double c1 = std::max(0.0, dot(nn, h)), c2 = c1 * c1, c4 = c2 * c2, c8 = c4 * c4, c16 = c8 * c8;
        spec = (skin[i] ? c16 * c8 * c4 : c16 * c16 * c16 * c8 * c4) * occ;
      }
    }
    const double ks = skin[i] ? 0.10 : 0.22;
    for (int ch = 0; ch < 3; ++ch) {
      rv.mul[ch] = static_cast<float>(std::min(1.6, diffuse[ch]));
      rv.add[ch] = static_cast<float>(ks * spec * kLights[0].rgb[ch]);
    }
  }
  const int w = cam.width, h = cam.height;
  PixelRect rect;
  if (maxx >= minx) {
    rect.x0 = static_cast<int>(std::floor(minx)) - 2;
    rect.y0 = static_cast<int>(std::floor(miny)) - 2;
    rect.x1 = static_cast<int>(std::ceil(maxx)) + 2;
    rect.y1 = static_cast<int>(std::ceil(maxy)) + 2;
  }
  raster_.begin(w, h, &backdrop, rect);
  // The backdrop, as BGR, outside the rectangle that resolve() writes.
  const PixelRect& r = raster_.rect();
  auto copy = [&](int y, int x0, int x1) {
    const uint8_t* src = &backdrop[(static_cast<size_t>(y) * w + x0) * 3];
    uint8_t* dst = &(*bgr)[(static_cast<size_t>(y) * w + x0) * 3];
    for (int x = x0; x < x1; ++x, src += 3, dst += 3) {
      dst[0] = src[2];
      dst[1] = src[1];
      dst[2] = src[0];
    }
  };
  for (int y = 0; y < h; ++y) {
    if (y < r.y0 || y >= r.y1 || r.x0 >= r.x1) {
      copy(y, 0, w);
    } else {
      copy(y, 0, r.x0);
      copy(y, r.x1, w);
    }
  }
  raster_.draw(vertices_, model_.closed_triangles(), &atlas_, CullMode::kBack);
  raster_.draw(vertices_, model_.open_triangles(), &atlas_, CullMode::kNone);
  raster_.resolve(bgr->data());
}

}  // namespace facet::exporter::synth
