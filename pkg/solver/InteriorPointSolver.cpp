#include "solver/InteriorPointSolver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace gcd {

const char* toString(SolverStatus status) {
  switch (status) {
    case SolverStatus::Unsolved: return "unsolved";
    case SolverStatus::Solved: return "solved";
    case SolverStatus::AlmostSolved: return "almost solved";
    case SolverStatus::MaxIterations: return "max iterations";
    case SolverStatus::Stalled: return "stalled";
    case SolverStatus::Infeasible: return "infeasible";
    case SolverStatus::Unbounded: return "unbounded";
    case SolverStatus::InfeasibleOrUnbounded: return "infeasible or unbounded";
    case SolverStatus::NumericalError: return "numerical error";
  }
  return "unknown";
}

void SolveInfo::accumulateCost(const SolveInfo& later) {
  iterations += later.iterations;
  factorizations += later.factorizations;
  solves += later.solves;
  softenedContacts += later.softenedContacts;
  analyseSeconds += later.analyseSeconds;
  factorizationSeconds += later.factorizationSeconds;
  substitutionSeconds += later.substitutionSeconds;
  solveSeconds += later.solveSeconds;
}

void SolveInfo::setCost(const SolveInfo& total) {
  iterations = factorizations = solves = softenedContacts = 0;
  analyseSeconds = factorizationSeconds = substitutionSeconds = solveSeconds = 0.0;
  accumulateCost(total);
}

void SolveInfo::accumulate(const SolveInfo& later) {
  accumulateCost(later);
  residualHistory = later.residualHistory;
  stepLengths = later.stepLengths;
  factorNnz = later.factorNnz;
  rows = later.rows;
  unknowns = later.unknowns;
  symbolicReused = later.symbolicReused;
  orderingKept = later.orderingKept;
  if (later.status != SolverStatus::Solved && later.status != SolverStatus::AlmostSolved) {
    status = later.status;
    residual = later.residual;
    stalled = later.stalled;
    return;
  }
  residual = std::max(residual, later.residual);
  primalResidual = std::max(primalResidual, later.primalResidual);
  dualResidual = std::max(dualResidual, later.dualResidual);
  complementarity = std::max(complementarity, later.complementarity);
  if (later.status == SolverStatus::AlmostSolved) status = SolverStatus::AlmostSolved;
  stalled = stalled || later.stalled;
}

namespace {

using Clock = std::chrono::steady_clock;
double now() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kStallStep = 1e-8;       // a step this short makes no progress
constexpr double kDivergenceJump = 1e3;   // a residual this far above the best: directions out of precision
constexpr double kInteriorFloor = 1e-8;   // the initial point's distance into the cones, at least
constexpr double kCentredStart = 1e-3;    // a resting start's complementarity, at least, over its residual
// Unknowns or multipliers beyond this (scaled: displacements in mean radii, forces in the force scale) are
// checked for a certificate of unboundedness or infeasibility when a solve fails. (Where y = 0 is feasible,
// as for any scene without overlaps and squeezing motions, g'z >= 0 for every z in K and no false
// certificate of infeasibility exists.)
constexpr double kRunAway = 1e3;

}  // namespace

InteriorPointSolver::InteriorPointSolver(const SolverSettings& settings) : settings_(settings) {
  validate(settings_);
}

SolveInfo InteriorPointSolver::solve(const ConicProblem& pb, ConicSolution& sol) { return solveConic(pb, sol, false); }

SolveInfo InteriorPointSolver::resolve(const ConicProblem& pb, ConicSolution& sol) {
  warmY_ = sol.y;
  warmZ_ = sol.z;
  SolveInfo info = solveConic(pb, sol, true);
  if (info.status == SolverStatus::Solved || info.status == SolverStatus::AlmostSolved) return info;
  SolveInfo cold = solveConic(pb, sol, false);
  cold.accumulateCost(info);
  return cold;
}

SolveInfo InteriorPointSolver::solveConic(const ConicProblem& pb, ConicSolution& sol, bool warm) {
  if (!conic_) conic_ = std::make_unique<ConicKkt>(settings_);
  conic_->bind(pb, sol.y);
  SolveInfo info;
  info.rows = pb.rows();
  info.unknowns = pb.n;
  return run(*conic_, sol.s, sol.z, info, warm);
}

