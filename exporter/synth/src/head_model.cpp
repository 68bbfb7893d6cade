// The procedural head (head_model.h).
#include "head_model.h"

#include <algorithm>
#include <cmath>

#include "random.h"

namespace facet::exporter::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

double gauss2(double t, double p, double t0, double p0, double st, double sp) {
  const double a = (t - t0) / st, b = (p - p0) / sp;
  return std::exp(-(a * a + b * b));
}

Vec3 direction(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(phi), std::cos(theta) * std::cos(phi)};
}

// Jaw opening at jaw_open = 1, radians (about 2 cm at the incisors).
constexpr double kJawMaxRad = 0.24;

}  // namespace

double HeadModel::upper_lid(double ex) {
  const double q = std::max(0.0, 1.0 - ex * ex);
  // Highest a little towards the inner corner (ex > 0 is inner).
  return 1.0 * std::pow(q, 0.8) * (1.0 + 0.12 * ex);
}
double HeadModel::lower_lid(double ex) {
  const double q = std::max(0.0, 1.0 - ex * ex);
  return -0.62 * std::pow(q, 0.9) * (1.0 - 0.1 * ex);
}
double HeadModel::brow_centre_phi(double t) { return 0.175 + 0.035 * std::sin(kPi * std::min(1.0, t * 1.15)); }
double HeadModel::brow_half_thickness(double t) { return 0.028 * (1.0 - 0.55 * t); }

double HeadModel::hairline_phi(double at) {
  // Front hairline high on the forehead, down at the temples, a sideburn before the ear, above the
  // ear, and down to the nape behind.
  double h = 0.72 - 0.40 * smoothstep(0.55, 1.15, at);
  h -= 0.35 * std::exp(-std::pow((at - 1.30) / 0.06, 2.0));
  h -= 0.77 * smoothstep(1.75, 2.2, at);
  return h;
}

double HeadModel::upper_lip_height(double x) const {
  const double ax = std::abs(x);
  if (ax >= 1) return 0.004;
  const double q = 1 - x * x;
  const double bow = std::exp(-std::pow((ax - 0.2) / 0.12, 2.0)) - 0.7 * std::exp(-std::pow(x / 0.07, 2.0));
  return std::max(0.004, 0.072 * lips_ * std::pow(q, 0.55) + 0.010 * bow * q);
}

double HeadModel::lower_lip_height(double x) const {
  const double ax = std::abs(x);
  if (ax >= 1) return 0.004;
  return std::max(0.004, 0.092 * lips_ * std::pow(1 - x * x, 0.65));
}

