// Step 6b — texture weights on the simplex (paper section 3, eq. 11 texture terms with eq. 3).
#include "facet/exporter/texture_fit.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include <Eigen/Eigenvalues>

namespace facet::exporter {

Eigen::VectorXd project_to_simplex(const Eigen::VectorXd& v) {
  const Eigen::Index n = v.size();
  std::vector<double> u(v.data(), v.data() + n);
  std::sort(u.begin(), u.end(), std::greater<double>());
  double cum = 0, theta = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    cum += u[static_cast<size_t>(i)];
    const double th = (cum - 1.0) / static_cast<double>(i + 1);
    if (u[static_cast<size_t>(i)] - th > 0) theta = th;
  }
  return (v.array() - theta).cwiseMax(0.0).matrix();
}

Eigen::VectorXd minimize_on_simplex(const Eigen::MatrixXd& G, const Eigen::VectorXd& b, double lipschitz,
                                    const Eigen::VectorXd& start, int iterations, double tolerance) {
  // Gradient 2 (G t - b), Lipschitz constant 2 lipschitz.
  Eigen::VectorXd x = project_to_simplex(start), y = x;
  double theta = 1.0;
  for (int it = 0; it < iterations; ++it) {
    const Eigen::VectorXd grad = 2.0 * (G * y - b);
    const Eigen::VectorXd xn = project_to_simplex(y - grad / (2.0 * lipschitz));
    const double thn = 0.5 * (1 + std::sqrt(1 + 4 * theta * theta));
    y = xn + ((theta - 1) / thn) * (xn - x);
    if ((xn - x).cwiseAbs().maxCoeff() < tolerance) {
      x = xn;
      break;
    }
    x = xn;
    theta = thn;
  }
  return x;
}

namespace {

Eigen::VectorXf flatten(const cv::Mat& img) {
  cv::Mat c = img.isContinuous() ? img : img.clone();
  Eigen::VectorXf out(static_cast<Eigen::Index>(c.total() * c.channels()));
  const uint8_t* p = c.ptr<uint8_t>();
  for (Eigen::Index i = 0; i < out.size(); ++i) out[i] = p[i];
  return out;
}

}  // namespace

TextureBasis::TextureBasis(const std::array<std::vector<cv::Mat>, 2>& prototypes,
                           const std::array<cv::Mat, 2>& masks) {
  n_ = static_cast<int>(prototypes[0].size());
  G_ = Eigen::MatrixXd::Zero(n_, n_);
  for (size_t v = 0; v < 2; ++v) {
    if (prototypes[v].empty()) continue;
    size_[v] = prototypes[v][0].size();
    const int ch = prototypes[v][0].channels();
    Eigen::VectorXf w(static_cast<Eigen::Index>(size_[v].area()) * ch);
    for (int y = 0, k = 0; y < size_[v].height; ++y)
      for (int x = 0; x < size_[v].width; ++x)
        for (int c = 0; c < ch; ++c, ++k) w[k] = masks[v].at<uint8_t>(y, x) / 255.0f;
    sqrt_w_[v] = w.cwiseSqrt();
    weight_sum_[v] = w.sum();
    raw_[v].resize(w.size(), n_);
    for (int i = 0; i < n_; ++i) raw_[v].col(i) = flatten(prototypes[v][static_cast<size_t>(i)]);
    P_[v] = raw_[v].array().colwise() * sqrt_w_[v].array();
    G_view_[v] = (P_[v].transpose() * P_[v]).cast<double>();
    G_ += G_view_[v];
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(G_, Eigen::EigenvaluesOnly);
  lipschitz_ = std::max(1e-9, es.eigenvalues().maxCoeff());
}

double TextureBasis::solve(const std::array<cv::Mat, 2>& frames, const Eigen::VectorXd& start,
                           Eigen::VectorXd* t, int iterations) const {
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(n_, n_);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n_);
  double ff = 0, wsum = 0;
  for (size_t v = 0; v < 2; ++v) {
    if (frames[v].empty() || P_[v].size() == 0) continue;
    const Eigen::VectorXf f = flatten(frames[v]).cwiseProduct(sqrt_w_[v]);
    b += (P_[v].transpose() * f).cast<double>();
    ff += static_cast<double>(f.squaredNorm());
    G += G_view_[v];
    wsum += weight_sum_[v];
  }
  double L = lipschitz_;
  if ((G - G_).norm() > 1e-6 * G_.norm()) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(G, Eigen::EigenvaluesOnly);
    L = std::max(1e-9, es.eigenvalues().maxCoeff());
  }
  const Eigen::VectorXd x = minimize_on_simplex(G, b, L, start, iterations, 1e-7);
  *t = x;
  const double err = std::max(0.0, x.dot(G * x) - 2 * b.dot(x) + ff);
  return wsum > 0 ? std::sqrt(err / wsum) : 0.0;
}

cv::Mat TextureBasis::blend(int view, const Eigen::VectorXd& t) const {
  const size_t v = static_cast<size_t>(view);
  const Eigen::VectorXf img = raw_[v] * t.cast<float>();
  cv::Mat out(size_[v], CV_8UC3);
  uint8_t* p = out.ptr<uint8_t>();
  for (Eigen::Index i = 0; i < img.size(); ++i)
    p[i] = static_cast<uint8_t>(std::clamp(std::lround(img[i]), 0L, 255L));
  return out;
}

}  // namespace facet::exporter
