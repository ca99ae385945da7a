// Dense Cholesky reference path (Eigen LLT) behind the LinearSolver seam, for tests on small problems.
#include "solver/LinearSolver.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>

namespace gcd {
namespace {

class DenseSolver final : public LinearSolver {
 public:
  void analyse(const SparsePattern& p) override {
    pattern_ = &p;
    matrix_.setZero(p.n, p.n);
    rhs_.setZero(p.n);
  }
  bool factor(const double* values) override {
    const SparsePattern& p = *pattern_;
    matrix_.setZero();
    for (int j = 0; j < p.n; ++j)
      for (int k = p.colPtr[j]; k < p.colPtr[j + 1]; ++k) {
        matrix_(p.rowIdx[k], j) = values[k];
        if (p.upper) matrix_(j, p.rowIdx[k]) = values[k];
      }
    if (!p.upper) {
      lu_.compute(matrix_);
      return lu_.rcond() > 1e-300;
    }
    llt_.compute(matrix_);
    return llt_.info() == Eigen::Success;
  }
  void substitute(const double* b, double* x) override {
    const int n = pattern_->n;
    rhs_ = Eigen::Map<const Eigen::VectorXd>(b, n);  // b and x may alias
    Eigen::Map<Eigen::VectorXd> out(x, n);
    if (pattern_->upper) {
      out = rhs_;
      llt_.solveInPlace(out);
    } else {
      out = lu_.solve(rhs_);
    }
  }
  long factorNnz() const override {
    const long n = pattern_ ? pattern_->n : 0;
    return n * (n + 1) / 2;
  }

 private:
  const SparsePattern* pattern_ = nullptr;
  Eigen::MatrixXd matrix_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  Eigen::VectorXd rhs_;  ///< (n) copy of the right-hand side
};

}  // namespace

std::unique_ptr<LinearSolver> makeDenseSolver() { return std::make_unique<DenseSolver>(); }

}  // namespace gcd
