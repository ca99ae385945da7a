#include "solver/BlockProducts.hpp"

#include "solver/BlockAlgebra.hpp"
#include "util/TwoThreads.hpp"

#include <algorithm>

namespace gcd {

void BlockProducts::bind(int blocks, const std::vector<int>& start, const std::vector<int>& dofStart,
                         const std::vector<int>& dofs, const std::vector<int>& valueStart,
                         const std::vector<double>& values, int unknowns, int threads) {
  blocks_ = blocks;
  start_ = &start;
  dofStart_ = &dofStart;
  dofs_ = &dofs;
  valueStart_ = &valueStart;
  values_ = &values;
  const long entries = static_cast<long>(values.size());
  parallel_ = threads >= 2 && entries >= kParallelEntries && unknowns > 1;
  if (!parallel_) {
    std::vector<long>().swap(colStart_);
    std::vector<int>().swap(colRow_);
    std::vector<double>().swap(colValue_);
    return;
  }
  // Rows split where half the entries lie.
  splitBlock_ = static_cast<int>(
      std::upper_bound(valueStart.begin(), valueStart.begin() + blocks, valueStart[blocks] / 2) - valueStart.begin());
  splitBlock_ = std::clamp(splitBlock_ - 1, 0, blocks);
  // The columns: counted, then filled block by block, row by row (the serial order).
  colStart_.assign(static_cast<size_t>(unknowns) + 1, 0);
  for (int b = 0; b < blocks; ++b) {
    const int rows = start[b + 1] - start[b];
    for (int k = dofStart[b]; k < dofStart[b + 1]; ++k) colStart_[dofs[k] + 1] += rows;
  }
  for (int j = 0; j < unknowns; ++j) colStart_[j + 1] += colStart_[j];
  colRow_.resize(static_cast<size_t>(colStart_[unknowns]));
  colValue_.resize(colRow_.size());
  std::vector<long> fill(colStart_.begin(), colStart_.end() - 1);
  for (int b = 0; b < blocks; ++b) {
    const int nd = dofStart[b + 1] - dofStart[b];
    const int* d = &dofs[dofStart[b]];
    const double* a = values.data() + valueStart[b];
    for (int r = start[b]; r < start[b + 1]; ++r, a += nd)
      for (int k = 0; k < nd; ++k) {
        const long p = fill[d[k]]++;
        colRow_[p] = r;
        colValue_[p] = a[k];
      }
  }
  splitColumn_ = static_cast<int>(
      std::upper_bound(colStart_.begin(), colStart_.end(), colStart_[unknowns] / 2) - colStart_.begin());
  splitColumn_ = std::clamp(splitColumn_ - 1, 0, unknowns);
}

void BlockProducts::multiply(const Eigen::VectorXd& y, Eigen::VectorXd& out) const {
  if (!parallel_) {
    blockMultiply(blocks_, *start_, *dofStart_, *dofs_, *valueStart_, *values_, y, out);
    return;
  }
  out.resize(start_->back());
  onTwoThreads(
      [&] { blockMultiplyRows(splitBlock_, blocks_, *start_, *dofStart_, *dofs_, *valueStart_, *values_, y, out); },
      [&] { blockMultiplyRows(0, splitBlock_, *start_, *dofStart_, *dofs_, *valueStart_, *values_, y, out); });
}

// Column j of the result gets its entries' products one by one, in the serial product's order (which skips
// zero multipliers as well).
template <int Sign>
void BlockProducts::gatherColumns(int first, int last, const Eigen::VectorXd& x, Eigen::VectorXd& out) const {
  for (int j = first; j < last; ++j) {
    double acc = out[j];
    for (long p = colStart_[j]; p < colStart_[j + 1]; ++p) {
      const double xr = x[colRow_[p]];
      if (xr == 0.0) continue;
      if (Sign > 0)
        acc += colValue_[p] * xr;
      else
        acc -= colValue_[p] * xr;
    }
    out[j] = acc;
  }
}

template <int Sign>
void BlockProducts::transpose(const Eigen::VectorXd& x, Eigen::VectorXd& out) const {
  if (!parallel_) {
    blockTransposeAdd<Sign>(blocks_, *start_, *dofStart_, *dofs_, *valueStart_, *values_, x, out);
    return;
  }
  const int n = static_cast<int>(colStart_.size()) - 1;
  onTwoThreads([&] { gatherColumns<Sign>(splitColumn_, n, x, out); },
               [&] { gatherColumns<Sign>(0, splitColumn_, x, out); });
}

template void BlockProducts::transpose<+1>(const Eigen::VectorXd&, Eigen::VectorXd&) const;
template void BlockProducts::transpose<-1>(const Eigen::VectorXd&, Eigen::VectorXd&) const;

}  // namespace gcd
