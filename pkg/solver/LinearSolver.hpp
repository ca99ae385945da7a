// The linear solver behind the interior-point loop: analyse once per sparsity pattern, factor once per
// iteration, solve twice (predictor and corrector) per factorisation. Third-party headers stay out of here.
#pragma once

#include "solver/SolverSettings.hpp"

#include <memory>
#include <vector>

namespace gcd {

/// Pattern of a square sparse matrix in compressed columns, rows sorted: the upper triangle (row <= column)
/// of a symmetric matrix, or the whole pattern of an unsymmetric one.
struct SparsePattern {
  int n = 0;
  bool upper = true;        ///< upper triangle of a symmetric matrix (Cholesky); false: whole matrix (LU)
  std::vector<int> colPtr;  ///< (n + 1)
  std::vector<int> rowIdx;  ///< (nnz)
  long nnz() const { return static_cast<long>(rowIdx.size()); }
};

class LinearSolver {
 public:
  virtual ~LinearSolver() = default;
  /// Symbolic analysis (fill-reducing ordering) of `pattern`; the pattern must stay alive while used.
  virtual void analyse(const SparsePattern& pattern) = 0;
  /// Numeric factorisation of the matrix with the analysed pattern and `values` (nnz, in pattern order).
  /// Returns false when the matrix is not numerically positive definite (Cholesky) or singular (LU).
  virtual bool factor(const double* values) = 0;
  /// x = K^{-1} b, with the last factorisation; b and x have size n and may alias. Timed.
  void solve(const double* b, double* x);
  /// Nonzeros of the factor L (after factor()).
  virtual long factorNnz() const = 0;
  /// The last analyse() took the ordering kept from the one before (reuseOrdering below).
  virtual bool orderingKept() const { return false; }
  /// Seconds spent in solve() since this solver was made.
  double substitutionSeconds() const { return substitutionSeconds_; }

 protected:
  /// The forward and back substitutions of solve().
  virtual void substitute(const double* b, double* x) = 0;

 private:
  double substitutionSeconds_ = 0.0;
};

/// Supernodal/simplicial sparse Cholesky from SuiteSparse CHOLMOD, with the given ordering. reuseOrdering (here
/// and below): a new pattern of the same size is analysed on the last one's ordering while its fill stays
/// within 5 % of a fresh ordering's (SolverSettings::reuseOrdering; off by default).
std::unique_ptr<LinearSolver> makeCholmodSolver(Ordering ordering = Ordering::Auto, bool reuseOrdering = false);
/// Sparse LU from SuiteSparse UMFPACK (symmetric strategy; AMD ordering, or METIS when `metis`): multifrontal
/// (BLAS), for comparison with the supernodal LU.
std::unique_ptr<LinearSolver> makeUmfpackSolver(bool metis = false);
/// Sparse LU from SuiteSparse KLU (AMD ordering, partial pivoting): the supernodal LU's fallback, and for
/// comparison.
std::unique_ptr<LinearSolver> makeKluSolver();
/// Multifrontal supernodal LU without pivoting on CHOLMOD's supernodal analysis of the (symmetric) pattern,
/// the given ordering; a factorisation with a pivot below its floor is redone by KLU, as are the later ones
/// of the same pattern. For unsymmetric matrices with a symmetric pattern and a strong diagonal.
std::unique_ptr<LinearSolver> makeSupernodalLuSolver(Ordering ordering = Ordering::Auto, int threads = 1,
                                                    bool reuseOrdering = false, double zeroFraction = 1.0);
/// Multifrontal supernodal Cholesky L L' on CHOLMOD's supernodal analysis (the same code as the LU, on the
/// upper triangle of a symmetric positive definite matrix). Both take up to two threads (`threads` = 2): the
/// two halves of the elimination tree below its top separators side by side, factorisation and solves.
/// For both, `zeroFraction`: the fraction of CHOLMOD's explicit zeros (cholmod_settings::amalgamate's zrelax)
/// their amalgamated supernodes may hold (kFrontZeros for the 3D programs and the force forms, below).
std::unique_ptr<LinearSolver> makeMultifrontalCholeskySolver(Ordering ordering = Ordering::Auto, int threads = 1,
                                                            bool reuseOrdering = false, double zeroFraction = 1.0);
/// The `zeroFraction` of the multifrontal factorisations of the 3D programs (with second-order cones: ConicKkt's
/// Cholesky) and of every force form (LcpKkt's LU, 2D and 3D). Their analysis amalgamates the supervariables'
/// graph, where the columns' zero thresholds let whole rows of zeros of each body in (25-45 % more entries in
/// the factor than needed); with a quarter, 3D steps are 8-15 % faster (docs/formulation.md, "The numeric
/// Cholesky factorisation"), and the 2D force form's factorisations 19 % (the exported solves of a Coulomb
/// column, 154 at 100 steps: the same statuses and iterations, L + U 21 % smaller). The 2D conic programs keep
/// the columns' thresholds: a quarter there made 26,000 discs 6 % faster (1,500 discs 2 %), but the columns of
/// the Coulomb studies, settled by conic steps, then took other rounding paths, on one of which a Coulomb step
/// failed (the 11th of 100, seed 2: stalled at 7.5e-4 in every substep and release); with the force form's LU
/// alone on a quarter, the 50 validation runs (five packings, 25-400 steps, nu = 0 and 0.01) accept every step.
constexpr double kFrontZeros = 0.25;
/// Dense Cholesky (Eigen LLT): the reference path for tests.
std::unique_ptr<LinearSolver> makeDenseSolver();

}  // namespace gcd
