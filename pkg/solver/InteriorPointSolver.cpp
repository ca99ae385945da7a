#include "solver/InteriorPointSolver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace gcd {

const char* toString(SolverStatus status) {
  switch (status) {
    case SolverStatus::Solved: return "solved";
    case SolverStatus::AlmostSolved: return "almost solved";
    case SolverStatus::MaxIterations: return "max iterations";
    case SolverStatus::Stalled: return "stalled";
    case SolverStatus::InfeasibleOrUnbounded: return "infeasible or unbounded";
    case SolverStatus::NumericalError: return "numerical error";
  }
  return "unknown";
}

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

constexpr int kRefinementSteps = 6;  // at most, per direction; usually 0-2
// Refinement stops early when a correction no longer shrinks the residual by this factor (it stagnates
// once the factorisation's accuracy is exhausted, as in a stalled LCP solve).
constexpr double kRefinementStagnation = 0.9;
constexpr double kStallStep = 1e-8;
constexpr double kLoadFloor = 1e-6;
constexpr double kDivergenceJump = 1e3;

double infNorm(const Eigen::VectorXd& v) { return v.size() ? v.lpNorm<Eigen::Infinity>() : 0.0; }

}  // namespace

InteriorPointSolver::InteriorPointSolver(const SolverSettings& settings) : settings_(settings) {
  validate(settings_);
  symmetric_ = settings_.dense ? makeDenseSolver() : makeCholmodSolver();
  linear_ = symmetric_.get();
}

void InteriorPointSolver::preparePattern(const QpProblem& pb, SolveInfo& info) {
  // The force form (non-associated sliding) makes K unsymmetric: its whole pattern, factorised by LU.
  const bool full = pb.forceForm();
  if (pb.n == keyN_ && full == !pattern_.upper && pb.dofStart == keyDofStart_ && pb.dofs == keyDofs_) {
    info.symbolicReused = true;
    return;
  }
  const auto t0 = Clock::now();
  const int n = pb.n;
  if (full && !lu_) lu_ = settings_.dense ? makeDenseSolver() : makeKluSolver();
  LinearSolver* solver = full ? lu_.get() : symmetric_.get();
  // Upper-triangle entries bucketed by column (a counting pass, then a small sort per column): about 4x
  // faster than sorting all (row, column) keys at 1,500 discs, and this runs whenever contacts change.
  std::vector<int>& count = patternCount_;
  count.assign(static_cast<size_t>(n) + 1, 0);
  for (int i = 0; i < n; ++i) ++count[i + 1];  // the diagonal
  for (int b = 0; b < pb.blocks(); ++b) {
    const int* d = &pb.dofs[pb.dofStart[b]];
    const int nd = pb.dofStart[b + 1] - pb.dofStart[b];
    for (int a = 0; a < nd; ++a)
      for (int c = a + 1; c < nd; ++c) {
        ++count[std::max(d[a], d[c]) + 1];
        if (full) ++count[std::min(d[a], d[c]) + 1];
      }
  }
  for (int j = 0; j < n; ++j) count[j + 1] += count[j];
  std::vector<int>& rows = patternRows_;
  rows.resize(static_cast<size_t>(count[n]));
  std::vector<int>& fill = patternFill_;
  fill.assign(count.begin(), count.end() - 1);
  for (int i = 0; i < n; ++i) rows[fill[i]++] = i;
  for (int b = 0; b < pb.blocks(); ++b) {
    const int* d = &pb.dofs[pb.dofStart[b]];
    const int nd = pb.dofStart[b + 1] - pb.dofStart[b];
    for (int a = 0; a < nd; ++a)
      for (int c = a + 1; c < nd; ++c) {
        rows[fill[std::max(d[a], d[c])]++] = std::min(d[a], d[c]);
        if (full) rows[fill[std::min(d[a], d[c])]++] = std::max(d[a], d[c]);
      }
  }
  pattern_.n = n;
  pattern_.upper = !full;
  pattern_.colPtr.assign(static_cast<size_t>(n) + 1, 0);
  pattern_.rowIdx.clear();
  pattern_.rowIdx.reserve(rows.size());
  for (int j = 0; j < n; ++j) {
    const auto first = rows.begin() + count[j], last = rows.begin() + count[j + 1];
    std::sort(first, last);
    pattern_.rowIdx.insert(pattern_.rowIdx.end(), first, std::unique(first, last));
    pattern_.colPtr[j + 1] = static_cast<int>(pattern_.rowIdx.size());
  }
  // Position of K(r, c): upper triangle only when symmetric.
  const auto position = [this, full](int r, int c) {
    const int row = full ? r : std::min(r, c), col = full ? c : std::max(r, c);
    const auto first = pattern_.rowIdx.begin() + pattern_.colPtr[col];
    const auto last = pattern_.rowIdx.begin() + pattern_.colPtr[col + 1];
    return static_cast<int>(std::lower_bound(first, last, row) - pattern_.rowIdx.begin());
  };
  diagPos_.resize(n);
  for (int i = 0; i < n; ++i) diagPos_[i] = position(i, i);
  blockMapStart_.assign(1, 0);
  blockMap_.clear();
  for (int b = 0; b < pb.blocks(); ++b) {
    const int* d = &pb.dofs[pb.dofStart[b]];
    const int nd = pb.dofStart[b + 1] - pb.dofStart[b];
    for (int a = 0; a < nd; ++a)
      for (int c = full ? 0 : a; c < nd; ++c) blockMap_.push_back(position(d[a], d[c]));
    blockMapStart_.push_back(static_cast<int>(blockMap_.size()));
  }
  kValues_.setZero(pattern_.nnz());
  solver->analyse(pattern_);
  linear_ = solver;
  keyN_ = n;
  keyDofStart_ = pb.dofStart;
  keyDofs_ = pb.dofs;
  info.analyseSeconds = secondsSince(t0);
}

