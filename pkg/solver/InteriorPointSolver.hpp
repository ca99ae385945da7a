// Primal-dual interior-point method with Mehrotra's predictor-corrector (paper 4.2-4.3) for the QP of
// QpProblem.hpp. Each iteration is one numeric Cholesky factorisation of the reduced Newton matrix
//
//     K = H + A' D A,   D = Lambda S^{-1}   (FORMULATION.md; the paper's eqs. 55-57 with C* eliminated),
//
// of the size of the unknowns, and two triangular solves (predictor and corrector). The symbolic analysis
// is done once per sparsity pattern and reused across solves while the pattern stays the same.
//
// Seams (Clarabel's solver/core): residuals, per-block scaling (D for orthant rows; the Nesterov-Todd W of
// second-order cones plugs in here), the KKT solve through LinearSolver, step length, termination.
// No allocation inside the iteration loop: every workspace array is sized before it.
#pragma once

#include "solver/LinearSolver.hpp"
#include "solver/QpProblem.hpp"
#include "solver/SolverSettings.hpp"
#include "solver/SolverStatus.hpp"

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace gcd {

/// Primal y, slacks s = g - A y and multipliers lambda (the contact forces) of a displacement-form solve.
/// Force form (QpProblem::forceForm): y, the forces sigma, the force slacks s = z = -Phi' sigma and the
/// kinematic multipliers lambda = kappa.
struct QpSolution {
  Eigen::VectorXd y;       ///< (n)
  Eigen::VectorXd s;       ///< (m)
  Eigen::VectorXd lambda;  ///< (m)
  Eigen::VectorXd sigma;   ///< (k) force form only
};

class InteriorPointSolver {
 public:
  /// @throws InputError if a setting is outside its range (see SolverSettings).
  explicit InteriorPointSolver(const SolverSettings& settings = {});

  /// Solves `problem`. On return `solution` holds the last iterate whatever the status; the caller decides
  /// whether to use it (a step uses it only when the status is Solved).
  SolveInfo solve(const QpProblem& problem, QpSolution& solution);

  const SolverSettings& settings() const { return settings_; }

 private:
  void preparePattern(const QpProblem& problem, SolveInfo& info);
  void assembleK(const QpProblem& problem);
  void newtonDirection(const QpProblem& problem);
  void solveReduced(const QpProblem& problem, const Eigen::VectorXd& r1, const Eigen::VectorXd& r2,
                    Eigen::VectorXd& dy, Eigen::VectorXd& dl);
  double maxStep() const;
  // Force form (QpProblem::forceForm).
  void assembleForceBlocks(const QpProblem& problem, const Eigen::VectorXd& d);
  void newtonDirectionForce(const QpProblem& problem);
  void solveReducedForce(const QpProblem& problem, const Eigen::VectorXd& r1, const Eigen::VectorXd& r2,
                         Eigen::VectorXd& dy, Eigen::VectorXd& dsig);

  SolverSettings settings_;
  std::unique_ptr<LinearSolver> symmetric_;  ///< Cholesky of the QP's K (CHOLMOD, or dense)
  std::unique_ptr<LinearSolver> lu_;         ///< LU of the LCP's unsymmetric K (KLU, or dense), on demand
  LinearSolver* linear_ = nullptr;           ///< the one of the analysed pattern

  // Pattern of K and where each block's local upper-triangle entries land in kValues_.
  std::vector<int> keyDofStart_;  ///< dofStart of the analysed pattern (to detect a change)
  std::vector<int> keyDofs_;      ///< dofs of the analysed pattern
  int keyN_ = -1;
  SparsePattern pattern_;
  std::vector<int> diagPos_;      ///< (n) position of K(i,i) in kValues_
  std::vector<int> blockMapStart_;  ///< (blocks + 1) into blockMap_
  std::vector<int> blockMap_;     ///< per block, nd*(nd+1)/2 positions (local pairs a <= b, row-major)
  std::vector<int> patternCount_; ///< (n + 1) entries per column before de-duplication, prefix sums
  std::vector<int> patternRows_;  ///< rows of those entries, bucketed by column
  std::vector<int> patternFill_;  ///< (n) fill pointers

  // Iteration workspace (sizes: n unknowns, m rows).
  Eigen::VectorXd kValues_;  ///< (nnz of K) values in pattern order
  Eigen::VectorXd Dreg_;     ///< (m) 1 / (s / lambda + rho): the regularised D of the factorised K
  Eigen::VectorXd rd_;       ///< (n) dual residual H y - f + A' lambda
  Eigen::VectorXd atl_;      ///< (n) A' lambda
  Eigen::VectorXd rp_;       ///< (m) primal residual A y + s - g
  Eigen::VectorXd rc_;       ///< (m) complementarity right-hand side
  Eigen::VectorXd w_;        ///< (m) D~ r2
  Eigen::VectorXd r1_;       ///< (n) -rd
  Eigen::VectorXd r2_;       ///< (m) -rp + rc / lambda
  Eigen::VectorXd e1_;       ///< (n) refinement residual, first block
  Eigen::VectorXd e2_;       ///< (m) refinement residual, second block
  Eigen::VectorXd cy_;       ///< (n) refinement correction
  Eigen::VectorXd cl_;       ///< (m) refinement correction
  Eigen::VectorXd rhs_;      ///< (n) Newton right-hand side
  Eigen::VectorXd ay_;       ///< (m) A y or A dy
  Eigen::VectorXd dy_;       ///< (n) direction
  Eigen::VectorXd ds_;       ///< (m) direction
  Eigen::VectorXd dl_;       ///< (m) direction
  // Current iterate, referenced from the caller's QpSolution during solve().
  Eigen::VectorXd bestY_;    ///< (n) iterate with the lowest residual
  Eigen::VectorXd bestS_;    ///< (m)
  Eigen::VectorXd bestL_;    ///< (m)
  Eigen::VectorXd keepDy_;   ///< (n) direction before a centrality corrector
  Eigen::VectorXd keepDs_;   ///< (m)
  Eigen::VectorXd keepDl_;   ///< (m)
  Eigen::VectorXd keepRc_;   ///< (m)
  // Force form workspace (k force components).
  std::vector<int> wStart_;  ///< (blocks + 1) into wValues_, xValues_: k_b x k_b per block
  std::vector<double> wValues_;  ///< W_b = Psi_b D_b Phi_b', row-major, unregularised
  std::vector<double> xValues_;  ///< (W_b + rho I)^{-1}, row-major
  Eigen::VectorXd dForce_;   ///< (m) D = kappa / z of the factorised K
  Eigen::VectorXd rk_;       ///< (k) kinematic residual B y - c - Psi kappa
  Eigen::VectorXd bsig_;     ///< (n) B' sigma
  Eigen::VectorXd kr2_;      ///< (k) second block of the reduced right-hand side
  Eigen::VectorXd ke2_;      ///< (k) its refinement residual
  Eigen::VectorXd kw_;       ///< (k) X r2
  Eigen::VectorXd kby_;      ///< (k) B dy
  Eigen::VectorXd dsig_;     ///< (k) direction
  Eigen::VectorXd csig_;     ///< (k) refinement correction
  Eigen::VectorXd keepDsig_; ///< (k)
  Eigen::VectorXd bestSig_;  ///< (k)
  Eigen::VectorXd mv_;       ///< (m) scratch
  double lastSigma_ = 0.0;   ///< Mehrotra's centring parameter of the current iteration
  double refinementTarget_ = 0.0;  ///< iterative refinement stops below this scaled residual
  double dualScale_ = 1.0;         ///< force reference of the dual residual this iteration
  int solves_ = 0;                 ///< triangular solve pairs of the current solve
  Eigen::VectorXd* y_ = nullptr;
  Eigen::VectorXd* s_ = nullptr;
  Eigen::VectorXd* l_ = nullptr;
  Eigen::VectorXd* sig_ = nullptr;
};

}  // namespace gcd