double HeadModel::rest_radius(double theta, double phi) const {
  const Vec3 d = direction(theta, phi);
  const double a = width_ * (1.0 - 0.20 * smoothstep(-0.2, -1.1, phi));
  const double b = d.y > 0 ? height_up_ : height_down_;
  const double c = d.z > 0 ? depth_front_ * (1.0 + 0.06 * smoothstep(-0.3, -1.0, phi)) : depth_back_;
  double r = 1.0 / std::sqrt((d.x / a) * (d.x / a) + (d.y / b) * (d.y / b) + (d.z / c) * (d.z / c));
  const double at = std::abs(theta);
  if (at < 1.6) {
    const double t = theta, p = phi;
    // Nose: a ridge from the root to the tip, a steep underside down to the base.
    const double root = 0.03, tip = -0.24, base = -0.32;
    if (p < root + 0.12 && p > base - 0.12) {
      const double u = std::clamp((root - p) / (root - tip), 0.0, 1.0);
      double h;
      if (p >= tip) {
        h = (0.004 + 0.021 * std::pow(u, 1.3)) * smoothstep(root + 0.10, root - 0.02, p);
      } else {
        const double fall = 1.0 - smoothstep(tip, base, p);
        h = 0.025 * std::pow(fall, 1.6) + 0.003 * (1.0 - smoothstep(base, base - 0.1, p));
      }
      const double sigma = 0.05 + 0.045 * u;
      r += nose_ * h * std::exp(-(t / sigma) * (t / sigma));
    }
    r += nose_ * 0.003 * gauss2(t, p, 0, tip + 0.01, 0.06, 0.05);
    r += nose_ * 0.009 * (gauss2(t, p, 0.13, -0.27, 0.05, 0.04) + gauss2(t, p, -0.13, -0.27, 0.05, 0.04));
    // Eyes: sockets, eyeballs, upper lid fold, brow ridge, glabella.
    for (int s = -1; s <= 1; s += 2) {
      const double et = s * eye_theta_;
      r -= 0.012 * gauss2(t, p, et, 0.01, 0.17, 0.10);
      r += 0.0065 * gauss2(t, p, et, 0.0, 0.11, 0.06);
      r += 0.0015 * gauss2(t, p, et, 0.075, 0.13, 0.03);
      r += 0.0075 * gauss2(t, p, s * 0.62, -0.15, 0.22, 0.11);   // cheekbone
      r -= 0.0025 * gauss2(t, p, s * 0.66, -0.45, 0.16, 0.12);   // cheek hollow
      r -= 0.003 * gauss2(t, p, s * 1.05, 0.22, 0.15, 0.15);     // temple
      r += 0.0018 * gauss2(t, p, s * 0.36, -0.52, 0.07, 0.09);   // fullness beside the mouth corner
    }
    r += 0.0045 * std::exp(-std::pow((p - 0.16) / 0.07, 2.0)) * (1.0 - smoothstep(0.45, 0.8, at));
    r += 0.002 * gauss2(t, p, 0, 0.1, 0.08, 0.06);
    // Chin and the groove above it; philtrum.
    r += chin_ * 0.011 * gauss2(t, p, 0, -0.98, 0.24, 0.13);
    r -= 0.0028 * gauss2(t, p, 0, -0.76, 0.22, 0.045);
    r -= 0.0012 * gauss2(t, p, 0, kMouthPhi + 0.17, 0.022, 0.09);
    // Lips: vermilion bulges and the rim that curls into the mouth.
    const double x = t / mouth_half_theta_, dd = p - kMouthPhi;
    if (std::abs(x) < 1.0) {
      const double shape = std::sqrt(1.0 - x * x);
      if (dd >= 0) {
        const double tt = dd / upper_lip_height(x);
        r += 0.0036 * lips_ * std::exp(-std::pow((tt - 0.55) / 0.5, 2.0)) * shape;
      } else {
        const double tt = -dd / lower_lip_height(x);
        r += 0.0048 * lips_ * std::exp(-std::pow((tt - 0.5) / 0.5, 2.0)) * shape;
      }
      const double q = 1.0 - std::min(1.0, std::abs(dd) / 0.028);
      r -= 0.0035 * q * q * std::pow(1.0 - x * x, 0.35);
    }
  }
  // Under the jaw the surface turns in towards the neck, so that the jaw line is an occluding
  // contour from the front and from the side (the jaw outline of the landmarks), as on a real head.
  {
    const double jaw_line = -1.06 + 0.50 * smoothstep(0.15, 1.35, at) - 0.30 * smoothstep(1.5, 2.6, at);
    const double under = smoothstep(jaw_line, jaw_line - 0.24, phi);
    r += (0.060 - r) * 0.85 * under;
  }
  // A little volume where the hair is.
  r += 0.005 * smoothstep(hairline_phi(at) - 0.02, hairline_phi(at) + 0.08, phi);
  return r;
}

Vec3 HeadModel::rest_point(double theta, double phi) const { return direction(theta, phi) * rest_radius(theta, phi); }

DeformCoefficients HeadModel::skin_coefficients(double theta, double phi, int side) const {
  DeformCoefficients c;
  const double x = theta / mouth_half_theta_, ax = std::abs(x), d = phi - kMouthPhi;
  const int s = side != 0 ? side : (d >= 0 ? 1 : -1);
  const double H = (1.0 - smoothstep(0.8, 2.2, ax)) * (1.0 - smoothstep(0.06, 0.36, std::abs(d)));
  c.horizontal = static_cast<float>(H);
  c.z_spread = static_cast<float>(std::min(1.0, x * x) * H);
  c.z_round = static_cast<float>((1.0 - smoothstep(0.5, 1.5, ax)) * (1.0 - smoothstep(0.04, 0.25, std::abs(d))));
  const double shape = ax < 1 ? std::sqrt(1 - x * x) : 0.0;
  if (s > 0) c.upper_raise = static_cast<float>((1.0 - smoothstep(0.0, 0.22, d)) * shape);
  else c.lower_drop = static_cast<float>((1.0 - smoothstep(0.0, 0.2, -d)) * shape);
  double w = 0, wc = 0;
  if (ax < 1) {
    const double k = smoothstep(0.3, 1.0, ax), gap = 1.0 - k;
    if (s < 0) {
      const double a = 1.0 - 0.5 * k;
      w = a + (1.0 - a) * smoothstep(0.0, 0.25, -d);
      wc = -0.65 * gap * (1.0 - smoothstep(0.0, 0.18, -d));
    } else {
      w = 0.5 * k * (1.0 - smoothstep(0.0, 0.12, d));
      wc = 0.35 * gap * (1.0 - smoothstep(0.0, 0.15, d));
    }
  } else {
    const double c0 = 0.5 * (1.0 - smoothstep(1.0, 2.2, ax));
    if (s < 0) w = c0 + (1.0 - c0) * smoothstep(0.0, 0.25 + 0.15 * (ax - 1.0), -d);
    else w = c0 * (1.0 - smoothstep(0.0, 0.12, d));
  }
  const double back = 1.0 - smoothstep(1.3, 1.8, std::abs(theta));
  c.jaw = static_cast<float>(w * back);
  c.jaw_closure = static_cast<float>(wc * back);
  return c;
}