// W_b = Psi_b diag(d) Phi_b' and X_b = (W_b + rho I)^{-1} of every force-form block (k_b <= 2 in 2D).
void InteriorPointSolver::assembleForceBlocks(const QpProblem& pb, const Eigen::VectorXd& d) {
  const double rho = settings_.dualRegularization;
  wStart_.assign(1, 0);
  for (int b = 0; b < pb.blocks(); ++b) {
    const int k = pb.kinStart[b + 1] - pb.kinStart[b];
    wStart_.push_back(wStart_.back() + k * k);
  }
  wValues_.resize(wStart_.back());
  xValues_.resize(wStart_.back());
  for (int b = 0; b < pb.blocks(); ++b) {
    const int k = pb.kinStart[b + 1] - pb.kinStart[b], r0 = pb.rowStart[b], nr = pb.rowStart[b + 1] - r0;
    const double* ph = &pb.phi[pb.flowValueStart[b]];
    const double* ps = &pb.psi[pb.flowValueStart[b]];
    double* w = &wValues_[wStart_[b]];
    double* x = &xValues_[wStart_[b]];
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k; ++j) {
        double v = 0.0;
        for (int r = 0; r < nr; ++r) v += d[r0 + r] * ps[i * nr + r] * ph[j * nr + r];
        w[i * k + j] = v;
      }
    if (k == 1) {
      x[0] = 1.0 / (w[0] + rho);
    } else if (k == 2) {
      // det(Psi D Phi' + rho I) by Cauchy-Binet, sum_{r<t} d_r d_t det[psi_r psi_t] det[phi_r phi_t]
      // + rho sum_r d_r psi_r'phi_r + rho^2: a sliding contact's W is rank-one dominated (d_r ~ 1e15 on
      // one row), and a e - b c would cancel to noise.
      double det = rho * rho;
      for (int r = 0; r < nr; ++r) {
        det += rho * d[r0 + r] * (ps[r] * ph[r] + ps[nr + r] * ph[nr + r]);
        for (int t = r + 1; t < nr; ++t)
          det += d[r0 + r] * d[r0 + t] * (ps[r] * ps[nr + t] - ps[t] * ps[nr + r]) *
                 (ph[r] * ph[nr + t] - ph[t] * ph[nr + r]);
      }
      const double a = w[0] + rho, bb = w[1], c = w[2], e = w[3] + rho;
      x[0] = e / det;
      x[1] = -bb / det;
      x[2] = -c / det;
      x[3] = a / det;
    } else {
      throw std::logic_error("InteriorPointSolver: force-form blocks have one or two force components");
    }
  }
}

