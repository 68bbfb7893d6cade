// The texture atlas (skin_texture.h).
#include "skin_texture.h"

#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

#include "random.h"

namespace facet::exporter::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Rgb {
  double r, g, b;
};
Rgb mix(const Rgb& a, const Rgb& b, double t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}
Rgb scale(const Rgb& a, double s) { return {a.r * s, a.g * s, a.b * s}; }

// Smooth value noise on an integer lattice.
double value_noise(double x, double y, uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const int64_t ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy);
  double tx = x - fx, ty = y - fy;
  tx = tx * tx * (3 - 2 * tx);
  ty = ty * ty * (3 - 2 * ty);
  const double a = hash01(ix, iy, seed), b = hash01(ix + 1, iy, seed);
  const double c = hash01(ix, iy + 1, seed), d = hash01(ix + 1, iy + 1, seed);
  return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}
double fbm(double x, double y, uint64_t seed, int octaves) {
  double sum = 0, amp = 0.5, norm = 0;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * value_noise(x, y, seed + 101 * o);
    norm += amp;
    x *= 2.03;
    y *= 2.03;
    amp *= 0.5;
  }
  return sum / norm;  // ~[0, 1]
}

double g2(double t, double p, double t0, double p0, double st, double sp) {
  const double a = (t - t0) / st, b = (p - p0) / sp;
  return std::exp(-(a * a + b * b));
}

