// The reduced Newton matrix K = H + sum_b A_b' X_b A_b of an interior-point iteration (X_b: the block's
// scaling, ConicKkt; or (Psi D Phi' + rho I)^{-1}, LcpKkt) in a fixed sparse pattern: the diagonal, H's
// off-diagonal entries and every pair of unknowns that share a block. The pattern and the position of each
// block's entries (its index map) are computed once per pattern and reused while the blocks' unknowns stay
// the same; the values are then written in place, iteration after iteration (Clarabel's
// directldlkktsolver). Symmetric K: the upper triangle (Cholesky); unsymmetric: the whole pattern (LU).
#pragma once

#include "solver/ConicProblem.hpp"
#include "solver/LinearSolver.hpp"
#include "solver/SolverStatus.hpp"

#include <Eigen/Core>

#include <vector>

namespace gcd {

class ReducedMatrix {
 public:
  /// The pattern for `n` unknowns, blocks with unknowns dofs[dofStart[b] ..], and H's off-diagonal part.
  /// `full`: the whole pattern (unsymmetric K), else the upper triangle. Returns false when the pattern of
  /// the previous call is reused unchanged (nothing recomputed), true when it was built anew.
  bool prepare(int n, const std::vector<int>& dofStart, const std::vector<int>& dofs, const SparseUpper& hUpper,
               bool full);
  /// prepare(), and the symbolic analysis of `solver` when the pattern changed: its time in
  /// info.analyseSeconds (and info.orderingKept), or info.symbolicReused.
  void prepareAndAnalyse(int n, const std::vector<int>& dofStart, const std::vector<int>& dofs,
                         const SparseUpper& hUpper, bool full, LinearSolver& solver, SolveInfo& info);

  const SparsePattern& pattern() const { return pattern_; }
  double* values() { return values_.data(); }
  const double* values() const { return values_.data(); }

  /// Sets the values to H: its diagonal and off-diagonal part (the blocks' terms are added after).
  void setHessian(const Eigen::VectorXd& diagonal, const SparseUpper& hUpper);
  /// Positions of block b's entries: nd (nd + 1) / 2 local pairs i <= j row-major (upper), or nd x nd
  /// row-major (full).
  const int* blockMap(int b) const { return &blockMap_[blockMapStart_[b]]; }
  /// Adds delta = relative * max(mean diagonal, 1) to the diagonal (static regularisation of K: the force
  /// form's).
  void regularizeDiagonal(double relative);
  /// Adds relative * max(K_ii, 1) to each diagonal entry K_ii (the conic programs' static regularisation).
  void regularizeDiagonalPerEntry(double relative);

 private:
  int position(int r, int c) const;

  bool full_ = false;
  int keyN_ = -1;
  std::vector<int> keyDofStart_;  ///< dofStart of the analysed pattern (to detect a change)
  std::vector<int> keyDofs_;      ///< dofs of the analysed pattern
  std::vector<int> keyHCols_;     ///< H's off-diagonal pattern of the analysed pattern
  std::vector<int> keyHRows_;
  SparsePattern pattern_;
  std::vector<int> diagPos_;        ///< (n) position of K(i,i)
  std::vector<int> hMap_;           ///< (nnz of H's off-diagonal part, twice when full) positions
  std::vector<int> blockMapStart_;  ///< (blocks + 1) into blockMap_
  std::vector<int> blockMap_;
  std::vector<int> count_;          ///< (n + 1) entries per column before de-duplication, prefix sums
  std::vector<int> rows_;           ///< rows of those entries, bucketed by column
  std::vector<int> fill_;           ///< (n) fill pointers
  Eigen::VectorXd values_;          ///< (nnz) in pattern order
};

}  // namespace gcd