void InteriorPointSolver::assembleK(const QpProblem& pb) {
  kValues_.setZero();
  for (int i = 0; i < pb.n; ++i) kValues_[diagPos_[i]] = pb.H[i];
  for (int b = 0; pb.forceForm() && b < pb.blocks(); ++b) {
    // K_b = B_b' X_b B_b (whole block: X_b is unsymmetric when Psi != Phi).
    const int nd = pb.dofStart[b + 1] - pb.dofStart[b];
    const int k = pb.kinStart[b + 1] - pb.kinStart[b];
    const double* B = &pb.kin[pb.kinValueStart[b]];
    const double* x = &xValues_[wStart_[b]];
    double xb[2 * 6];
    for (int a = 0; a < k; ++a)
      for (int j = 0; j < nd; ++j) {
        double v = 0.0;
        for (int c = 0; c < k; ++c) v += x[a * k + c] * B[c * nd + j];
        xb[a * nd + j] = v;
      }
    const int* map = &blockMap_[blockMapStart_[b]];
    for (int i = 0; i < nd; ++i)
      for (int j = 0; j < nd; ++j) {
        double v = 0.0;
        for (int a = 0; a < k; ++a) v += B[a * nd + i] * xb[a * nd + j];
        kValues_[*map++] += v;
      }
  }
  for (int b = 0; !pb.forceForm() && b < pb.blocks(); ++b) {
    const int nd = pb.dofStart[b + 1] - pb.dofStart[b];
    const int r0 = pb.rowStart[b], r1 = pb.rowStart[b + 1];
    const double* a = &pb.values[pb.valueStart[b]];
    const int* map = &blockMap_[blockMapStart_[b]];
    // Orthant rows: K_b = sum_r D~_r a_r a_r', its upper triangle (the second-order cone's W^{-2} block
    // goes here).
    for (int i = 0; i < nd; ++i)
      for (int j = i; j < nd; ++j) {
        double v = 0.0;
        for (int r = r0; r < r1; ++r) v += Dreg_[r] * a[(r - r0) * nd + i] * a[(r - r0) * nd + j];
        kValues_[*map++] += v;
      }
  }
  if (settings_.regularization > 0 && pb.n > 0) {
    double mean = 0.0;
    for (int i = 0; i < pb.n; ++i) mean += kValues_[diagPos_[i]];
    mean /= pb.n;
    const double delta = settings_.regularization * std::max(mean, 1.0);
    for (int i = 0; i < pb.n; ++i) kValues_[diagPos_[i]] += delta;
  }
}

// Reduced solve of the regularised augmented system
//   [H  A'; A  -(E + rho)] (dy, dl) = (r1, r2),   E = S Lambda^{-1},
// by K~ dy = r1 + A' D~ r2, dl = D~ (A dy - r2), with D~ = 1 / (E + rho) <= 1/rho (the matrix factorised).
void InteriorPointSolver::solveReduced(const QpProblem& pb, const Eigen::VectorXd& r1, const Eigen::VectorXd& r2,
                                       Eigen::VectorXd& dy, Eigen::VectorXd& dl) {
  w_ = Dreg_.cwiseProduct(r2);
  rhs_ = r1;
  pb.multiplyTransposeAdd(w_, rhs_);
  linear_->solve(rhs_.data(), dy.data());
  ++solves_;
  pb.multiply(dy, ay_);
  dl = Dreg_.cwiseProduct(ay_ - r2);
}

// Newton direction for the complementarity right-hand side rc_ (eqs. 49, 55-57). With ds eliminated,
//   H dy + A' dl = -rd,   A dy - E dl = -rp + Lambda^{-1} rc,   ds = -rp - A dy.
// The factorised matrix carries the dual regularisation rho (and the primal delta of assembleK); iterative
// refinement against the unregularised system removes their effect. Refining the augmented system, not
// the reduced one, keeps the error in dl free of the 1/E factors that reach 1e20 near the solution.
void InteriorPointSolver::newtonDirection(const QpProblem& pb) {
  const Eigen::VectorXd& s = *s_;
  const Eigen::VectorXd& l = *l_;
  r1_ = -rd_;
  r2_ = rc_.cwiseQuotient(l) - rp_;
  solveReduced(pb, r1_, r2_, dy_, dl_);
  double previous = std::numeric_limits<double>::infinity();
  for (int k = 0; k < kRefinementSteps; ++k) {
    e1_ = r1_ - pb.H.cwiseProduct(dy_);
    pb.multiplyTransposeAdd(-dl_, e1_);
    pb.multiply(dy_, ay_);
    e2_ = r2_ - ay_ + s.cwiseQuotient(l).cwiseProduct(dl_);
    const double error = std::max(infNorm(e1_) / dualScale_, infNorm(e2_));
    if (error <= refinementTarget_ || error > kRefinementStagnation * previous) break;
    previous = error;
    solveReduced(pb, e1_, e2_, cy_, cl_);
    dy_ += cy_;
    dl_ += cl_;
  }
  pb.multiply(dy_, ay_);
  ds_ = -rp_ - ay_;
}