SolveInfo InteriorPointSolver::solve(const LcpProblem& pb, LcpSolution& sol) {
  if (!lcp_) lcp_ = std::make_unique<LcpKkt>(settings_);
  lcp_->bind(pb, sol.y, sol.sigma);
  SolveInfo info;
  info.rows = pb.rows();
  info.unknowns = pb.n;
  return run(*lcp_, sol.z, sol.kappa, info);
}

// The algorithm. (s, z) are the complementarity pairs of the KKT system's rows.
SolveInfo InteriorPointSolver::run(KktSystem& kkt, Eigen::VectorXd& s, Eigen::VectorXd& z, SolveInfo info, bool warm) {
  startSeconds_ = now();
  startSubstitution_ = kkt.substitutionSeconds();
  const int m = kkt.rows();
  kkt.prepare(info);
  kkt.buildCones(cones_);
  cones_.setThreads(factorisationThreads(settings_.threads));
  s.setZero(m);
  z.setZero(m);
  for (Eigen::VectorXd* v : {&ds_, &dz_, &d_, &keepDs_, &keepDz_, &keepD_, &bestS_, &bestZ_}) v->setZero(m);
  info.residualHistory.reserve(static_cast<size_t>(settings_.maxIterations) + 2);
  info.stepLengths.reserve(static_cast<size_t>(settings_.maxIterations) + 1);
  Progress progress;
  progress.best = progress.windowBest = kInfinity;

  // The first factorisation, with W = I: the initial point's (start).
  cones_.setIdentityScaling();
  if (!factor(kkt, nullptr, nullptr, info)) return finish(kkt, s, z, SolverStatus::NumericalError, progress, info);
  if (m == 0) {
    info.dualResidual = info.residual = kkt.solveUnconstrained();
    info.residualHistory.push_back(info.residual);
    if (!std::isfinite(info.residual)) return finish(kkt, s, z, SolverStatus::NumericalError, progress, info);
    return finish(kkt, s, z, info.residual <= settings_.tolerance ? SolverStatus::Solved : SolverStatus::Unbounded,
                  progress, info);
  }
  if (warm && kkt.warmPoint(warmY_, warmZ_, s, z))
    moveIntoCones(s, z);
  else
    start(kkt, s, z);

  for (int it = 0;; ++it) {
    const double mu = s.dot(z) / cones_.degree();
    measure(kkt, s, z, mu, it, info);
    const SolverStatus stop = termination(kkt, s, z, it, info, progress);
    if (stop != SolverStatus::Unsolved) return finish(kkt, s, z, stop, progress, info);

    // Newton direction: the reduced solve must not add more than a small fraction of the tolerance to the
    // residuals.
    if (!cones_.updateScaling(s, z, settings_.dualRegularization) || !factor(kkt, &s, &z, info))
      return finish(kkt, s, z, SolverStatus::NumericalError, progress, info);
    // An inexact Newton direction: its error a thousandth of the residual it is to reduce (and a tenth of the
    // tolerance near the end) does not slow the iteration and spares refinement solves while the residual is
    // large. (A hundredth spared more but cost iterations on the largest packings: 29 -> 38 at 100,000 discs.)
    const double refinementTarget = std::max(0.1 * settings_.tolerance, 1e-3 * info.residual);
    const double alpha = std::min(1.0, settings_.stepFraction * searchDirection(kkt, s, z, mu, refinementTarget));
    info.stepLengths.push_back(alpha);
    // No progress for three iterations: the directions are no longer accurate enough to move.
    progress.shortSteps = alpha < kStallStep ? progress.shortSteps + 1 : 0;
    if (progress.shortSteps >= 3) return finish(kkt, s, z, SolverStatus::Stalled, progress, info);
    kkt.step(alpha);
    s += alpha * ds_;
    z += alpha * dz_;
  }
}

bool InteriorPointSolver::factor(KktSystem& kkt, const Eigen::VectorXd* s, const Eigen::VectorXd* z,
                                 SolveInfo& info) {
  kkt.assemble(cones_, s, z);
  const double t0 = now();
  const bool ok = kkt.factorize();
  info.factorizationSeconds += now() - t0;
  ++info.factorizations;
  info.factorNnz = kkt.factorNnz();
  return ok;
}

