// facet/exporter/shape_texture_training.h — step 7d: the texture by shape (FACET_talking_head 1.4;
// applied as facet/plan.hpp's "Texture by shape"). The table's rows are the fitted training frames
// (every one, or every s-th beyond max_rows), and the distance between shapes counts each
// coefficient in units of its spread, so that a planned frame's texture weights can be drawn
// towards those of the recorded frames whose mouth had the same shape. The exporter keeps it where
// it lowers the texture's planning error on the validation utterances.
//
//   ShapeTextureModel st;
//   Status s = build_shape_texture_rows(train, K, {}, &st);
//   st.neighbours = 16, st.blend = 0.3;
//   s = apply_shape_texture_model(st, K, &planned);   // planned: F x D
//
// Thread safety: pure functions.
#pragma once

#include <vector>

#include <Eigen/Dense>

#include "facet/exporter/status.h"
#include "facet/exporter/trajectory_training.h"

namespace facet::exporter {

struct ShapeTextureOptions {
  // At most this many rows: every s-th training frame, s = ceil(frames / max_rows). The
  // 40-sentence quality subject's 2925 training frames all fit (docs/exporter-decisions.md: fewer
  // rows plan worse).
  int max_rows = 8192;
};

struct ShapeTextureModel {
  Eigen::MatrixXd rows;     // R x D: training frames' parameters [S, T]
  Eigen::VectorXd scale;    // K: the spread of each shape coefficient over the training frames
  int neighbours = 0;       // 0: no model
  double blend = 1.0;       // weight of the planned texture
  bool empty() const { return neighbours == 0 || rows.rows() == 0; }
};

// The rows and the scale from the training utterances' fitted frames (K shape dimensions first).
// Leaves neighbours and blend for the caller to choose.
Status build_shape_texture_rows(const std::vector<TrajectoryUtterance>& train, int shape_dimensions,
                                const ShapeTextureOptions& options, ShapeTextureModel* out);

// Applies the model to planned frames (F x D) exactly as the SDK does (facet::apply_shape_texture,
// in single precision).
Status apply_shape_texture_model(const ShapeTextureModel& model, int shape_dimensions, Eigen::MatrixXd* planned);

}  // namespace facet::exporter