Rgb skin_texel(const HeadModel& m, int px, int py, double theta, double phi, uint64_t seed) {
  const double tone = m.skin_tone_shift();
  Rgb c{0.87 + 0.04 * tone, 0.67 + 0.04 * tone, 0.55 + 0.03 * tone};
  const double at = std::abs(theta);
  // Low-frequency colour variation and blotches.
  const double n1 = fbm(theta * 7.0, phi * 7.0, seed + 1, 4) - 0.5;
  const double n2 = fbm(theta * 22.0, phi * 22.0, seed + 2, 3) - 0.5;
  c = scale(c, 1.0 + 0.10 * n1 + 0.05 * n2);
  // Redness: cheeks, nose, ears, chin.
  double red = 0.10 * (g2(theta, phi, 0.55, -0.25, 0.22, 0.16) + g2(theta, phi, -0.55, -0.25, 0.22, 0.16));
  red += 0.10 * g2(theta, phi, 0, -0.24, 0.08, 0.06) + 0.08 * g2(at, phi, kPi / 2, -0.03, 0.22, 0.3);
  red += 0.04 * g2(theta, phi, 0, -0.95, 0.25, 0.15);
  c = {c.r * (1 + 0.15 * red), c.g * (1 - 0.55 * red), c.b * (1 - 0.45 * red)};
  // Pores and fine grain.
  const double pore_density = 0.05 + 0.06 * (g2(theta, phi, 0, -0.2, 0.15, 0.15) +
                                             g2(at, phi, 0.5, -0.25, 0.2, 0.15));
  const double h = hash01(px, py, seed + 3);
  if (h < pore_density) c = scale(c, 0.91 - 0.05 * hash01(px, py, seed + 4));
  c = scale(c, 1.0 + 0.025 * (hash01(px, py, seed + 5) - 0.5));
  // Lips.
  const double w = m.mouth_half_width_rad();
  const double x = theta / w, d = phi - HeadModel::kMouthPhi;
  if (std::abs(x) < 1.08 && std::abs(d) < 0.12) {
    const double edge = 0.006;
    double inside = 0;
    if (d >= 0) inside = smoothstep(edge, -edge, d - m.upper_lip_height(x));
    else inside = smoothstep(edge, -edge, -d - m.lower_lip_height(x));
    inside *= smoothstep(1.06, 0.97, std::abs(x));
    const double stripes = 0.06 * (value_noise(theta * 260.0, phi * 30.0, seed + 6) - 0.5);
    Rgb lip{0.74 + stripes, 0.40 + stripes, 0.40 + stripes};
    lip = scale(lip, 1.0 + 0.08 * n2);
    if (std::abs(d) < 0.012) lip = scale(lip, 0.8 + 0.2 * std::abs(d) / 0.012);
    c = mix(c, lip, inside);
  }
  // Nostrils.
  for (int s = -1; s <= 1; s += 2) {
    const double a = (theta - s * 0.062) / 0.028, b = (phi + 0.318) / 0.011;
    const double q = a * a + b * b;
    if (q < 1.4) c = mix(c, Rgb{0.28, 0.13, 0.11}, smoothstep(1.4, 0.8, q));
  }
  // Brows.
  const int side = theta < 0 ? -1 : 1;
  {
    const double t = (at - HeadModel::kBrowInnerTheta) / (HeadModel::kBrowOuterTheta - HeadModel::kBrowInnerTheta);
    if (t > -0.1 && t < 1.1) {
      const double hc = HeadModel::brow_centre_phi(std::clamp(t, 0.0, 1.0));
      const double ht = HeadModel::brow_half_thickness(std::clamp(t, 0.0, 1.0));
      double inside = smoothstep(ht + 0.006, ht - 0.004, std::abs(phi - hc));
      inside *= smoothstep(-0.1, 0.05, t) * smoothstep(1.1, 0.95, t);
      // Hair strokes along the brow (stretched noise).
      const double strand = value_noise(theta * 40.0, phi * 400.0 + theta * 120.0 * side, seed + 7);
      inside *= 0.55 + 0.45 * strand;
      c = mix(c, Rgb{0.22, 0.15, 0.10}, std::min(1.0, inside * 1.2));
    }
  }
  // Eyes.
  {
    const double ex = (m.eye_theta(1) - side * theta) / HeadModel::kEyeHalfWidth;
    const double ey = (phi - HeadModel::kEyePhi) / HeadModel::kEyeUnitPhi;
    if (std::abs(ex) < 1.25 && ey > -1.6 && ey < 2.4) {
      const double up = HeadModel::upper_lid(std::clamp(ex, -1.0, 1.0));
      const double lo = HeadModel::lower_lid(std::clamp(ex, -1.0, 1.0));
      if (std::abs(ex) < 1.0 && ey < up && ey > lo) {
        const double dx = (theta - side * m.eye_theta(1)) * 85.0, dy = (phi - 0.008) * 88.0;  // mm
        const double rr = std::sqrt(dx * dx + dy * dy);
        Rgb e{0.92, 0.89, 0.87};
        e = mix(e, Rgb{0.85, 0.62, 0.60}, smoothstep(0.6, 1.0, std::abs(ex)) * 0.6);
        if (rr < 6.0) {
          const double ang = std::atan2(dy, dx);
          const double streak = value_noise(ang * 12.0, rr * 0.8, seed + 8);
          Rgb iris{0.36 + 0.10 * streak, 0.25 + 0.08 * streak, 0.14 + 0.04 * streak};
          iris = scale(iris, 1.0 - 0.45 * smoothstep(4.6, 5.9, rr));
          e = mix(e, iris, smoothstep(6.0, 5.6, rr));
          if (rr < 2.6) e = mix(e, Rgb{0.04, 0.03, 0.03}, smoothstep(2.6, 2.2, rr));
          if (std::abs(dx + 1.6) < 0.6 && std::abs(dy - 1.8) < 0.6) e = Rgb{0.95, 0.95, 0.95};  // catch light
        }
        e = scale(e, 0.62 + 0.38 * smoothstep(0.0, 0.55, up - ey));
        c = e;
      } else {
        // Lash lines and lid crease.
        const double above = ey - up, below = lo - ey;
        if (std::abs(ex) < 1.08 && above >= 0 && above < 0.20) c = mix(c, Rgb{0.10, 0.07, 0.06}, smoothstep(0.20, 0.08, above));
        if (std::abs(ex) < 1.0 && below >= 0 && below < 0.09) c = mix(c, Rgb{0.30, 0.20, 0.17}, smoothstep(0.09, 0.02, below));
        if (std::abs(ex) < 1.0 && std::abs(above - 0.85) < 0.08) c = scale(c, 0.9);
      }
    }
  }
  // Hair.
  const double hl = HeadModel::hairline_phi(at);
  if (phi > hl - 0.05) {
    const double strand = value_noise(theta * 300.0, phi * 18.0, seed + 9);
    const double coarse = fbm(theta * 9.0, phi * 3.0, seed + 10, 3);
    Rgb hair{0.20 + 0.10 * strand * coarse, 0.13 + 0.07 * strand * coarse, 0.09 + 0.04 * strand * coarse};
    double cover = smoothstep(hl - 0.02, hl + 0.05, phi);
    if (cover < 1 && cover > 0) cover = cover > hash01(px, py, seed + 11) ? 1.0 : cover * 0.5;
    c = mix(c, hair, cover);
  }
  return c;
}

