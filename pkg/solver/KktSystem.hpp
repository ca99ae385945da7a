// The problem-specific half of the interior-point method (Clarabel's KKTSystem, Residuals and Variables
// traits in one seam): a problem form's unknowns besides the complementarity pairs (s, z), its residuals and
// its Newton system. InteriorPointSolver's loop is written once against it and against CompositeCone.
//
// Implemented by ConicKkt (the conic QP of the displacement form: y; pairs s = g - A y, z) and LcpKkt (the
// force form of non-associated sliding: y, sigma; pairs z = -Phi' sigma, kappa). The loop owns s, z, their
// directions ds, dz and the complementarity right-hand side d; the system owns everything else.
#pragma once

#include "solver/CompositeCone.hpp"
#include "solver/ConicProblem.hpp"
#include "solver/LinearSolver.hpp"
#include "solver/SolverStatus.hpp"

#include <Eigen/Core>

#include <algorithm>

namespace gcd {

/// Iterative refinement of a direction: at most this many corrections, usually 0-2; it stops early when a
/// correction no longer shrinks the residual by kRefinementStagnation (the factorisation's accuracy is
/// exhausted, as in a stalled solve).
constexpr int kRefinementSteps = 6;
constexpr double kRefinementStagnation = 0.9;
/// Floor of the force reference of the relative residuals: a problem with no load at all is judged
/// absolutely.
constexpr double kLoadFloor = 1e-6;

inline double infNorm(const Eigen::VectorXd& v) { return v.size() ? v.lpNorm<Eigen::Infinity>() : 0.0; }

/// The force level a gap is weighed against in the complementarity residual: the problem's load level
/// (ConicProblem::loadLevel) when it has one, else loadRef, the largest generalised load (floored).
inline double complementarityReference(double loadLevel, double loadRef) {
  return loadLevel > 0 ? std::max(loadLevel, kLoadFloor) : loadRef;
}

/// The complementarity residual (docs/formulation.md, "Residuals"): the mean s'z (mu) or, if larger, the mean
/// vector part of the second-order cones' s o z, which bounds their directions (s'z alone lets a sliding
/// contact's force and slip be off by the square root of the tolerance), over the mean force plus
/// `reference` (complementarityReference). `forces`: whichever of s, z holds the contact forces.
inline double complementarityResidual(const CompositeCone& cones, const Eigen::VectorXd& s, const Eigen::VectorXd& z,
                                      double mu, const Eigen::VectorXd& forces, double reference) {
  const double mean = std::max(mu, cones.jordanVectorSum(s, z) / cones.degree());
  return mean / (cones.unitDot(forces) / cones.degree() + reference);
}

/// The unconstrained minimiser of 1/2 y'Hy - f'y from the factorisation of H held by `linear`, y its
/// first approximation: refined kRefinementSteps times against the unregularised H. Returns the scaled
/// residual |H y - f| / loadRef; `solves` counts the solves. rhs, dy, hy: workspaces of size n.
double refineUnconstrained(LinearSolver& linear, const Eigen::VectorXd& H, const SparseUpper& Hupper,
                           const Eigen::VectorXd& f, double loadRef, Eigen::VectorXd& y, Eigen::VectorXd& rhs,
                           Eigen::VectorXd& dy, Eigen::VectorXd& hy, int& solves);

/// Scaled KKT residuals of an iterate (SolveInfo has their meaning).
struct ResidualNorms {
  double primal = 0.0;
  double dual = 0.0;
  double complementarity = 0.0;
  double largest() const { return std::max({primal, dual, complementarity}); }
};

class KktSystem {
 public:
  virtual ~KktSystem() = default;

