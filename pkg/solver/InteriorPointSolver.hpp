// Primal-dual interior-point method with Mehrotra's predictor-corrector and Gondzio's centrality correctors
// (paper 4.2-4.3), written once against two seams (Clarabel's solver/core):
//   - the cones of the problem's rows (CompositeCone: Orthant, SecondOrderCone): interior points, the
//     Nesterov-Todd scaling, the complementarity right-hand sides in the cones' Jordan algebra, step lengths;
//   - the problem form's KKT system (KktSystem: ConicKkt for the conic QP of the displacement form, LcpKkt
//     for the force form of non-associated sliding): its unknowns, residuals and Newton directions through
//     one factorisation of the reduced matrix per iteration.
// Every iteration is one numeric factorisation and a few solves with it (predictor, corrector, correctors,
// refinement); the symbolic analysis is done once per sparsity pattern and reused while it stays the same.
// No allocation inside the iteration loop: every workspace array is sized before it (tested in
// AllocationTest; the linear solver's own calls may allocate: CHOLMOD's numeric factorisation of the K it
// is handed already permuted copies nothing, KLU's refactorisation allocates nothing). With two threads, a
// large program's shared operations (factorisations, products, assembly, step lengths) are each handed half
// to the process's second thread, which is started once and waits between tasks (util/TwoThreads.hpp):
// that allocates nothing either (tested).
#pragma once

#include "solver/CompositeCone.hpp"
#include "solver/ConicKkt.hpp"
#include "solver/ConicProblem.hpp"
#include "solver/LcpKkt.hpp"
#include "solver/LcpProblem.hpp"
#include "solver/SolverSettings.hpp"
#include "solver/SolverStatus.hpp"

#include <Eigen/Core>

#include <memory>

namespace gcd {

/// Unknowns y, slacks s = g - A y and cone multipliers z (the contact forces) of a conic solve.
struct ConicSolution {
  Eigen::VectorXd y;  ///< (n)
  Eigen::VectorXd s;  ///< (m)
  Eigen::VectorXd z;  ///< (m)
};

/// Unknowns y, forces sigma, force slacks z = -Phi' sigma and flow multipliers kappa of a force-form solve.
struct LcpSolution {
  Eigen::VectorXd y;      ///< (n)
  Eigen::VectorXd sigma;  ///< (k)
  Eigen::VectorXd z;      ///< (m)
  Eigen::VectorXd kappa;  ///< (m)
};

class InteriorPointSolver {
 public:
  /// @throws InputError if a setting is outside its range (see SolverSettings).
  explicit InteriorPointSolver(const SolverSettings& settings = {});

  /// Solves `problem`. On return `solution` holds the last (or best) iterate whatever the status; the caller
  /// decides whether to use it (a step uses it only when the status is Solved or AlmostSolved).
  SolveInfo solve(const ConicProblem& problem, ConicSolution& solution);
  SolveInfo solve(const LcpProblem& problem, LcpSolution& solution);

  const SolverSettings& settings() const { return settings_; }

  /// Solves `problem`, `solution`'s program with blocks appended (a step's re-solve with the reserve's pairs, or
  /// pairs the contact check added), from `solution`'s unknowns and multipliers moved into the cones
  /// (KktSystem::warmPoint) instead of the cold start, and again from the cold start if that does not solve it
  /// (the cost of both counted).
  SolveInfo resolve(const ConicProblem& problem, ConicSolution& solution);

 private:
  /// What the termination rules remember across iterations.
  struct Progress {
    double best = 0.0;         ///< lowest residual so far
    double bestPrimal = 0.0, bestDual = 0.0, bestComplementarity = 0.0;
    double windowBest = 0.0;   ///< residual at the last halving
    int windowStart = 0;       ///< iteration of the last halving
    int shortSteps = 0;        ///< consecutive steps shorter than kStallStep
  };

  SolveInfo solveConic(const ConicProblem& problem, ConicSolution& solution, bool warm);
  /// `warm`: from warmY_, warmZ_ (resolve) rather than the cold start.
  SolveInfo run(KktSystem& kkt, Eigen::VectorXd& s, Eigen::VectorXd& z, SolveInfo info, bool warm = false);
  bool factor(KktSystem& kkt, const Eigen::VectorXd* s, const Eigen::VectorXd* z, SolveInfo& info);
  void start(KktSystem& kkt, Eigen::VectorXd& s, Eigen::VectorXd& z);
  void moveIntoCones(Eigen::VectorXd& s, Eigen::VectorXd& z) const;
  ResidualNorms initialResidual(KktSystem& kkt, const Eigen::VectorXd& s, const Eigen::VectorXd& z);
  void measure(KktSystem& kkt, const Eigen::VectorXd& s, const Eigen::VectorXd& z, double mu, int iteration,
               SolveInfo& info);
  SolverStatus termination(KktSystem& kkt, const Eigen::VectorXd& s, const Eigen::VectorXd& z, int iteration,
                           const SolveInfo& info, Progress& progress);
  double searchDirection(KktSystem& kkt, const Eigen::VectorXd& s, const Eigen::VectorXd& z, double mu,
                         double refinementTarget);
  SolveInfo finish(KktSystem& kkt, Eigen::VectorXd& s, Eigen::VectorXd& z, SolverStatus status,
                   const Progress& progress, SolveInfo& info) const;

  SolverSettings settings_;
  std::unique_ptr<ConicKkt> conic_;  ///< on demand: each keeps its pattern and factorisation between solves
  std::unique_ptr<LcpKkt> lcp_;
  CompositeCone cones_;

  // Loop workspace (m complementarity rows).
  Eigen::VectorXd ds_;      ///< (m) direction of s
  Eigen::VectorXd dz_;      ///< (m) direction of z
  Eigen::VectorXd d_;       ///< (m) complementarity right-hand side (Cone.hpp)
  Eigen::VectorXd keepDs_;  ///< (m) direction before a centrality corrector
  Eigen::VectorXd keepDz_;  ///< (m)
  Eigen::VectorXd keepD_;   ///< (m)
  Eigen::VectorXd bestS_;   ///< (m) best iterate
  Eigen::VectorXd bestZ_;   ///< (m)
  Eigen::VectorXd warmY_, warmZ_;  ///< resolve's starting point (copies: the solve overwrites the solution)
  double startSeconds_ = 0.0;  ///< clock at the start of the current solve
  double startSubstitution_ = 0.0;  ///< the KKT system's substitution seconds at the start of the solve
};

}  // namespace gcd
