// Products with a block-sparse matrix (BlockAlgebra.hpp: ConicProblem's A, LcpProblem's B) on one or two
// threads. The interior-point loop takes several of them per linear solve (the reduced right-hand side, A dy,
// the residuals and refinement), and on a large program they stream the whole matrix each time: at 100,000
// discs (676,000 rows, 4.1M entries) one product takes 4.5 ms, ≈ 400 of them per step.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace gcd {

class BlockProducts {
 public:
  /// The matrix of `blocks` blocks (the arrays of BlockAlgebra.hpp, kept by reference: they must outlive the
  /// products) with `unknowns` columns; `threads` (1 or 2) used when the matrix has at least kParallelEntries
  /// entries. With two threads M y is split by rows and M'x by columns, each entry of the result summed in
  /// the order of the serial product: the results are those of one thread bit for bit.
  void bind(int blocks, const std::vector<int>& start, const std::vector<int>& dofStart, const std::vector<int>& dofs,
            const std::vector<int>& valueStart, const std::vector<double>& values, int unknowns, int threads);

  /// out = M y (size start.back())
  void multiply(const Eigen::VectorXd& y, Eigen::VectorXd& out) const;
  /// out += M' x
  void transposeAdd(const Eigen::VectorXd& x, Eigen::VectorXd& out) const { transpose<+1>(x, out); }
  /// out -= M' x
  void transposeSubtract(const Eigen::VectorXd& x, Eigen::VectorXd& out) const { transpose<-1>(x, out); }

  bool parallel() const { return parallel_; }

  /// Entries from which two threads share the products. Measured on gcd-bench's warm steps with two threads
  /// (the same binary, shared and serial products interleaved): 64,000 discs (2.5M entries) 0.27 s and
  /// 100,000 discs (4.1M) 0.9 s less per step, 26,000 discs (0.84M) 60-90 ms more (the copy by columns made
  /// per solve and the gather cost more than the second thread saves on products of ≈ 0.5 ms).
  static constexpr long kParallelEntries = 2L << 20;

 private:
  template <int Sign>
  void transpose(const Eigen::VectorXd& x, Eigen::VectorXd& out) const;
  template <int Sign>
  void gatherColumns(int first, int last, const Eigen::VectorXd& x, Eigen::VectorXd& out) const;

  int blocks_ = 0;
  const std::vector<int>* start_ = nullptr;
  const std::vector<int>* dofStart_ = nullptr;
  const std::vector<int>* dofs_ = nullptr;
  const std::vector<int>* valueStart_ = nullptr;
  const std::vector<double>* values_ = nullptr;
  bool parallel_ = false;
  int splitBlock_ = 0;   // the second thread's first block (M y)
  int splitColumn_ = 0;  // the second thread's first column (M'x)
  // M by columns (two threads only): column j's entries in colStart_[j] .., with their rows, in the order the
  // serial product adds them (by block, then row).
  std::vector<long> colStart_;
  std::vector<int> colRow_;
  std::vector<double> colValue_;
};

}  // namespace gcd
