// Outcome and statistics of one interior-point solve.
#pragma once

#include <vector>

namespace gcd {

enum class SolverStatus {
  Unsolved,               ///< no solve has finished (the default)
  Solved,                 ///< KKT residuals below tolerance
  AlmostSolved,           ///< stalled or out of iterations, best iterate below SolverSettings::acceptableTolerance
                          ///< (SolveInfo::stalled tells which)
  MaxIterations,          ///< iteration limit reached, best iterate above the acceptable tolerance
  Stalled,                ///< the residual stopped decreasing (SolverSettings::stallIterations), best iterate
                          ///< above the acceptable tolerance
  Infeasible,             ///< the multipliers run away along a certificate of infeasibility (A'z = 0,
                          ///< g'z < 0): no admissible motion, e.g. an over-constrained squeeze
  Unbounded,              ///< the unknowns run away along a direction of unbounded descent (H y = 0,
                          ///< f'y > 0, -A y in K): a mechanism
  InfeasibleOrUnbounded,  ///< iterates diverge without a certificate of either
  NumericalError,         ///< factorisation failed or a NaN appeared
};

const char* toString(SolverStatus status);

/// Per-solve statistics (Drake's SolverStats, Clarabel's Info).
struct SolveInfo {
  SolverStatus status = SolverStatus::Unsolved;
  int iterations = 0;                   ///< interior-point iterations done
  int factorizations = 0;               ///< numeric factorisations done (iterations + the initial point)
  int solves = 0;                       ///< forward/back substitution pairs (directions, refinement)
  double residual = 0.0;                ///< final scaled KKT residual: max of the three below
  bool stalled = false;                 ///< the loop ended on the stall rule (SolverSettings::stallIterations)
  double primalResidual = 0.0;          ///< final ||A y + s - g||_inf (scaled: in mean radii)
  double dualResidual = 0.0;            ///< final ||H y - f + A' lambda||_inf / max(||f||_inf, ||A' lambda||_inf)
  /// final complementarity: the larger of (s' lambda / m) / (mean lambda + ||f||_inf) and the duality gap
  /// s' lambda / ||f||_1 (scaled: relative to the work of the loads over one mean radius)
  double complementarity = 0.0;
  std::vector<double> residualHistory;  ///< residual at the start of each iteration, and the final one
  std::vector<double> stepLengths;      ///< step length of each iteration
  double analyseSeconds = 0.0;          ///< symbolic analysis (0 when reused from the previous solve)
  double factorizationSeconds = 0.0;    ///< all numeric factorisations of this solve
  double substitutionSeconds = 0.0;     ///< all forward/back substitutions (the `solves`) of this solve
  double solveSeconds = 0.0;            ///< whole solve, including the above
  long factorNnz = 0;                   ///< nonzeros of the Cholesky factor
  int rows = 0;                         ///< constraint rows
  int unknowns = 0;                     ///< free DOFs
  bool symbolicReused = false;          ///< the ordering of the previous solve was reused
  bool orderingKept = false;            ///< a new pattern analysed on the previous one's ordering (reuseOrdering)
  /// Force form: contacts whose tangential spring was softened to release a jam (JamRelease.hpp), counted
  /// over every attempt like the cost
  int softenedContacts = 0;

  /// Adds a later solve of the same step (a substep, or a re-solve with added contacts): iterations,
  /// factorisations, solves and times are summed; the per-iteration records (residualHistory,
  /// stepLengths) and sizes become the later solve's; a usable later solve (Solved or AlmostSolved) makes
  /// the residuals the worst so far, the status AlmostSolved if either was, and stalled if either was; an
  /// unusable one makes the status, residual and stalled its own.
  void accumulate(const SolveInfo& later);
  /// Adds only the cost of a later solve (iterations, factorisations, solves, times): an attempt that failed
  /// and was replaced by others (a step split further), whose residual is not part of the answer.
  void accumulateCost(const SolveInfo& later);
  /// Replaces the cost (the fields accumulateCost adds) by `total`'s, e.g. the cost of every attempt of a
  /// split step.
  void setCost(const SolveInfo& total);
};

}  // namespace gcd
