#pragma once
// Private to problem/: builds a lower-triangle sparsity pattern one entry at a
// time, giving every (row, column) pair its slot once (the Hessian patterns of
// the tracking problems).
#include <unordered_map>
#include <utility>

#include "sprintsim/nlp/sparse_nlp.hpp"

namespace sprintsim::problem::detail {

class HessianSlots {
public:
  explicit HessianSlots(nlp::SparsityPattern& pattern) : pattern_(pattern) {}
  /// The slot of (r, c) in the lower triangle, appended on first use.
  int at(int r, int c) {
    if (r < c) std::swap(r, c);
    const auto key = (static_cast<long long>(r) << 32) | static_cast<unsigned>(c);
    const auto it = slot_.find(key);
    if (it != slot_.end()) return it->second;
    const int k = static_cast<int>(pattern_.size());
    pattern_.rows.push_back(r);
    pattern_.cols.push_back(c);
    slot_.emplace(key, k);
    return k;
  }

private:
  nlp::SparsityPattern& pattern_;
  std::unordered_map<long long, int> slot_;
};

}  // namespace sprintsim::problem::detail