  /// Complementarity rows (size of s and z).
  virtual int rows() const = 0;
  /// Builds the cones of the problem's rows.
  virtual void buildCones(CompositeCone& cones) const = 0;
  /// Sizes the workspaces and (re)computes the reduced pattern; the symbolic analysis when it changed
  /// (info.analyseSeconds, info.symbolicReused).
  virtual void prepare(SolveInfo& info) = 0;
  /// Assembles the reduced matrix with the cones' current scaling (s, z: the current pairs; null at the
  /// initial point, where the cones hold the identity scaling).
  virtual void assemble(const CompositeCone& cones, const Eigen::VectorXd* s, const Eigen::VectorXd* z) = 0;
  /// Factorises it (the loop times this alone). False: it is singular or not positive definite.
  virtual bool factorize() = 0;
  /// The initial point of the first factorisation: the system's own unknowns, and s, z before they are moved
  /// into the cones (the loop does that).
  virtual void initialPoint(Eigen::VectorXd& s, Eigen::VectorXd& z) = 0;
  /// After initialPoint(), the second candidate start: the unknowns at rest (zero), s = g (the slack of
  /// not moving: the gaps) and z the least-squares multipliers of initialPoint(), before the loop moves them
  /// into the cones. False, nothing changed, where the system has none. useLeastSquaresPoint() returns the
  /// unknowns to initialPoint()'s.
  virtual bool restingPoint(Eigen::VectorXd& /*s*/, Eigen::VectorXd& /*z*/) { return false; }
  /// A warm start for a re-solve of the same program with blocks appended: the unknowns set to `y`, s = g - A y,
  /// z the first rows' multipliers `z0` and, beyond them, max(-s, 0) (the loop then moves both into the
  /// cones). False (nothing changed) when the sizes do not fit or the system has none (the force
  /// form: its warm re-solves were measured to fail where the cold ones did not).
  virtual bool warmPoint(const Eigen::VectorXd& /*y*/, const Eigen::VectorXd& /*z0*/, Eigen::VectorXd& /*s*/,
                         Eigen::VectorXd& /*z*/) {
    return false;
  }
  virtual void useLeastSquaresPoint() {}
  /// No complementarity rows: the unconstrained minimiser from the first factorisation, refined. Returns its
  /// scaled residual.
  virtual double solveUnconstrained() = 0;
  /// Residuals of the iterate (own unknowns, s, z) with mu = s'z / degree.
  virtual ResidualNorms residuals(const CompositeCone& cones, const Eigen::VectorXd& s, const Eigen::VectorXd& z,
                                  double mu) = 0;
  /// The Newton direction for the complementarity right-hand side d (Cone.hpp) from one solve with the
  /// factorisation, unrefined: the system's own part, and ds, dz.
  virtual void direction(const CompositeCone& cones, const Eigen::VectorXd& s, const Eigen::VectorXd& z,
                         const Eigen::VectorXd& d, Eigen::VectorXd& ds, Eigen::VectorXd& dz) = 0;
  /// Iterative refinement of the current direction (the last one computed or restored, d its right-hand
  /// side) against the unregularised system until its error is below `refinementTarget` (scaled); ds, dz
  /// recomputed. The loop refines only the direction it takes, not the predictor or a rejected corrector.
  virtual void refine(const CompositeCone& cones, const Eigen::VectorXd& s, const Eigen::VectorXd& z,
                      const Eigen::VectorXd& d, double refinementTarget, Eigen::VectorXd& ds,
                      Eigen::VectorXd& dz) = 0;
  /// Keeps / restores the system's part of the current direction and its right-hand side (around a Gondzio
  /// corrector).
  virtual void keepDirection() = 0;
  virtual void restoreDirection() = 0;
  /// Moves the system's own unknowns by alpha times its direction.
  virtual void step(double alpha) = 0;
  /// Keeps the current iterate's unknowns as the best one / restores them.
  virtual void keepBest() = 0;
  virtual void restoreBest() = 0;
  /// What a run-away iterate proves (its unknowns or multipliers beyond `runAway`, scaled): Infeasible (the
  /// multipliers, along a Farkas certificate: no admissible motion), Unbounded (the unknowns, along a ray of
  /// unbounded descent: a mechanism), or Unsolved when it proves nothing (also while it stays bounded).
  virtual SolverStatus certificate(const CompositeCone& cones, const Eigen::VectorXd& s, const Eigen::VectorXd& z,
                                   double runAway) = 0;
  /// True when the unknowns or the multipliers exceed `bound` (SolverSettings::divergenceBound).
  virtual bool diverged(const Eigen::VectorXd& s, const Eigen::VectorXd& z, double bound) const = 0;
  /// Pairs of triangular solves done since prepare().
  virtual int solves() const = 0;
  /// Seconds of the linear solver's substitutions since it was made (differences time a solve).
  virtual double substitutionSeconds() const = 0;
  /// Nonzeros of the last factor.
  virtual long factorNnz() const = 0;
};

}  // namespace gcd