Vec3 HeadModel::apply(const Vec3& rest, const DeformCoefficients& c, const Articulation& a) const {
  Vec3 p = rest;
  p.x += p.x * (0.16 * a.lip_spread - 0.30 * a.lip_round) * c.horizontal;
  p.z += -0.004 * a.lip_spread * c.z_spread + 0.008 * a.lip_round * c.z_round;
  p.y += (0.0028 * a.teeth_show + 0.0010 * a.lip_spread) * c.upper_raise - 0.0028 * a.teeth_show * c.lower_drop;
  p.y += 0.011 * a.tongue_height * c.tongue;
  p.z += 0.014 * a.tongue_protrusion * c.tongue;
  const double w = c.jaw + a.lip_closure * c.jaw_closure;
  if (w != 0 && a.jaw_open != 0) {
    const double angle = w * a.jaw_open * kJawMaxRad;
    const double cs = std::cos(angle), sn = std::sin(angle);
    const double y = p.y - jaw_pivot_.y, z = p.z - jaw_pivot_.z;
    p.y = jaw_pivot_.y + y * cs - z * sn;
    p.z = jaw_pivot_.z + y * sn + z * cs;
  }
  return p;
}

Vec3 HeadModel::surface_point(double theta, double phi, int side, const Articulation& a) const {
  return apply(rest_point(theta, phi), skin_coefficients(theta, phi, side), a);
}

void HeadModel::add_vertex(const Vec3& p, float u, float v, float ao, const DeformCoefficients& c, bool skin) {
  rest_.push_back(p);
  uv_.push_back(u);
  uv_.push_back(v);
  ao_.push_back(ao);
  coeff_.push_back(c);
  skin_.push_back(skin ? 1 : 0);
}

HeadModel::HeadModel(uint64_t seed) {
  SplitMix rng(seed * 0x9E3779B97F4A7C15ull + 17);
  auto vary = [&rng](double amount) { return 1.0 + amount * (2.0 * rng.uniform() - 1.0); };
  width_ *= vary(0.04);
  height_up_ *= vary(0.03);
  height_down_ *= vary(0.03);
  depth_front_ *= vary(0.03);
  nose_ = vary(0.10);
  lips_ = vary(0.08);
  chin_ = vary(0.15);
  tone_ = 2.0 * rng.uniform() - 1.0;
  mouth_half_theta_ = 0.28 * vary(0.05);
  eye_theta_ = 0.37 * vary(0.03);
  build_head_grid();
  build_ears();
  build_neck();
  build_mouth_interior();
}

