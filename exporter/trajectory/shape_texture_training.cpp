// Step 7d — the texture by shape (shape_texture_training.h).
#include "facet/exporter/shape_texture_training.h"

#include <algorithm>
#include <cmath>

#include "facet/plan.hpp"

namespace facet::exporter {
namespace {
constexpr const char* kStep = "trajectory";
}  // namespace

Status build_shape_texture_rows(const std::vector<TrajectoryUtterance>& train, int shape_dimensions,
                                const ShapeTextureOptions& options, ShapeTextureModel* out) {
  *out = ShapeTextureModel();
  const Eigen::Index K = shape_dimensions;
  long M = 0;
  Eigen::Index D = 0;
  for (const TrajectoryUtterance& u : train) {
    if (D == 0) D = u.parameters.cols();
    if (u.parameters.cols() != D) return Status::error(kStep, "texture by shape: utterance " + u.id + " has other dimensions");
    M += u.parameters.rows();
  }
  if (K < 1 || D <= K) return Status::error(kStep, "texture by shape: needs shape and texture dimensions");
  if (M == 0) return Status::error(kStep, "texture by shape: no training frames");
  if (options.max_rows < 1) return Status::error(kStep, "texture by shape: max_rows must be >= 1");
  // Every step-th frame in the utterances' order, so that the table has at most max_rows rows.
  const long step = (M + options.max_rows - 1) / options.max_rows;
  Eigen::MatrixXd rows((M + step - 1) / step, D);
  long frame = 0;
  for (const TrajectoryUtterance& u : train)
    for (Eigen::Index i = 0; i < u.parameters.rows(); ++i, ++frame)
      if (frame % step == 0) rows.row(frame / step) = u.parameters.row(i);
  out->rows = std::move(rows);
  out->scale = trajectory_spread(train, D).head(K).cwiseMax(1e-12);
  return Status::success();
}

Status apply_shape_texture_model(const ShapeTextureModel& model, int shape_dimensions, Eigen::MatrixXd* planned) {
  if (model.empty()) return Status::success();
  const Eigen::Index D = planned->cols();
  if (model.rows.cols() != D) return Status::error(kStep, "texture by shape: the rows have other dimensions");
  std::vector<float> table(static_cast<size_t>(model.rows.size())), scale(static_cast<size_t>(shape_dimensions)),
      frames(static_cast<size_t>(planned->size()));
  for (Eigen::Index r = 0; r < model.rows.rows(); ++r)
    for (Eigen::Index j = 0; j < D; ++j) table[static_cast<size_t>(r * D + j)] = static_cast<float>(model.rows(r, j));
  for (int k = 0; k < shape_dimensions; ++k) scale[static_cast<size_t>(k)] = static_cast<float>(model.scale(k));
  for (Eigen::Index f = 0; f < planned->rows(); ++f)
    for (Eigen::Index j = 0; j < D; ++j) frames[static_cast<size_t>(f * D + j)] = static_cast<float>((*planned)(f, j));
  const facet::Status s = facet::apply_shape_texture(
      static_cast<uint32_t>(shape_dimensions), static_cast<uint32_t>(D), Span<const float>(table.data(), table.size()),
      Span<const float>(scale.data(), scale.size()), static_cast<uint32_t>(model.neighbours),
      static_cast<float>(model.blend), Span<float>(frames.data(), frames.size()));
  if (s != facet::Status::kOk) return Status::error(kStep, "texture by shape: the model does not fit the frames");
  for (Eigen::Index f = 0; f < planned->rows(); ++f)
    for (Eigen::Index j = shape_dimensions; j < D; ++j) (*planned)(f, j) = frames[static_cast<size_t>(f * D + j)];
  return Status::success();
}

}  // namespace facet::exporter