// Mehrotra's shifts of the least-squares point into the cones, which keep the two scales of s and z:
// first by 1.5 times the most negative spectral value, then both by half the duality gap over the other's
// sum.
void InteriorPointSolver::moveIntoCones(Eigen::VectorXd& s, Eigen::VectorXd& z) const {
  cones_.shiftByUnit(s, std::max(-1.5 * cones_.minSpectral(s), 0.0));
  cones_.shiftByUnit(z, std::max(-1.5 * cones_.minSpectral(z), 0.0));
  const double sz = s.dot(z);
  const double sumS = cones_.unitDot(s), sumZ = cones_.unitDot(z);
  cones_.shiftByUnit(s, 0.5 * sz / std::max(sumZ, 1e-300));
  cones_.shiftByUnit(z, 0.5 * sz / std::max(sumS, 1e-300));
  cones_.floorInterior(s, kInteriorFloor);
  cones_.floorInterior(z, kInteriorFloor);
}

// The initial point, from the first factorisation. Of the least-squares point and the resting point
// (KktSystem::restingPoint), both moved into the cones, the loop starts from the one of lower residual,
// unless the resting point lies on the cones' boundary, its complementarity below kCentredStart of its
// residual: where every row touches at the start (g = 0, s at the interior floor) it has nothing to centre
// on, and the iterates run along the boundary (a single impact stalls at 2e-8; a mechanism in the static
// limit crawls, its free direction damped by the static regularisation of a matrix whose contact terms grow
// without bound). Measured on the settled deposits of gcd-bench: 26,000 discs 21 -> 18 iterations, 64,000
// 25 -> 19; the stored biaxial increment 17 -> 12, the stored column step 13 -> 11 (part of it accuracy:
// docs/formulation.md, "Initial point").
void InteriorPointSolver::start(KktSystem& kkt, Eigen::VectorXd& s, Eigen::VectorXd& z) {
  kkt.initialPoint(s, z);
  moveIntoCones(s, z);
  const double leastSquares = initialResidual(kkt, s, z).largest();
  if (!kkt.restingPoint(keepDs_, keepDz_)) return;
  moveIntoCones(keepDs_, keepDz_);
  const ResidualNorms atRest = initialResidual(kkt, keepDs_, keepDz_);
  if (atRest.largest() < leastSquares && atRest.complementarity >= kCentredStart * atRest.largest()) {
    s = keepDs_;
    z = keepDz_;
  } else {
    kkt.useLeastSquaresPoint();
  }
}

// The scaled residuals of a candidate initial point.
ResidualNorms InteriorPointSolver::initialResidual(KktSystem& kkt, const Eigen::VectorXd& s,
                                                   const Eigen::VectorXd& z) {
  return kkt.residuals(cones_, s, z, s.dot(z) / cones_.degree());
}

// Residuals (eq. 52) of the iterate, recorded.
void InteriorPointSolver::measure(KktSystem& kkt, const Eigen::VectorXd& s, const Eigen::VectorXd& z, double mu,
                                  int iteration, SolveInfo& info) {
  const ResidualNorms r = kkt.residuals(cones_, s, z, mu);
  info.primalResidual = r.primal;
  info.dualResidual = r.dual;
  info.complementarity = r.complementarity;
  info.residual = r.largest();
  info.residualHistory.push_back(info.residual);
  info.iterations = iteration;
}

// Termination (SolverSettings): converged; the best iterate kept; run-away iterates; out of iterations; the
// stall rule (a 1000-fold jump above the best, or no halving of the best in stallIterations iterations).
SolverStatus InteriorPointSolver::termination(KktSystem& kkt, const Eigen::VectorXd& s, const Eigen::VectorXd& z,
                                              int iteration, const SolveInfo& info, Progress& p) {
  const double residual = info.residual;
  if (!std::isfinite(residual)) return SolverStatus::NumericalError;
  if (residual <= settings_.tolerance) return SolverStatus::Solved;
  if (residual <= 0.5 * p.windowBest) {
    p.windowBest = residual;
    p.windowStart = iteration;
  }
  if (residual < p.best) {
    p.best = residual;
    p.bestPrimal = info.primalResidual;
    p.bestDual = info.dualResidual;
    p.bestComplementarity = info.complementarity;
    bestS_ = s;
    bestZ_ = z;
    kkt.keepBest();
  }
  if (kkt.diverged(s, z, settings_.divergenceBound)) {
    const SolverStatus proof = kkt.certificate(cones_, s, z, kRunAway);
    return proof == SolverStatus::Unsolved ? SolverStatus::InfeasibleOrUnbounded : proof;
  }
  if (iteration == settings_.maxIterations) return SolverStatus::MaxIterations;
  if (residual > kDivergenceJump * p.best) return SolverStatus::Stalled;
  if (iteration - p.windowStart >= settings_.stallIterations) return SolverStatus::Stalled;
  return SolverStatus::Unsolved;
}

