// Settings of the primal-dual interior-point solver (paper 4.2-4.3). One typed struct, validated in one place.
#pragma once

namespace gcd {

/// Fill-reducing ordering of the sparse factorisations (CHOLMOD's analysis, for the Cholesky of the conic
/// programs and the LU of the force form).
enum class Ordering {
  Auto,              ///< AMD below 30,000 unknowns; AMD and METIS above, the one with less fill kept
  Amd,               ///< approximate minimum degree
  Metis,             ///< METIS nested dissection of the graph of K
  NestedDissection,  ///< CHOLMOD's own nested dissection (METIS-based, constrained minimum degree within)
};

/// The sparse Cholesky factorisation of the conic programs' reduced matrix (ConicKkt).
enum class ConicCholesky {
  Auto,          ///< Multifrontal, but Cholmod for programs with second-order cones (3D) of 150,000 unknowns or more
  Multifrontal,  ///< gcd's multifrontal supernodal Cholesky on CHOLMOD's analysis (the ordering above)
  Cholmod,       ///< SuiteSparse CHOLMOD's own numeric factorisation
};

/// The sparse LU of the force form's unsymmetric reduced matrix (LcpKkt).
enum class ForceFormLu {
  Supernodal,  ///< gcd's multifrontal supernodal LU on CHOLMOD's analysis (the ordering above; KLU for a
               ///< factorisation without a usable unpivoted pivot)
  Klu,         ///< SuiteSparse KLU (AMD, partial pivoting), for comparison
  Umfpack,     ///< SuiteSparse UMFPACK (symmetric strategy, METIS), for comparison
};

struct SolverSettings {
  /// Convergence tolerance on the KKT residuals (eq. 52) of the internally non-dimensionalised problem:
  /// penetration (primal residual) in mean radii, force imbalance (dual residual) relative to the largest
  /// load or contact force, and complementarity (the force-weighted mean gap of loaded contacts, in mean
  /// radii). The paper's 1e-6 by default. Range (0, 1).
  double tolerance = 1e-6;
  /// A solve that stalls or runs out of iterations returns its best iterate; below this residual it is
  /// AlmostSolved (usable: the paper's 4.5 accepts such steps), above it the failure status. Range
  /// [tolerance, 1).
  double acceptableTolerance = 1e-4;
  /// Maximum number of interior-point iterations (each one numeric factorisation). Range >= 1.
  int maxIterations = 50;
  /// Stall rule (paper 4.5: with nu < mu progress often stalls, "usually after 40 or so iterations"): the
  /// loop stops when the best residual has not halved in this many iterations, when three steps in a
  /// row are shorter than 1e-8, or when the residual jumps 1000-fold above the best one (directions that
  /// have run out of precision). It then returns its best iterate with status Solved, AlmostSolved (at most
  /// acceptableTolerance) or Stalled, and SolveInfo::stalled set. Range >= 1.
  int stallIterations = 10;
  /// Fraction of the step to the boundary of the positive orthant / cone (the paper's theta ~ 0.9 in
  /// eq. 51; 0.99 is the usual choice with Mehrotra's corrector). Range (0, 1).
  double stepFraction = 0.99;
  /// Static regularisation added to the diagonal of the reduced Newton matrix K: for the conic programs
  /// relative to each diagonal entry (regularization * max(K_ii, 1)), for the force form's LCP relative to
  /// the mean of its diagonal. It changes the Newton direction, never the problem solved. Range [0, 1e-2].
  double regularization = 1e-10;
  /// Dual regularisation rho of the factorised system (scaled units): D = lambda/s is replaced by
  /// 1/(s/lambda + rho) <= 1/rho in K, which bounds K's condition number near the solution. Iterative
  /// refinement against the unregularised system removes its effect on the direction. Range [0, 1e-4].
  double dualRegularization = 1e-9;
  /// Mehrotra's predictor-corrector (4.3). Off: one Newton step per iteration with barrier gamma*s'lambda
  /// (eq. 48), gamma = 0.5/m. Kept for comparison; on is the default.
  bool predictorCorrector = true;
  /// Gondzio's multiple centrality correctors per iteration, on top of Mehrotra's (each one more solve with
  /// the same factorisation, kept only when it lengthens the step). Measured on settled packings: 2 cut the
  /// iterations from 12 to 8 at 1,500 discs and from 29 to 22 at 26,000. Range [0, 10].
  int centralityCorrectors = 2;
  /// A scaled primal variable (displacement in mean radii) above this bound is taken as the sign of an
  /// unbounded program (a mechanism in the static limit); a scaled multiplier above it as infeasibility.
  double divergenceBound = 1e10;
  /// Use the dense Cholesky path instead of CHOLMOD (for tests and small problems only).
  bool dense = false;
  /// Ordering of the sparse factorisations.
  Ordering ordering = Ordering::Auto;
  /// When the pattern of K changes (a contact enters or leaves the program between steps) with the same
  /// unknowns, analyse it on the last pattern's fill-reducing ordering instead of computing a new one, while
  /// the factor's fill per entry of K stays within 5 % of the fresh ordering's (then a fresh one): about the
  /// same factor, another rounding, and the ordering part of the solver's state - a run continued from a
  /// checkpoint (a new solver) then agrees with the uninterrupted one only to rounding. Off by default for
  /// that reason. Not stored with a problem (a replay analyses once).
  bool reuseOrdering = false;
  /// The conic programs' Cholesky and the force form's LU. Not stored with a problem
  /// (docs/problem-format.md): a replay uses the defaults.
  ConicCholesky conicCholesky = ConicCholesky::Auto;
  ForceFormLu forceFormLu = ForceFormLu::Supernodal;
  /// Threads of gcd's own factorisations and solves (the multifrontal Cholesky, the supernodal LU): 2 takes
  /// the two halves of the elimination tree below its top separators side by side (from 1e6 flops of
  /// factorisation work on); more than 2 is taken as 2; 0 (the default) follows OpenMP's thread count (YADE's
  /// -j, OMP_NUM_THREADS: one thread unless more are asked for), at most 2. CHOLMOD, KLU and UMFPACK stay
  /// single-threaded. Range [0, 64].
  int threads = 0;
};

/// @throws InputError naming the setting, its value and its range.
void validate(const SolverSettings& settings);

/// The threads gcd's factorisations take for the setting `threads` (SolverSettings::threads): 1 or 2 (0:
/// OpenMP's thread count, at most 2).
int factorisationThreads(int threads);

/// Every field equal (a solver built with `a` behaves as one built with `b`).
bool operator==(const SolverSettings& a, const SolverSettings& b);

}  // namespace gcd