void HeadModel::build_head_grid() {
  constexpr int kCols = 160;
  // Columns: denser in front (theta = pi (s + 2 s^3) / 3).
  std::vector<double> thetas(kCols + 1);
  for (int j = 0; j <= kCols; ++j) {
    const double s = -1.0 + 2.0 * j / kCols;
    thetas[j] = kPi * (s + 2.0 * s * s * s) / 3.0;
  }
  // Rows: denser around the mouth and the eyes, one row exactly on the mouth line.
  const double phi_bottom = -1.40, phi_top = 1.50;
  const int kSteps = 4000;
  std::vector<double> cumulative(kSteps + 1, 0.0);
  auto density = [](double p) {
    return 1.0 + 2.6 * std::exp(-std::pow((p - kMouthPhi) / 0.22, 2.0)) + 0.9 * std::exp(-std::pow(p / 0.3, 2.0));
  };
  for (int k = 1; k <= kSteps; ++k) {
    const double p = phi_bottom + (phi_top - phi_bottom) * (k - 0.5) / kSteps;
    cumulative[k] = cumulative[k - 1] + density(p);
  }
  constexpr int kRows = 120;
  std::vector<double> phis(kRows);
  for (int i = 0; i < kRows; ++i) {
    const double target = cumulative[kSteps] * i / (kRows - 1);
    const int k = static_cast<int>(std::lower_bound(cumulative.begin(), cumulative.end(), target) - cumulative.begin());
    phis[i] = phi_bottom + (phi_top - phi_bottom) * std::min(k, kSteps) / kSteps;
  }
  int m = 0;
  for (int i = 0; i < kRows; ++i)
    if (std::abs(phis[i] - kMouthPhi) < std::abs(phis[m] - kMouthPhi)) m = i;
  phis[m] = kMouthPhi;

  const float skin_v = static_cast<float>(kSkinRows) / kAtlasHeight;
  auto skin_ao = [this](double t, double p) {
    double ao = 1.0;
    for (int s = -1; s <= 1; s += 2) ao -= 0.10 * gauss2(t, p, s * eye_theta_, 0.03, 0.13, 0.07);
    ao -= 0.12 * (gauss2(t, p, 0.30, kMouthPhi, 0.04, 0.04) + gauss2(t, p, -0.30, kMouthPhi, 0.04, 0.04));
    ao -= 0.10 * gauss2(t, p, 0, -0.34, 0.12, 0.03);
    return static_cast<float>(ao);
  };
  const uint32_t base = static_cast<uint32_t>(rest_.size());
  for (int i = 0; i < kRows; ++i)
    for (int j = 0; j <= kCols; ++j) {
      const double t = j == kCols ? kPi : thetas[j], p = phis[i];
      const float u = static_cast<float>((t + kPi) / (2 * kPi));
      const float v = static_cast<float>((kPhiTop - p) / (kPhiTop - kPhiBottom)) * skin_v;
      add_vertex(rest_point(t, p), u, v, skin_ao(t, p), skin_coefficients(t, p, i == m ? 1 : 0), true);
    }
  auto grid = [base](int i, int j) { return base + static_cast<uint32_t>(i * (kCols + 1) + j); };
  // Slit columns (strictly inside the mouth corners) get a lower-rim copy of row m.
  int j_first = -1, j_last = -1;
  for (int j = 0; j <= kCols; ++j)
    if (std::abs(thetas[j]) < mouth_half_theta_) {
      if (j_first < 0) j_first = j;
      j_last = j;
    }
  std::vector<uint32_t> lower(kCols + 1);
  for (int j = 0; j <= kCols; ++j) lower[j] = grid(m, j);
  for (int j = j_first; j <= j_last; ++j) {
    lower[j] = static_cast<uint32_t>(rest_.size());
    const double t = thetas[j];
    add_vertex(rest_point(t, kMouthPhi), uv_[grid(m, j) * 2], uv_[grid(m, j) * 2 + 1], ao_[grid(m, j)],
               skin_coefficients(t, kMouthPhi, -1), true);
  }
  for (int i = 0; i + 1 < kRows; ++i)
    for (int j = 0; j < kCols; ++j) {
      const uint32_t a = grid(i, j), b = grid(i, j + 1);
      const uint32_t c = (i + 1 == m) ? lower[j] : grid(i + 1, j);
      const uint32_t d = (i + 1 == m) ? lower[j + 1] : grid(i + 1, j + 1);
      closed_.insert(closed_.end(), {a, b, c, b, d, c});
    }
  // Skirts: the inner, wet side of each lip, two rows curling into the mouth.
  const int jl = j_first - 1, jr = j_last + 1;
  for (int side = 1; side >= -1; side -= 2) {
    std::vector<uint32_t> prev;
    for (int j = jl; j <= jr; ++j) prev.push_back(side > 0 ? grid(m, j) : lower[j]);
    for (int k = 1; k <= 2; ++k) {
      std::vector<uint32_t> row;
      for (int j = jl; j <= jr; ++j) {
        const double t = thetas[j], x = t / mouth_half_theta_;
        const double shape = std::abs(x) < 1 ? std::sqrt(1 - x * x) : 0.0;
        const Vec3 rim = rest_point(t, kMouthPhi);
        const Vec3 p = rim + Vec3(0, side * 0.0016 * k * shape, -0.0036 * k * (0.35 + 0.65 * shape));
        const float u = static_cast<float>(kMucosaX0 + (0.5 + 0.5 * std::clamp(x, -1.0, 1.0)) * kMucosaWidth) / kAtlasWidth;
        const float v = static_cast<float>(kSkinRows + (k == 1 ? 0.22 : 0.55) * (kAtlasHeight - kSkinRows)) / kAtlasHeight;
        row.push_back(static_cast<uint32_t>(rest_.size()));
        add_vertex(p, u, v, k == 1 ? 0.85f : 0.55f, skin_coefficients(t, kMouthPhi, side), false);
      }
      for (size_t q = 0; q + 1 < row.size(); ++q)
        open_.insert(open_.end(), {prev[q], prev[q + 1], row[q], prev[q + 1], row[q + 1], row[q]});
      prev = row;
    }
  }
  // Where the lips and the mouth are at rest (for the interior parts).
  mouth_y_ = rest_point(0, kMouthPhi).y;
  lip_front_z_ = std::max(rest_point(0, kMouthPhi + 0.04).z, rest_point(0, kMouthPhi - 0.05).z);
}