// The search direction in ds_, dz_ (and the KKT system's own part) from the factorisation just made:
// Mehrotra's affine predictor, its centring parameter sigma = (mu_aff / mu)^3 and the combined corrector
// (eq. 54); then Gondzio's centrality correctors, each one more solve, kept only if it lengthens the step.
// Only the direction taken is refined (the predictor sets sigma and the second-order term, a corrector is
// judged by its step length: neither needs the accuracy of the step itself; at 26,000 discs refining them
// too cost 160 solves instead of 103 for the same 21 iterations). Returns the step to the boundary of the cones.
double InteriorPointSolver::searchDirection(KktSystem& kkt, const Eigen::VectorXd& s, const Eigen::VectorXd& z,
                                            double mu, double refinementTarget) {
  double sigmaMu = 0.5 * mu;  // without the predictor: eq. (48) with gamma = 0.5/m
  if (settings_.predictorCorrector) {
    cones_.affineRhs(s, z, d_);
    kkt.direction(cones_, s, z, d_, ds_, dz_);
    const double alphaAff = std::min(1.0, cones_.stepLength(s, ds_, z, dz_));
    const double muAff = (s + alphaAff * ds_).dot(z + alphaAff * dz_) / cones_.degree();
    const double sigma = std::pow(std::max(muAff, 0.0) / mu, 3);
    sigmaMu = sigma * mu;
    cones_.combinedRhs(s, z, ds_, dz_, sigmaMu, d_);
  } else {
    cones_.centredRhs(s, z, sigmaMu, d_);
  }
  kkt.direction(cones_, s, z, d_, ds_, dz_);
  double alphaMax = cones_.stepLength(s, ds_, z, dz_);
  // Push the products at a longer trial step back into [0.1, 10] sigma mu.
  for (int k = 0; k < settings_.centralityCorrectors && alphaMax < 1.0; ++k) {
    const double trial = std::min(1.0, 1.5 * alphaMax + 0.1);
    keepDs_ = ds_;
    keepDz_ = dz_;
    keepD_ = d_;
    kkt.keepDirection();
    cones_.gondzioCorrection(s, z, ds_, dz_, trial, 0.1 * sigmaMu, 10.0 * sigmaMu, d_);
    kkt.direction(cones_, s, z, d_, ds_, dz_);
    const double alphaNew = cones_.stepLength(s, ds_, z, dz_);
    if (alphaNew >= 1.01 * alphaMax) {
      alphaMax = alphaNew;
    } else {
      ds_ = keepDs_;
      dz_ = keepDz_;
      d_ = keepD_;
      kkt.restoreDirection();
      break;
    }
  }
  kkt.refine(cones_, s, z, d_, refinementTarget, ds_, dz_);
  return cones_.stepLength(s, ds_, z, dz_);
}

// The status and statistics of the solve. A solve that stalls, runs out of iterations or fails numerically
// returns its best iterate (lowest residual), as Solved or AlmostSolved if it meets the tolerance or the
// acceptable tolerance (paper 4.5: a stalled iteration often holds a useful solution).
SolveInfo InteriorPointSolver::finish(KktSystem& kkt, Eigen::VectorXd& s, Eigen::VectorXd& z, SolverStatus status,
                                      const Progress& p, SolveInfo& info) const {
  const bool recoverable = status == SolverStatus::MaxIterations || status == SolverStatus::Stalled ||
                           status == SolverStatus::NumericalError;
  info.stalled = status == SolverStatus::Stalled;
  // The last iterate of a failing solve may prove infeasibility or unboundedness.
  const SolverStatus proof =
      recoverable && info.iterations > 0 ? kkt.certificate(cones_, s, z, kRunAway) : SolverStatus::Unsolved;
  if (recoverable && p.best < info.residual) {
    s = bestS_;
    z = bestZ_;
    kkt.restoreBest();
    info.residual = p.best;
    info.primalResidual = p.bestPrimal;
    info.dualResidual = p.bestDual;
    info.complementarity = p.bestComplementarity;
  }
  if (recoverable && info.residual <= settings_.tolerance) status = SolverStatus::Solved;
  else if (recoverable && info.residual <= settings_.acceptableTolerance) status = SolverStatus::AlmostSolved;
  else if (proof != SolverStatus::Unsolved) status = proof;
  info.status = status;
  info.solves = kkt.solves();
  info.substitutionSeconds = kkt.substitutionSeconds() - startSubstitution_;
  info.solveSeconds = now() - startSeconds_;
  return info;
}

}  // namespace gcd
