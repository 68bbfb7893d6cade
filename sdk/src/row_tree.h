// A k-d tree over the texture by shape's table rows (plan.hpp, "Texture by shape"): the rows
// nearest to a planned shape, exactly those a full sort by (squared distance, row) would give, in
// that order. Built once per avatar (avatar.cpp) or per call (facet::apply_shape_texture).
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace facet {

struct RowTreeNode {
  uint32_t begin = 0, end = 0;   // the rows order[begin, end)
  int32_t dim = -1;              // -1: a leaf
  uint32_t left = 0, right = 0;  // children (internal nodes)
  float split = 0;               // left rows have table[r * D + dim] <= split, right rows >= split
};

// Fills `order` (R row indices) and `nodes` (root first) over the rows' shape parts: each node
// splits its rows at the median of the coordinate with the widest spread in scale units, by the
// table's own values, so that the search's bound is computed exactly as its distances are.
// Allocates.
void build_row_tree(const float* table, size_t rows, size_t K, size_t D, const float* scale,
                    std::vector<uint32_t>* order, std::vector<RowTreeNode>* nodes);

// A built tree over its table (no ownership).
struct RowTree {
  const float* table;
  const float* scale;
  size_t K, D;
  const uint32_t* order;
  const RowTreeNode* nodes;
};

// The search's state, reusable across frames.
class RowSearch {
 public:
  // The k nearest rows to shape y (K values), sorted by (squared distance, row); none for k 0.
  const std::vector<std::pair<double, uint32_t>>& nearest(const RowTree& t, const float* y, size_t k);

 private:
  void visit(const RowTree& t, uint32_t node, const float* y, double bound);
  std::vector<std::pair<double, uint32_t>> best_;
  std::vector<double> off_;
  size_t k_ = 0;
};

}  // namespace facet