void HeadModel::build_ears() {
  constexpr int kRings = 10, kSegments = 28;
  const float skin_v = static_cast<float>(kSkinRows) / kAtlasHeight;
  for (int s = -1; s <= 1; s += 2) {
    const Vec3 centre(s * (width_ + 0.005), -0.012, -0.012);
    const Vec3 up = normalize(Vec3(0, 1, -0.25));
    const Vec3 back = normalize(Vec3(s * 0.38, 0, -0.92));
    Vec3 n = normalize(cross(back, up));
    if (n.x * s < 0) n = n * -1.0;
    const uint32_t first = static_cast<uint32_t>(rest_.size());
    for (int r = 0; r <= kRings; ++r)
      for (int k = 0; k < (r == 0 ? 1 : kSegments); ++k) {
        const double rho = static_cast<double>(r) / kRings;
        const double al = 2 * kPi * k / kSegments;
        const double offset = 0.004 * std::exp(-std::pow((rho - 0.88) / 0.08, 2.0)) - 0.006 * (1 - rho * rho) *
                              (1.0 - smoothstep(0.55, 0.85, rho)) + 0.003 * rho;
        const Vec3 p = centre + back * (0.0175 * rho * std::cos(al)) + up * (0.031 * rho * std::sin(al)) + n * offset;
        const double theta = std::atan2(p.x, p.z), phi = std::asin(p.y / length(p));
        const float u = static_cast<float>((theta + kPi) / (2 * kPi));
        const float v = static_cast<float>((kPhiTop - phi) / (kPhiTop - kPhiBottom)) * skin_v;
        add_vertex(p, u, v, static_cast<float>(0.55 + 0.45 * smoothstep(0.3, 0.85, rho)), DeformCoefficients{}, true);
      }
    auto id = [first](int r, int k) {
      if (r == 0) return first;
      return first + 1 + static_cast<uint32_t>((r - 1) * kSegments + (k % kSegments));
    };
    for (int k = 0; k < kSegments; ++k) open_.insert(open_.end(), {id(0, 0), id(1, k), id(1, k + 1)});
    for (int r = 1; r < kRings; ++r)
      for (int k = 0; k < kSegments; ++k)
        open_.insert(open_.end(), {id(r, k), id(r + 1, k), id(r, k + 1), id(r, k + 1), id(r + 1, k), id(r + 1, k + 1)});
  }
}

void HeadModel::build_neck() {
  constexpr int kSegments = 48, kRows = 10;
  const float skin_v = static_cast<float>(kSkinRows) / kAtlasHeight;
  const uint32_t first = static_cast<uint32_t>(rest_.size());
  const double rx = 0.050 * width_ / 0.074, rz = 0.054, cz = -0.018;
  for (int i = 0; i <= kRows; ++i)
    for (int k = 0; k <= kSegments; ++k) {
      const double y = -0.06 - 0.24 * i / kRows;
      const double al = -kPi + 2 * kPi * k / kSegments;
      const Vec3 p(rx * std::sin(al), y, cz + rz * std::cos(al));
      const float u = static_cast<float>((al + kPi) / (2 * kPi));
      // The skin band below the jaw, stretched down the neck (so the neck has skin detail too).
      const double phi_skin = -1.15 - 0.35 * i / kRows;
      const float v = static_cast<float>((kPhiTop - phi_skin) / (kPhiTop - kPhiBottom)) * skin_v;
      add_vertex(p, u, v, static_cast<float>(0.55 + 0.45 * smoothstep(-0.085, -0.17, y)), DeformCoefficients{}, true);
    }
  for (int i = 0; i < kRows; ++i)
    for (int k = 0; k < kSegments; ++k) {
      const uint32_t a = first + static_cast<uint32_t>(i * (kSegments + 1) + k);
      const uint32_t b = a + 1, c = a + kSegments + 1, d = c + 1;
      // Outward winding: (b - a) x (c - a) points away from the axis.
      closed_.insert(closed_.end(), {a, c, b, b, c, d});
    }
}

