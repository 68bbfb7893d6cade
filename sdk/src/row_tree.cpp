// The texture by shape's k-d tree (row_tree.h).
#include "row_tree.h"

#include <algorithm>
#include <limits>

namespace facet {
namespace {

constexpr size_t kLeafRows = 8;

struct Builder {
  const float* table;
  const std::vector<double>& z;
  size_t K, D;
  std::vector<uint32_t>& order;
  std::vector<RowTreeNode>& nodes;

  uint32_t build(size_t begin, size_t end) {
    const uint32_t id = static_cast<uint32_t>(nodes.size());
    RowTreeNode leaf;
    leaf.begin = static_cast<uint32_t>(begin);
    leaf.end = static_cast<uint32_t>(end);
    nodes.push_back(leaf);
    if (end - begin <= kLeafRows) return id;
    size_t dim = 0;
    double widest = -1;
    for (size_t j = 0; j < K; ++j) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (size_t i = begin; i < end; ++i) {
        const double v = z[size_t{order[i]} * K + j];
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      if (hi - lo > widest) widest = hi - lo, dim = j;
    }
    if (!(widest > 0)) return id;   // every row alike: one leaf
    const size_t mid = begin + (end - begin) / 2;
    // By the table's values (not z, whose rounding could tie rows that differ).
    std::nth_element(order.begin() + static_cast<std::ptrdiff_t>(begin), order.begin() + static_cast<std::ptrdiff_t>(mid),
                     order.begin() + static_cast<std::ptrdiff_t>(end),
                     [&](uint32_t a, uint32_t b) { return table[size_t{a} * D + dim] < table[size_t{b} * D + dim]; });
    const float split = table[size_t{order[mid]} * D + dim];
    const uint32_t left = build(begin, mid), right = build(mid, end);
    nodes[id].dim = static_cast<int32_t>(dim);
    nodes[id].split = split;
    nodes[id].left = left;
    nodes[id].right = right;
    return id;
  }
};

}  // namespace

void build_row_tree(const float* table, size_t rows, size_t K, size_t D, const float* scale,
                    std::vector<uint32_t>* order, std::vector<RowTreeNode>* nodes) {
  std::vector<double> z(rows * K);
  for (size_t r = 0; r < rows; ++r)
    for (size_t j = 0; j < K; ++j) z[r * K + j] = static_cast<double>(table[r * D + j]) / scale[j];
  order->resize(rows);
  for (size_t r = 0; r < rows; ++r) (*order)[r] = static_cast<uint32_t>(r);
  nodes->clear();
  nodes->reserve(4 * rows / kLeafRows + 1);
  Builder b{table, z, K, D, *order, *nodes};
  b.build(0, rows);
}

const std::vector<std::pair<double, uint32_t>>& RowSearch::nearest(const RowTree& t, const float* y, size_t k) {
  best_.clear();
  k_ = k;
  if (k == 0) return best_;
  off_.assign(t.K, 0.0);
  visit(t, 0, y, 0.0);
  std::sort_heap(best_.begin(), best_.end());
  return best_;
}

// `bound`: a lower bound of the squared distance (in scale units) from the query to any row of the
// node, the sum over coordinates of how far the query lies outside the node's cell (off_).
void RowSearch::visit(const RowTree& t, uint32_t id, const float* y, double bound) {
  const RowTreeNode& n = t.nodes[id];
  if (n.dim < 0) {
    for (uint32_t i = n.begin; i < n.end; ++i) {
      const uint32_t r = t.order[i];
      // The squared distance exactly as the specification writes it.
      const float* row = t.table + size_t{r} * t.D;
      double s2 = 0;
      for (size_t j = 0; j < t.K; ++j) {
        const double e = (static_cast<double>(y[j]) - row[j]) / t.scale[j];
        s2 += e * e;
      }
      const std::pair<double, uint32_t> c(s2, r);
      if (best_.size() < k_) {
        best_.push_back(c);
        std::push_heap(best_.begin(), best_.end());
      } else if (c < best_.front()) {
        std::pop_heap(best_.begin(), best_.end());
        best_.back() = c;
        std::push_heap(best_.begin(), best_.end());
      }
    }
    return;
  }
  const size_t dim = static_cast<size_t>(n.dim);
  // As the leaf computes a row's term: the far side's rows lie beyond the split, so their term in
  // this coordinate is at least d * d (the rounding is monotone).
  const double d = (static_cast<double>(y[dim]) - static_cast<double>(n.split)) / t.scale[dim];
  visit(t, d <= 0 ? n.left : n.right, y, bound);
  // The far cell lies at least |d| away along dim: the bound with this coordinate's term
  // replaced. The margin covers the bound's other order of summation.
  const double old = off_[dim];
  const double far_bound = bound - old * old + d * d;
  if (best_.size() < k_ || far_bound * (1.0 - 1e-9) <= best_.front().first) {
    off_[dim] = d;
    visit(t, d <= 0 ? n.right : n.left, y, far_bound);
    off_[dim] = old;
  }
}

}  // namespace facet