// Force form: the regularised system [H B'; B -(W + rho I)] (dy, dsig) = (r1, r2) reduced to
// K~ dy = r1 + B' X r2, dsig = X (B dy - r2), X = (W + rho I)^{-1} block by block.
void InteriorPointSolver::solveReducedForce(const QpProblem& pb, const Eigen::VectorXd& r1,
                                            const Eigen::VectorXd& r2, Eigen::VectorXd& dy,
                                            Eigen::VectorXd& dsig) {
  const auto applyX = [&](const Eigen::VectorXd& v, Eigen::VectorXd& out) {
    for (int b = 0; b < pb.blocks(); ++b) {
      const int k0 = pb.kinStart[b], k = pb.kinStart[b + 1] - k0;
      const double* x = &xValues_[wStart_[b]];
      for (int i = 0; i < k; ++i) {
        double sum = 0.0;
        for (int j = 0; j < k; ++j) sum += x[i * k + j] * v[k0 + j];
        out[k0 + i] = sum;
      }
    }
  };
  applyX(r2, kw_);
  rhs_ = r1;
  pb.kinematicsTransposeAdd(kw_, rhs_);
  linear_->solve(rhs_.data(), dy.data());
  ++solves_;
  pb.kinematics(dy, kby_);
  kby_ -= r2;
  applyX(kby_, dsig);
}

// Force-form Newton direction (eqs. 49, 55-57) for the complementarity right-hand side rc_:
//   H dy + B' dsig = -rd,  B dy - Psi dkappa = -rk,  Phi' dsig + dz = -rF,  kappa dz + z dkappa = -rc.
// dz and dkappa are eliminated per row: dkappa = (-rc + kappa rF + kappa Phi' dsig) / z, leaving
//   [H B'; B -W] (dy, dsig) = (-rd, -rk + Psi (kappa rF - rc) / z),   W = Psi diag(kappa / z) Phi',
// solved with the regularised factorisation and refined against the unregularised W, as in the
// displacement form. Here s_ holds z, l_ holds kappa and rp_ holds rF.
void InteriorPointSolver::newtonDirectionForce(const QpProblem& pb) {
  const Eigen::VectorXd& s = *s_;
  const Eigen::VectorXd& l = *l_;
  mv_ = (l.cwiseProduct(rp_) - rc_).cwiseQuotient(s);
  r1_ = -rd_;
  kr2_ = -rk_;
  pb.flowAdd(mv_, kr2_);
  solveReducedForce(pb, r1_, kr2_, dy_, dsig_);
  double previous = std::numeric_limits<double>::infinity();
  for (int it = 0; it < kRefinementSteps; ++it) {
    e1_ = r1_ - pb.H.cwiseProduct(dy_);
    pb.kinematicsTransposeAdd(-dsig_, e1_);
    pb.kinematics(dy_, kby_);
    ke2_ = kr2_ - kby_;
    for (int b = 0; b < pb.blocks(); ++b) {  // + W dsig
      const int k0 = pb.kinStart[b], k = pb.kinStart[b + 1] - k0;
      const double* w = &wValues_[wStart_[b]];
      for (int i = 0; i < k; ++i)
        for (int j = 0; j < k; ++j) ke2_[k0 + i] += w[i * k + j] * dsig_[k0 + j];
    }
    const double error = std::max(infNorm(e1_) / dualScale_, infNorm(ke2_));
    if (error <= refinementTarget_ || error > kRefinementStagnation * previous) break;
    previous = error;
    solveReducedForce(pb, e1_, ke2_, cy_, csig_);
    dy_ += cy_;
    dsig_ += csig_;
  }
  pb.forceRows(dsig_, ds_);
  ds_ = -rp_ - ds_;
  dl_ = -(rc_ + l.cwiseProduct(ds_)).cwiseQuotient(s);
}