void HeadModel::build_mouth_interior() {
  const double zf = lip_front_z_ - 0.0075, ym = mouth_y_;
  auto ao_depth = [this](double z, double scale) {
    return static_cast<float>(std::clamp(std::exp(-std::max(0.0, lip_front_z_ - 0.006 - z) / scale), 0.12, 1.0));
  };
  // Teeth: upper (fixed to the skull) and lower (on the jaw), strips along a parabolic arch.
  constexpr int kArch = 48;
  for (int jaw = 0; jaw <= 1; ++jaw) {
    const uint32_t first = static_cast<uint32_t>(rest_.size());
    DeformCoefficients c;
    c.jaw = jaw ? 1.0f : 0.0f;
    const double zfront = jaw ? zf - 0.0018 : zf;
    for (int k = 0; k <= kArch; ++k) {
      const double s = -1.0 + 2.0 * k / kArch;
      const double x = 0.0245 * s, z = zfront - 0.026 * s * s;
      double ys[3];
      float vs[3];
      if (!jaw) {
        ys[0] = ym + 0.0135; ys[1] = ym + 0.0075; ys[2] = ym - 0.0028 + 0.003 * s * s;
      } else {
        ys[0] = ym + 0.0002 - 0.0015 * s * s; ys[1] = ym - 0.0085; ys[2] = ym - 0.0135;
      }
      const int y0 = jaw ? kLowerTeethY0 : kUpperTeethY0;
      const double vt[3] = {jaw ? 1.0 : 0.0, jaw ? 0.62 : 0.38, jaw ? 0.0 : 1.0};
      for (int r = 0; r < 3; ++r) vs[r] = static_cast<float>(y0 + (jaw ? 1.0 - vt[r] : vt[r]) * kTeethRows) / kAtlasHeight;
      for (int r = 0; r < 3; ++r) {
        const float u = static_cast<float>((0.5 + 0.5 * s) * kTeethWidth) / kAtlasWidth;
        add_vertex(Vec3(x, ys[r], z), u, vs[r], ao_depth(z, 0.016), c, false);
      }
    }
    for (int k = 0; k < kArch; ++k)
      for (int r = 0; r < 2; ++r) {
        const uint32_t a = first + static_cast<uint32_t>(k * 3 + r), b = a + 3;
        open_.insert(open_.end(), {a, b, a + 1, b, b + 1, a + 1});
      }
  }
  // Tongue: a dome on the jaw whose front rises (tongue height) and moves forward (protrusion).
  {
    constexpr int kRings = 12, kSegments = 32;
    // Its back rests low, its top reaches the biting edge of the lower incisors at rest.
    const Vec3 centre(0, ym - 0.0095, zf - 0.027);
    const double rx = 0.020, ry = 0.0095, rz = 0.025;
    const uint32_t first = static_cast<uint32_t>(rest_.size());
    for (int r = 0; r <= kRings; ++r)
      for (int k = 0; k < (r == 0 ? 1 : kSegments); ++k) {
        const double rho = static_cast<double>(r) / kRings, al = 2 * kPi * k / kSegments;
        const double lx = rho * std::cos(al), lz = rho * std::sin(al);
        const Vec3 p = centre + Vec3(rx * lx, ry * std::sqrt(std::max(0.0, 1 - rho * rho)) , rz * lz);
        DeformCoefficients c;
        c.jaw = 1.0f;
        const double f = smoothstep(-0.2, 1.0, lz);
        c.tongue = static_cast<float>(f * f);
        const float u = static_cast<float>(kTongueX0 + (0.5 + 0.5 * lx) * kTongueWidth) / kAtlasWidth;
        const float v = static_cast<float>(kSkinRows + (0.5 - 0.5 * lz) * (kAtlasHeight - kSkinRows)) / kAtlasHeight;
        add_vertex(p, u, v, ao_depth(p.z, 0.02), c, false);
      }
    auto id = [first](int r, int k) {
      if (r == 0) return first;
      return first + 1 + static_cast<uint32_t>((r - 1) * kSegments + (k % kSegments));
    };
    for (int k = 0; k < kSegments; ++k) open_.insert(open_.end(), {id(0, 0), id(1, k), id(1, k + 1)});
    for (int r = 1; r < kRings; ++r)
      for (int k = 0; k < kSegments; ++k)
        open_.insert(open_.end(), {id(r, k), id(r + 1, k), id(r, k + 1), id(r, k + 1), id(r + 1, k), id(r + 1, k + 1)});
  }
  // The cavity: a dark bowl round the teeth and tongue; its lower half opens with the jaw.
  {
    constexpr int kLat = 16, kLon = 32;
    const Vec3 centre(0, ym - 0.003, zf - 0.030);
    const double rx = 0.030, ry = 0.016, rz = 0.030;
    const uint32_t first = static_cast<uint32_t>(rest_.size());
    for (int i = 0; i <= kLat; ++i)
      for (int k = 0; k <= kLon; ++k) {
        // A bowl open towards the lips (longitude 0.3 pi .. 1.7 pi), so teeth and tongue show.
        const double la = -kPi / 2 + kPi * i / kLat, lo = kPi * (0.3 + 1.4 * k / kLon);
        const Vec3 p = centre + Vec3(rx * std::cos(la) * std::sin(lo), ry * std::sin(la), rz * std::cos(la) * std::cos(lo));
        DeformCoefficients c;
        c.jaw = static_cast<float>(smoothstep(centre.y + 0.004, centre.y - 0.004, p.y));
        const float u = static_cast<float>(kMucosaX0 + 0.5 * kMucosaWidth) / kAtlasWidth;
        const float v = static_cast<float>(kSkinRows + 0.93 * (kAtlasHeight - kSkinRows)) / kAtlasHeight;
        add_vertex(p, u, v, 0.35f, c, false);
      }
    for (int i = 0; i < kLat; ++i)
      for (int k = 0; k < kLon; ++k) {
        const uint32_t a = first + static_cast<uint32_t>(i * (kLon + 1) + k), b = a + 1, c = a + kLon + 1, d = c + 1;
        open_.insert(open_.end(), {a, b, c, b, d, c});
      }
  }
}

