#include "solver/ReducedMatrix.hpp"

#include <algorithm>
#include <chrono>

namespace gcd {

bool ReducedMatrix::prepare(int n, const std::vector<int>& dofStart, const std::vector<int>& dofs,
                            const SparseUpper& h, bool full) {
  if (n == keyN_ && full == full_ && dofStart == keyDofStart_ && dofs == keyDofs_ && h.colStart == keyHCols_ &&
      h.rows == keyHRows_)
    return false;
  full_ = full;
  const int blocks = static_cast<int>(dofStart.size()) - 1;
  const bool hasH = !h.empty();
  // Upper-triangle entries bucketed by column (a counting pass, then a small sort per column): about 4x
  // faster than sorting all (row, column) keys at 1,500 discs, and this runs whenever contacts change.
  const auto each = [&](auto&& add) {
    for (int i = 0; i < n; ++i) add(i, i);
    for (int j = 0; hasH && j < n; ++j)
      for (int k = h.colStart[j]; k < h.colStart[j + 1]; ++k) add(h.rows[k], j);
    for (int b = 0; b < blocks; ++b) {
      const int* d = &dofs[dofStart[b]];
      const int nd = dofStart[b + 1] - dofStart[b];
      for (int a = 0; a < nd; ++a)
        for (int c = a + 1; c < nd; ++c) add(std::min(d[a], d[c]), std::max(d[a], d[c]));
    }
  };
  count_.assign(static_cast<size_t>(n) + 1, 0);
  each([&](int r, int c) {
    ++count_[c + 1];
    if (full && r != c) ++count_[r + 1];
  });
  for (int j = 0; j < n; ++j) count_[j + 1] += count_[j];
  rows_.resize(static_cast<size_t>(count_[n]));
  fill_.assign(count_.begin(), count_.end() - 1);
  each([&](int r, int c) {
    rows_[fill_[c]++] = r;
    if (full && r != c) rows_[fill_[r]++] = c;
  });
  pattern_.n = n;
  pattern_.upper = !full;
  pattern_.colPtr.assign(static_cast<size_t>(n) + 1, 0);
  pattern_.rowIdx.clear();
  pattern_.rowIdx.reserve(rows_.size());
  for (int j = 0; j < n; ++j) {
    const auto first = rows_.begin() + count_[j], last = rows_.begin() + count_[j + 1];
    std::sort(first, last);
    pattern_.rowIdx.insert(pattern_.rowIdx.end(), first, std::unique(first, last));
    pattern_.colPtr[j + 1] = static_cast<int>(pattern_.rowIdx.size());
  }
  diagPos_.resize(n);
  for (int i = 0; i < n; ++i) diagPos_[i] = position(i, i);
  hMap_.clear();
  for (int j = 0; hasH && j < n; ++j)
    for (int k = h.colStart[j]; k < h.colStart[j + 1]; ++k) {
      hMap_.push_back(position(h.rows[k], j));
      if (full) hMap_.push_back(position(j, h.rows[k]));
    }
  blockMapStart_.assign(1, 0);
  blockMap_.clear();
  for (int b = 0; b < blocks; ++b) {
    const int* d = &dofs[dofStart[b]];
    const int nd = dofStart[b + 1] - dofStart[b];
    for (int a = 0; a < nd; ++a)
      for (int c = full ? 0 : a; c < nd; ++c) blockMap_.push_back(position(d[a], d[c]));
    blockMapStart_.push_back(static_cast<int>(blockMap_.size()));
  }
  values_.setZero(pattern_.nnz());
  keyN_ = n;
  keyDofStart_ = dofStart;
  keyDofs_ = dofs;
  keyHCols_ = h.colStart;
  keyHRows_ = h.rows;
  return true;
}

void ReducedMatrix::prepareAndAnalyse(int n, const std::vector<int>& dofStart, const std::vector<int>& dofs,
                                      const SparseUpper& hUpper, bool full, LinearSolver& solver, SolveInfo& info) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!prepare(n, dofStart, dofs, hUpper, full)) {
    info.symbolicReused = true;
    return;
  }
  solver.analyse(pattern_);
  info.orderingKept = solver.orderingKept();
  info.analyseSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Position of K(r, c): upper triangle only when symmetric.
int ReducedMatrix::position(int r, int c) const {
  const int row = full_ ? r : std::min(r, c), col = full_ ? c : std::max(r, c);
  const auto first = pattern_.rowIdx.begin() + pattern_.colPtr[col];
  const auto last = pattern_.rowIdx.begin() + pattern_.colPtr[col + 1];
  return static_cast<int>(std::lower_bound(first, last, row) - pattern_.rowIdx.begin());
}

void ReducedMatrix::setHessian(const Eigen::VectorXd& diagonal, const SparseUpper& h) {
  values_.setZero();
  for (int i = 0; i < pattern_.n; ++i) values_[diagPos_[i]] = diagonal[i];
  if (h.empty()) return;
  const int* map = hMap_.data();
  for (int j = 0; j < pattern_.n; ++j)
    for (int k = h.colStart[j]; k < h.colStart[j + 1]; ++k) {
      values_[*map++] += h.values[k];
      if (full_) values_[*map++] += h.values[k];
    }
}

void ReducedMatrix::regularizeDiagonalPerEntry(double relative) {
  if (relative <= 0) return;
  for (int i = 0; i < pattern_.n; ++i) {
    double& d = values_[diagPos_[i]];
    d += relative * std::max(d, 1.0);
  }
}

void ReducedMatrix::regularizeDiagonal(double relative) {
  const int n = pattern_.n;
  if (relative <= 0 || n == 0) return;
  double mean = 0.0;
  for (int i = 0; i < n; ++i) mean += values_[diagPos_[i]];
  mean /= n;
  const double delta = relative * std::max(mean, 1.0);
  for (int i = 0; i < n; ++i) values_[diagPos_[i]] += delta;
}

}  // namespace gcd