Rgb inner_texel(const HeadModel&, int px, int py, uint64_t seed) {
  const int y = py, x = px;
  if (x < HeadModel::kTeethWidth) {
    const bool lower = y >= HeadModel::kLowerTeethY0;
    const double t = (y - (lower ? HeadModel::kLowerTeethY0 : HeadModel::kUpperTeethY0) + 0.5) / HeadModel::kTeethRows;
    const double s = (x + 0.5) / HeadModel::kTeethWidth * 2.0 - 1.0;
    // Gum part.
    const bool gum = lower ? t > 0.38 : t < 0.38;
    const Rgb gum_col{0.80, 0.47, 0.47};
    if (gum) return scale(gum_col, 0.95 + 0.1 * value_noise(x * 0.2, y * 0.2, seed + 20));
    // Position along the arch in mm from the centre (arc length of x = 24.5 s, z = -26 s^2 mm).
    const double as = std::abs(s);
    double len = 0;
    const int steps = 24;
    for (int k = 0; k < steps; ++k) {
      const double ss = as * (k + 0.5) / steps;
      len += std::sqrt(24.5 * 24.5 + (52.0 * ss) * (52.0 * ss)) * as / steps;
    }
    const double upper_w[6] = {8.5, 6.5, 7.5, 7.0, 7.0, 10.0};
    const double lower_w[6] = {5.5, 6.0, 7.0, 7.0, 7.0, 11.0};
    const double* wd = lower ? lower_w : upper_w;
    double start = 0, q = 0;
    int tooth = 0;
    for (; tooth < 6; ++tooth) {
      if (len < start + wd[tooth] || tooth == 5) {
        q = std::clamp((len - start) / wd[tooth], 0.0, 1.0);
        break;
      }
      start += wd[tooth];
    }
    const double edge_dist = lower ? t : 1.0 - t;   // 0 at the biting edge
    const double gum_dist = lower ? 0.38 - t : t - 0.38;
    Rgb tooth_col{0.93, 0.90, 0.82};
    tooth_col = mix(tooth_col, Rgb{0.86, 0.80, 0.66}, smoothstep(0.25, 0.0, gum_dist) * 0.7);
    tooth_col = mix(tooth_col, Rgb{0.80, 0.82, 0.85}, smoothstep(0.12, 0.0, edge_dist) * 0.5);
    const double sep = std::min(q, 1.0 - q);
    tooth_col = scale(tooth_col, 0.62 + 0.38 * smoothstep(0.0, 0.08, sep));
    // Rounded corners at the biting edge show the dark mouth between the teeth.
    const double cr = 0.22;
    if (sep < cr && edge_dist < cr) {
      const double a = (cr - sep) / cr, b = (cr - edge_dist) / cr;
      if (a * a + b * b > 1.0) return Rgb{0.10, 0.04, 0.04};
    }
    return tooth_col;
  }
  if (x < HeadModel::kMucosaX0) {
    const double u = (x - HeadModel::kTongueX0 + 0.5) / HeadModel::kTongueWidth * 2.0 - 1.0;
    const double v = (y - HeadModel::kSkinRows + 0.5) / (HeadModel::kAtlasHeight - HeadModel::kSkinRows);
    Rgb c{0.80, 0.44, 0.45};
    c = scale(c, 1.0 - 0.35 * smoothstep(0.4, 1.0, v));
    c = scale(c, 1.0 - 0.12 * std::exp(-std::pow(u / 0.06, 2.0)));
    if (hash01(x, y, seed + 21) < 0.12) c = scale(c, 1.08);
    c = scale(c, 0.95 + 0.1 * value_noise(x * 0.15, y * 0.15, seed + 22));
    return c;
  }
  const double v = (y - HeadModel::kSkinRows + 0.5) / (HeadModel::kAtlasHeight - HeadModel::kSkinRows);
  Rgb c = mix(Rgb{0.70, 0.36, 0.37}, Rgb{0.24, 0.08, 0.08}, smoothstep(0.0, 0.55, v));
  c = mix(c, Rgb{0.09, 0.03, 0.03}, smoothstep(0.55, 0.9, v));
  return scale(c, 0.96 + 0.08 * value_noise(x * 0.1, y * 0.1, seed + 23));
}

}  // namespace

Texture make_head_atlas(const HeadModel& model, uint64_t seed, int threads) {
  Texture t;
  t.width = HeadModel::kAtlasWidth;
  t.height = HeadModel::kAtlasHeight;
  t.rgb.resize(static_cast<size_t>(t.width) * t.height * 3);
  auto rows = [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < t.width; ++x) {
        Rgb c;
        if (y < HeadModel::kSkinRows) {
          const double theta = (x + 0.5) / t.width * 2 * kPi - kPi;
          const double phi = HeadModel::kPhiTop - (y + 0.5) / HeadModel::kSkinRows * (HeadModel::kPhiTop - HeadModel::kPhiBottom);
          c = skin_texel(model, x, y, theta, phi, seed);
        } else {
          c = inner_texel(model, x, y, seed);
        }
        uint8_t* p = &t.rgb[(static_cast<size_t>(y) * t.width + x) * 3];
        p[0] = static_cast<uint8_t>(std::clamp(c.r, 0.0, 1.0) * 255.0 + 0.5);
        p[1] = static_cast<uint8_t>(std::clamp(c.g, 0.0, 1.0) * 255.0 + 0.5);
        p[2] = static_cast<uint8_t>(std::clamp(c.b, 0.0, 1.0) * 255.0 + 0.5);
      }
  };
  threads = std::max(1, threads);
  std::vector<std::thread> pool;
  for (int k = 0; k < threads; ++k)
    pool.emplace_back(rows, t.height * k / threads, t.height * (k + 1) / threads);
  for (auto& th : pool) th.join();
  return t;
}

}  // namespace facet::exporter::synth