void HeadModel::deform(const Articulation& a, std::vector<Vec3>* out) const {
  out->resize(rest_.size());
  for (size_t i = 0; i < rest_.size(); ++i) (*out)[i] = apply(rest_[i], coeff_[i], a);
}

void HeadModel::landmarks(const Articulation& a, const Vec3& cam, std::array<Vec3, 68>* out,
                          const std::array<double, 17>* hint, std::array<double, 17>* contour) const {
  std::array<Vec3, 68>& L = *out;
  // Jaw outline 0-16: the occluding contour along 17 surface curves from below the lower lip.
  auto g = [&](double t, double p) {
    const double e = 1e-3;
    const Vec3 X = surface_point(t, p, 0, a);
    const Vec3 dt = surface_point(t + e, p, 0, a) - surface_point(t - e, p, 0, a);
    const Vec3 dp = surface_point(t, p + e, 0, a) - surface_point(t, p - e, 0, a);
    return dot(cross(dt, dp), cam - X);
  };
  for (int k = 0; k < 17; ++k) {
    const double gamma = (-90.0 + k * 180.0 / 16.0) * kPi / 180.0;
    const double dt = std::sin(gamma), dp = -0.55 * std::cos(gamma) + 0.45 * (1 - std::cos(gamma));
    const double t0 = 0, p0 = -0.80;
    double lo = 0.0, hi = -1;
    // March outwards to the first sign change; from a window around the hint when there is one
    // (and the whole curve when the window holds none).
    auto march = [&](double s0, double s1, double step) {
      lo = s0 - step;
      hi = -1;
      for (double s = s0; s <= s1 + 1e-9; s += step) {
        if (g(t0 + s * dt, p0 + s * dp) <= 0) {
          hi = s;
          return;
        }
        lo = s;
      }
    };
    const double h = hint ? (*hint)[static_cast<size_t>(k)] : -1.0;
    if (h > 0.3 && g(t0 + (h - 0.24) * dt, p0 + (h - 0.24) * dp) > 0) march(h - 0.24, std::min(3.0, h + 0.36), 0.06);
    if (hi < 0) march(0.02, 3.0, 0.02);
    if (hi < 0) hi = lo;
    lo = std::max(lo, 0.0);
    for (int it = 0; it < 18 && hi > lo; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (g(t0 + mid * dt, p0 + mid * dp) > 0) lo = mid;
      else hi = mid;
    }
    const double s = 0.5 * (lo + hi);
    if (contour) (*contour)[static_cast<size_t>(k)] = s;
    L[k] = surface_point(t0 + s * dt, p0 + s * dp, 0, a);
  }
  // Brows 17-21 (image left: subject's right, theta < 0) outer to inner, 22-26 inner to outer.
  for (int k = 0; k < 5; ++k) {
    const double t_out = 1.0 - k / 4.0;   // 17: outer
    const double th = kBrowInnerTheta + (kBrowOuterTheta - kBrowInnerTheta) * t_out;
    L[17 + k] = surface_point(-th, brow_centre_phi(t_out) + brow_half_thickness(t_out), 0, a);
    const double t_in = k / 4.0;          // 22: inner
    const double th2 = kBrowInnerTheta + (kBrowOuterTheta - kBrowInnerTheta) * t_in;
    L[22 + k] = surface_point(th2, brow_centre_phi(t_in) + brow_half_thickness(t_in), 0, a);
  }
  // Nose ridge 27-30 and base 31-35.
  const double ridge[4] = {0.02, -0.065, -0.15, -0.24};
  for (int k = 0; k < 4; ++k) L[27 + k] = surface_point(0, ridge[k], 0, a);
  const double base_t[5] = {-0.15, -0.075, 0, 0.075, 0.15};
  const double base_p[5] = {-0.300, -0.318, -0.328, -0.318, -0.300};
  for (int k = 0; k < 5; ++k) L[31 + k] = surface_point(base_t[k], base_p[k], 0, a);
  // Eyes: ex runs from the outer corner (-1) to the inner corner (+1).
  auto eye = [&](int side, double ex, bool upper) {
    // The outer corner (ex = -1) lies at theta = side * (eye_theta + half width).
    const double th = side * (eye_theta_ - ex * kEyeHalfWidth);
    const double lid = upper ? upper_lid(ex) : lower_lid(ex);
    return surface_point(th, kEyePhi + lid * kEyeUnitPhi, 0, a);
  };
  // 36-41: image-left eye (side -1): 36 outer, 37-38 upper, 39 inner, 40-41 lower.
  L[36] = eye(-1, -1.0, true);
  L[37] = eye(-1, -0.38, true);
  L[38] = eye(-1, 0.38, true);
  L[39] = eye(-1, 1.0, true);
  L[40] = eye(-1, 0.38, false);
  L[41] = eye(-1, -0.38, false);
  // 42-47: image-right eye (side +1): 42 inner, 43-44 upper, 45 outer, 46-47 lower.
  L[42] = eye(1, 1.0, true);
  L[43] = eye(1, 0.38, true);
  L[44] = eye(1, -0.38, true);
  L[45] = eye(1, -1.0, true);
  L[46] = eye(1, -0.38, false);
  L[47] = eye(1, 0.38, false);
  // Lips: outer contour 48-59 on the vermilion border, inner 60-67 on the rims of the slit.
  const double w = mouth_half_theta_;
  const double xo[5] = {-0.62, -0.25, 0.0, 0.25, 0.62};
  L[48] = surface_point(-1.04 * w, kMouthPhi, 0, a);
  for (int k = 0; k < 5; ++k) L[49 + k] = surface_point(xo[k] * w, kMouthPhi + upper_lip_height(xo[k]), 0, a);
  L[54] = surface_point(1.04 * w, kMouthPhi, 0, a);
  for (int k = 0; k < 5; ++k) L[55 + k] = surface_point(xo[4 - k] * w, kMouthPhi - lower_lip_height(xo[4 - k]), 0, a);
  L[60] = surface_point(-1.0 * w, kMouthPhi, 1, a);
  const double xi[3] = {-0.45, 0.0, 0.45};
  for (int k = 0; k < 3; ++k) L[61 + k] = surface_point(xi[k] * w, kMouthPhi, 1, a);
  L[64] = surface_point(1.0 * w, kMouthPhi, 1, a);
  for (int k = 0; k < 3; ++k) L[65 + k] = surface_point(xi[2 - k] * w, kMouthPhi, -1, a);
}

}  // namespace facet::exporter::synth