double InteriorPointSolver::maxStep() const {
  double alpha = std::numeric_limits<double>::infinity();
  const Eigen::VectorXd& s = *s_;
  const Eigen::VectorXd& l = *l_;
  for (Eigen::Index r = 0; r < s.size(); ++r) {
    if (ds_[r] < 0) alpha = std::min(alpha, -s[r] / ds_[r]);
    if (dl_[r] < 0) alpha = std::min(alpha, -l[r] / dl_[r]);
  }
  return alpha;
}

SolveInfo InteriorPointSolver::solve(const QpProblem& pb, QpSolution& sol) {
  const auto t0 = Clock::now();
  SolveInfo info;
  const int n = pb.n, m = pb.rows();
  solves_ = 0;
  info.rows = m;
  info.unknowns = n;
  preparePattern(pb, info);

  sol.y.setZero(n);
  sol.s.setZero(m);
  sol.lambda.setZero(m);
  y_ = &sol.y;
  s_ = &sol.s;
  l_ = &sol.lambda;
  Eigen::VectorXd& y = sol.y;
  Eigen::VectorXd& s = sol.s;
  Eigen::VectorXd& l = sol.lambda;
  Dreg_.setOnes(m);
  rd_.setZero(n);
  rp_.setZero(m);
  rc_.setZero(m);
  w_.setZero(m);
  rhs_.setZero(n);
  ay_.setZero(m);
  dy_.setZero(n);
  ds_.setZero(m);
  dl_.setZero(m);
  r1_.setZero(n);
  atl_.setZero(n);
  e1_.setZero(n);
  cy_.setZero(n);
  r2_.setZero(m);
  e2_.setZero(m);
  cl_.setZero(m);
  bestY_.setZero(n);
  bestS_.setZero(m);
  bestL_.setZero(m);
  keepDy_.setZero(n);
  keepDs_.setZero(m);
  keepDl_.setZero(m);
  keepRc_.setZero(m);
  const bool force = pb.forceForm();
  const int k = pb.forces();
  sol.sigma.setZero(k);
  sig_ = &sol.sigma;
  Eigen::VectorXd& sig = sol.sigma;
  dForce_.setOnes(m);
  rk_.setZero(k);
  bsig_.setZero(n);
  kr2_.setZero(k);
  ke2_.setZero(k);
  kw_.setZero(k);
  kby_.setZero(k);
  dsig_.setZero(k);
  csig_.setZero(k);
  keepDsig_.setZero(k);
  bestSig_.setZero(k);
  mv_.setZero(m);

  const auto factorTimed = [&]() {
    const auto tf = Clock::now();
    const bool ok = linear_->factor(kValues_.data());
    info.factorizationSeconds += secondsSince(tf);
    ++info.factorizations;
    info.factorNnz = linear_->factorNnz();
    return ok;
  };
  // Best iterate so far (lowest residual): returned when the loop ends without convergence, as Solved or
  // AlmostSolved if it meets the tolerance or the acceptable tolerance (paper 4.5: a stalled iteration
  // often holds a useful solution).
  double best = std::numeric_limits<double>::infinity();
  double bestPrimal = 0.0, bestDual = 0.0, bestComp = 0.0;
  const auto finish = [&](SolverStatus status) {
    const bool recoverable = status == SolverStatus::MaxIterations || status == SolverStatus::Stalled ||
                             status == SolverStatus::NumericalError;
    info.stalled = status == SolverStatus::Stalled;
    if (recoverable && best < info.residual) {
      y = bestY_;
      s = bestS_;
      l = bestL_;
      sig = bestSig_;
      info.residual = best;
      info.primalResidual = bestPrimal;
      info.dualResidual = bestDual;
      info.complementarity = bestComp;
    }
    if (recoverable && info.residual <= settings_.tolerance) status = SolverStatus::Solved;
    else if (recoverable && info.residual <= settings_.acceptableTolerance) status = SolverStatus::AlmostSolved;
    info.status = status;
    info.solves = solves_;
    info.solveSeconds = secondsSince(t0);
    return info;
  };

  // Initial point (CVXOPT's coneqp): the least-squares point of (H + A'A) y = f + A'g, s = g - A y,
  // lambda = -s, then Mehrotra's shifts into the interior, which keep the two scales of s and lambda.
  // Force form: [H B'; B -Psi Phi'] (y, sigma) = (f, c), z = -Phi' sigma, kappa = -z (the same point for
  // Psi = Phi, in the other variables).
  if (force) assembleForceBlocks(pb, dForce_);
  assembleK(pb);
  if (!factorTimed()) return finish(SolverStatus::NumericalError);
  if (force) {
    solveReducedForce(pb, pb.f, pb.c, y, sig);
  } else {
    rhs_ = pb.f;
    pb.multiplyTransposeAdd(pb.g, rhs_);
    linear_->solve(rhs_.data(), y.data());
  }
  if (m == 0) {
    // No constraint: y = H^{-1} f, refined against the unregularised H.
    for (int k = 0; k < kRefinementSteps; ++k) {
      rhs_ = pb.f - pb.H.cwiseProduct(y);
      linear_->solve(rhs_.data(), dy_.data());
      y += dy_;
    }
    rd_ = pb.H.cwiseProduct(y) - pb.f;
    info.dualResidual = info.residual = infNorm(rd_) / std::max(infNorm(pb.f), kLoadFloor);
    info.residualHistory.push_back(info.residual);
    if (!std::isfinite(info.residual)) return finish(SolverStatus::NumericalError);
    return finish(info.residual <= settings_.tolerance ? SolverStatus::Solved
                                                       : SolverStatus::InfeasibleOrUnbounded);
  }
  if (force) {
    pb.forceRows(sig, l);
    s = -l;
  } else {
    pb.multiply(y, ay_);
    s = pb.g - ay_;
    l = -s;
  }
  {
    const double shiftS = std::max(-1.5 * s.minCoeff(), 0.0);
    const double shiftL = std::max(-1.5 * l.minCoeff(), 0.0);
    s.array() += shiftS;
    l.array() += shiftL;
    const double sl = s.dot(l);
    const double sumS = s.sum(), sumL = l.sum();
    s.array() += 0.5 * sl / std::max(sumL, 1e-300);
    l.array() += 0.5 * sl / std::max(sumS, 1e-300);
    const double floor = 1e-8;
    s = s.cwiseMax(floor);
    l = l.cwiseMax(floor);
  }

  int stalled = 0;        // consecutive steps shorter than kStallStep
  int windowStart = 0;    // iteration at which the best residual last halved
  double windowBest = std::numeric_limits<double>::infinity();
  // Force reference of the relative residuals: the largest generalised load (external plus inertial, in the
  // force scale); floored so that a problem with no load at all is judged absolutely.
  const double loadRef = std::max(infNorm(pb.f), kLoadFloor);
  for (int it = 0;; ++it) {
    // Residuals and termination (eq. 52), on the scaled problem. Force form: rd = H y - f + B' sigma,
    // rk = B y - c - Psi kappa (kinematic, the primal residual) and rF = Phi' sigma + z (in rp_, a force).
    atl_.setZero();
    if (force) {
      pb.kinematicsTransposeAdd(sig, atl_);
      pb.kinematics(y, rk_);
      rk_ -= pb.c;
      pb.flowAdd(-l, rk_);
      pb.forceRows(sig, rp_);
      rp_ += s;
    } else {
      pb.multiply(y, ay_);
      rp_ = ay_ + s - pb.g;
      pb.multiplyTransposeAdd(l, atl_);
    }
    rd_ = pb.H.cwiseProduct(y) - pb.f + atl_;
    const double mu = s.dot(l) / m;
    // Complementarity relative to the force level (mean multiplier plus the load reference): once contact
    // forces dominate it is the force-weighted mean gap of the contacts, in mean radii, and s' lambda (the
    // duality gap between the displacement problem (33) and the force problem (34) at a feasible point)
    // relative to the work of all forces over one mean radius.
    const double relativeGap = mu / ((force ? s : l).sum() / m + loadRef);
    dualScale_ = std::max(loadRef, infNorm(atl_));
    info.primalResidual = infNorm(force ? rk_ : rp_);
    info.dualResidual = std::max(infNorm(rd_), force ? infNorm(rp_) : 0.0) / dualScale_;
    info.complementarity = relativeGap;
    info.residual = std::max({info.primalResidual, info.dualResidual, info.complementarity});
    info.residualHistory.push_back(info.residual);
    info.iterations = it;
    if (!std::isfinite(info.residual)) return finish(SolverStatus::NumericalError);
    if (info.residual <= settings_.tolerance) return finish(SolverStatus::Solved);
    if (info.residual <= 0.5 * windowBest) {
      windowBest = info.residual;
      windowStart = it;
    }
    if (info.residual < best) {
      best = info.residual;
      bestPrimal = info.primalResidual;
      bestDual = info.dualResidual;
      bestComp = info.complementarity;
      bestY_ = y;
      bestS_ = s;
      bestL_ = l;
      bestSig_ = sig;
    }
    if (infNorm(y) > settings_.divergenceBound || infNorm(force ? s : l) > settings_.divergenceBound)
      return finish(SolverStatus::InfeasibleOrUnbounded);
    if (it == settings_.maxIterations) return finish(SolverStatus::MaxIterations);
    // A jump far above the best residual: the directions have run out of precision (D = lambda/s beyond
    // what double precision resolves; seen with the force form below ~1e-9). Stop on the best iterate.
    if (info.residual > kDivergenceJump * best) return finish(SolverStatus::Stalled);
    if (it - windowStart >= settings_.stallIterations) return finish(SolverStatus::Stalled);

    // The reduced solve must not add more than a small fraction of the dual tolerance to rd.
    refinementTarget_ = 0.1 * std::min(settings_.tolerance, info.residual);
    if (force) {
      dForce_ = l.cwiseQuotient(s);
      assembleForceBlocks(pb, dForce_);
    } else {
      Dreg_ = (s.cwiseQuotient(l).array() + settings_.dualRegularization).inverse().matrix();
    }
    assembleK(pb);
    if (!factorTimed()) return finish(SolverStatus::NumericalError);

    if (settings_.predictorCorrector) {
      rc_ = s.cwiseProduct(l);  // affine predictor: beta = 0
      force ? newtonDirectionForce(pb) : newtonDirection(pb);
      const double alphaAff = std::min(1.0, maxStep());
      const double muAff = (s + alphaAff * ds_).dot(l + alphaAff * dl_) / m;
      const double sigma = std::pow(std::max(muAff, 0.0) / mu, 3);
      lastSigma_ = sigma;
      // Corrector (eq. 54): second-order term of the affine direction (still in ds_, dl_) and centring.
      rc_ = s.cwiseProduct(l) + ds_.cwiseProduct(dl_);
      rc_.array() -= sigma * mu;
    } else {
      rc_ = s.cwiseProduct(l);
      rc_.array() -= 0.5 * mu;  // eq. (48) with gamma = 0.5/m
    }
    force ? newtonDirectionForce(pb) : newtonDirection(pb);
    double alphaMax = maxStep();
    double sigmaMu = settings_.predictorCorrector ? lastSigma_ * mu : 0.5 * mu;
    // Gondzio's centrality correctors: push the products s_r lambda_r at a longer trial step back into
    // [0.1, 10] sigma mu. Each costs one solve with the same factorisation and is kept only if it lengthens
    // the step.
    for (int k = 0; k < settings_.centralityCorrectors && alphaMax < 1.0; ++k) {
      const double trial = std::min(1.0, 1.5 * alphaMax + 0.1);
      keepDy_ = dy_;
      keepDs_ = ds_;
      keepDl_ = dl_;
      keepRc_ = rc_;
      keepDsig_ = dsig_;
      const double lo = 0.1 * sigmaMu, hi = 10.0 * sigmaMu;
      for (int r = 0; r < m; ++r) {
        const double v = (s[r] + trial * ds_[r]) * (l[r] + trial * dl_[r]);
        double t = 0.0;
        if (v < lo) t = lo - v;
        else if (v > hi) t = std::max(hi - v, -hi);
        rc_[r] -= t;
      }
      force ? newtonDirectionForce(pb) : newtonDirection(pb);
      const double alphaNew = maxStep();
      if (alphaNew >= 1.01 * alphaMax) {
        alphaMax = alphaNew;
      } else {
        dy_ = keepDy_;
        ds_ = keepDs_;
        dl_ = keepDl_;
        rc_ = keepRc_;
        dsig_ = keepDsig_;
        break;
      }
    }
    const double alpha = std::min(1.0, settings_.stepFraction * alphaMax);
    info.stepLengths.push_back(alpha);
    // No progress for three iterations: the directions are no longer accurate enough to move.
    stalled = alpha < kStallStep ? stalled + 1 : 0;
    if (stalled >= 3) return finish(SolverStatus::Stalled);
    y += alpha * dy_;
    s += alpha * ds_;
    l += alpha * dl_;
    if (force) sig += alpha * dsig_;
  }
}

}  // namespace gcd
