#include "solver/ConicKkt.hpp"

#include "util/TwoThreads.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gcd {
namespace {

// A diverging iterate is a certificate when, normalised, it satisfies the Farkas conditions to this
// (scaled) accuracy.
constexpr double kCertificate = 1e-6;

// The conic programs' Cholesky (SolverSettings::conicCholesky). Measured per factorisation on gcd-bench's
// settled deposits (--cholesky, one session, the same iterations), multifrontal / CHOLMOD: 1,000 discs 1.0 /
// 1.8 ms, 4,000 4.1 / 7.3 ms, 16,000 27 / 38 ms, 26,000 53 / 70 ms, 64,000 0.21 / 0.25 s, 100,000 0.46 /
// 0.54 s: dense 2D fronts favour one dsyrk per panel. In 3D the fronts are large; the multifrontal
// factorisation runs on two threads (below the top separators) where CHOLMOD stays on one, and with a quarter
// of CHOLMOD's explicit zeros in its amalgamated supernodes (kFrontZeros, LinearSolver.hpp) a whole
// associated step took, multifrontal over CHOLMOD, the same iterations: gcd-bench's settled
// deposits of 1,000 spheres 0.60, 5,000 spheres (30,000 unknowns) 0.74, 20,000 spheres (120,000) 0.87 on one
// thread and 0.73 on two, with 1.27 / 1.54 GB against 1.11 / 1.14 GB (the update matrices of large fronts,
// which CHOLMOD's left-looking updates never form); a 2,907-sphere column step at dt-bar 0.04 0.94. (With the
// columns' thresholds: 1,000 spheres 0.68 / 0.58, 2,907 1.12 / 0.86, 5,000 1.05 / 0.81, 20,000 1.31 / 1.03.)
// So the multifrontal one for every program but the largest 3D ones, not measured, whose memory it would add
// to most: CHOLMOD from kCholmodFrom unknowns on (25,000 spheres).
constexpr int kCholmodFrom = 150000;

enum class Cholesky { Multifrontal2D, Multifrontal3D, Cholmod };

Cholesky choose(const SolverSettings& settings, bool cones, int unknowns) {
  if (settings.conicCholesky == ConicCholesky::Cholmod) return Cholesky::Cholmod;
  if (settings.conicCholesky == ConicCholesky::Auto && cones && unknowns >= kCholmodFrom) return Cholesky::Cholmod;
  return cones ? Cholesky::Multifrontal3D : Cholesky::Multifrontal2D;
}

std::unique_ptr<LinearSolver> makeConicCholesky(const SolverSettings& settings, Cholesky kind) {
  if (settings.dense) return makeDenseSolver();
  if (kind == Cholesky::Cholmod) return makeCholmodSolver(settings.ordering, settings.reuseOrdering);
  return makeMultifrontalCholeskySolver(settings.ordering, factorisationThreads(settings.threads),
                                        settings.reuseOrdering, kind == Cholesky::Multifrontal3D ? kFrontZeros : 1.0);
}

bool hasSecondOrderCones(const ConicProblem& problem) {
  return std::find(problem.cone.begin(), problem.cone.end(), ConeKind::SecondOrderCone) != problem.cone.end();
}

}  // namespace

ConicKkt::ConicKkt(const SolverSettings& settings)
    : settings_(settings),
      factorisation_(static_cast<int>(choose(settings, false, 0))),
      linear_(makeConicCholesky(settings, static_cast<Cholesky>(factorisation_))) {}

void ConicKkt::bind(const ConicProblem& problem, Eigen::VectorXd& y) {
  const Cholesky kind = choose(settings_, hasSecondOrderCones(problem), problem.n);
  if (!settings_.dense && static_cast<int>(kind) != factorisation_) {
    linear_ = makeConicCholesky(settings_, kind);
    factorisation_ = static_cast<int>(kind);
    K_ = ReducedMatrix();  // the new solver has no symbolic analysis yet
  }
  pb_ = &problem;
  y_ = &y;
}

void ConicKkt::buildCones(CompositeCone& cones) const { cones.build(pb_->cone, pb_->rowStart); }

void ConicKkt::prepare(SolveInfo& info) {
  const ConicProblem& pb = *pb_;
  const int n = pb.n, m = pb.rows();
  K_.prepareAndAnalyse(n, pb.dofStart, pb.dofs, pb.Hupper, false, *linear_, info);
  A_.bind(pb.blocks(), pb.rowStart, pb.dofStart, pb.dofs, pb.valueStart, pb.values, n,
          factorisationThreads(settings_.threads));
  loadRef_ = std::max(infNorm(pb.f), kLoadFloor);
  complementarityRef_ = complementarityReference(pb.loadLevel, loadRef_);
  solves_ = 0;
  y_->setZero(n);
  for (Eigen::VectorXd* v : {&rd_, &atz_, &hy_, &r1_, &e1_, &cy_, &rhs_, &dy_, &keepDy_, &bestY_, &leastSquaresY_})
    v->setZero(n);
  for (Eigen::VectorXd* v : {&rp_, &r2_, &keepR2_, &shift_, &w_, &e2_, &w2dz_, &cz_, &ay_, &ady_, &keepAdy_})
    v->setZero(m);
}

void ConicKkt::assemble(const CompositeCone& cones, const Eigen::VectorXd*, const Eigen::VectorXd*) {
  const ConicProblem& pb = *pb_;
  K_.setHessian(pb.H, pb.Hupper);
  // Every block's terms; `within`: only those at K positions in [lo, hi) (orthants only).
  const auto addBlocks = [&](bool within, int lo, int hi) {
    for (int b = 0; b < pb.blocks(); ++b) {
      const double* a = &pb.values[pb.valueStart[b]];
      const int rows = pb.rowStart[b + 1] - pb.rowStart[b], nd = pb.dofStart[b + 1] - pb.dofStart[b];
      if (within)
        cones.addReducedWithin(b, a, rows, nd, K_.values(), K_.blockMap(b), lo, hi);
      else
        cones.addReduced(b, a, rows, nd, K_.values(), K_.blockMap(b));
    }
  };
  if (A_.parallel() && cones.orthantOnly()) {
    // Two threads, each over every block but for the entries of its half of K's values: each entry gets the
    // same terms in the same order as with one thread (tested). Measured with two threads, alternated with
    // the serial assembly: 100,000 discs 0.28 s less per step (29 assemblies), 64,000 discs 0.07 s.
    const int nnz = static_cast<int>(K_.pattern().nnz()), half = nnz / 2;
    onTwoThreads([&] { addBlocks(true, half, nnz); }, [&] { addBlocks(true, 0, half); });
  } else {
    addBlocks(false, 0, 0);
  }
  // Relative to each diagonal entry: near the solution K's diagonal spans up to eighteen orders of magnitude
  // (inertia against contact terms up to 1 / rho), and a shift relative to the mean diagonal is then larger
  // than the inertia of every unknown not held by a closing contact, which refinement must then undo. Per
  // entry, the stored and bench steps take the same iterations at 1e-6 with up to 9 % fewer solves, and
  // reach 1e-8 / 1e-9 where the mean-relative shift stalled above them (4,000 and 10,000 discs at 1e-8, 1,500
  // and 10,000 discs and the biaxial increment at 1e-9). The force form keeps the mean (its Coulomb steps
  // move both ways with it).
  K_.regularizeDiagonalPerEntry(settings_.regularization);
}

// The least-squares point of CVXOPT's coneqp: with W = I the first factorisation is of H + A'A, and
// (H + A'A) y = f + A'g; then s = g - A y and z = -s (the loop moves both into the cones).
void ConicKkt::initialPoint(Eigen::VectorXd& s, Eigen::VectorXd& z) {
  const ConicProblem& pb = *pb_;
  rhs_ = pb.f;
  A_.transposeAdd(pb.g, rhs_);
  linear_->solve(rhs_.data(), y_->data());
  ++solves_;
  A_.multiply(*y_, ay_);
  s = pb.g - ay_;
  z = -s;
}

// At rest: y = 0 and s = g, with the least-squares multipliers z = A y_ls - g. A contact touching at the
// start keeps s = 0 there, where it is likely to end, instead of the least-squares compromise that opens
// or closes every row at once.
bool ConicKkt::restingPoint(Eigen::VectorXd& s, Eigen::VectorXd& z) {
  const ConicProblem& pb = *pb_;
  leastSquaresY_ = *y_;
  A_.multiply(leastSquaresY_, ay_);
  z = ay_ - pb.g;
  s = pb.g;
  y_->setZero();
  return true;
}

bool ConicKkt::warmPoint(const Eigen::VectorXd& y, const Eigen::VectorXd& z0, Eigen::VectorXd& s, Eigen::VectorXd& z) {
  const ConicProblem& pb = *pb_;
  if (y.size() != y_->size() || z0.size() > pb.rows()) return false;
  *y_ = y;
  A_.multiply(*y_, ay_);
  s = pb.g - ay_;
  // The appended rows: a violated one's multiplier its violation (as the cold start's z = -s), the others none
  // (z = -s there, the common shift into the cones would move every row by their largest gap).
  z = (-s).cwiseMax(0.0);
  z.head(z0.size()) = z0;
  return true;
}

// y = H^{-1} f (K = H with its static regularisation), refined against the unregularised H.
double ConicKkt::solveUnconstrained() {
  const ConicProblem& pb = *pb_;
  Eigen::VectorXd& y = *y_;
  rhs_ = pb.f;
  linear_->solve(rhs_.data(), y.data());
  ++solves_;
  return refineUnconstrained(*linear_, pb.H, pb.Hupper, pb.f, loadRef_, y, rhs_, dy_, hy_, solves_);
}

// Residuals (eq. 52) of the scaled problem. Complementarity relative to the force level (mean multiplier
// plus the load reference): once contact forces dominate it is the force-weighted mean gap of the contacts,
// in mean radii, and s'z (the duality gap between the displacement problem (33) and the force problem (34)
// at a feasible point) relative to the work of all forces over one mean radius.
ResidualNorms ConicKkt::residuals(const CompositeCone& cones, const Eigen::VectorXd& s, const Eigen::VectorXd& z,
                                  double mu) {
  const ConicProblem& pb = *pb_;
  const Eigen::VectorXd& y = *y_;
  atz_.setZero();
  A_.multiply(y, ay_);
  rp_ = ay_ + s - pb.g;
  A_.transposeAdd(z, atz_);
  pb.hessianMultiply(y, hy_);
  rd_ = hy_ - pb.f + atz_;
  dualScale_ = std::max(loadRef_, infNorm(atz_));
  ResidualNorms r;
  r.primal = infNorm(rp_);
  r.dual = infNorm(rd_) / dualScale_;
  r.complementarity = complementarityResidual(cones, s, z, mu, z, complementarityRef_);
  return r;
}

// Reduced solve of the regularised augmented system
//   [H  A'; A  -(W^2 + rho I)] (dy, dz) = (r1, r2)
// by K dy = r1 + A' X r2, dz = X (A dy - r2), X = (W^2 + rho I)^{-1} (the matrix factorised).
// A dy is returned in ady (the direction's ds needs it too).
void ConicKkt::solveReduced(const CompositeCone& cones, const Eigen::VectorXd& r1, const Eigen::VectorXd& r2,
                            Eigen::VectorXd& dy, Eigen::VectorXd& dz, Eigen::VectorXd& ady) {
  cones.mulRegularizedInverse(r2, w_);
  rhs_ = r1;
  A_.transposeAdd(w_, rhs_);
  linear_->solve(rhs_.data(), dy.data());
  ++solves_;
  A_.multiply(dy, ady);
  w_ = ady - r2;
  cones.mulRegularizedInverse(w_, dz);
}

// Newton direction (eqs. 49, 55-57) for the complementarity right-hand side d: with ds eliminated,
//   H dy + A' dz = -r_d,   A dy - W^2 dz = -r_p + W (lambda \ d),   ds = -r_p - A dy.
void ConicKkt::direction(const CompositeCone& cones, const Eigen::VectorXd&, const Eigen::VectorXd& z,
                         const Eigen::VectorXd& d, Eigen::VectorXd& ds, Eigen::VectorXd& dz) {
  r1_ = -rd_;
  cones.rhsShift(z, d, shift_);
  r2_ = shift_ - rp_;
  solveReduced(cones, r1_, r2_, dy_, dz, ady_);
  ds = -rp_ - ady_;
}

// The same system refined against the unregularised W^2.
void ConicKkt::refine(const CompositeCone& cones, const Eigen::VectorXd&, const Eigen::VectorXd&,
                      const Eigen::VectorXd&, double refinementTarget, Eigen::VectorXd& ds, Eigen::VectorXd& dz) {
  const ConicProblem& pb = *pb_;
  double previous = std::numeric_limits<double>::infinity();
  for (int k = 0; k < kRefinementSteps; ++k) {
    pb.hessianMultiply(dy_, hy_);
    e1_ = r1_ - hy_;
    A_.transposeSubtract(dz, e1_);
    cones.mulW2(dz, w2dz_);
    e2_ = r2_ - ady_ + w2dz_;
    const double error = std::max(infNorm(e1_) / dualScale_, infNorm(e2_));
    if (error <= refinementTarget || error > kRefinementStagnation * previous) break;
    previous = error;
    solveReduced(cones, e1_, e2_, cy_, cz_, ay_);
    dy_ += cy_;
    dz += cz_;
    A_.multiply(dy_, ady_);
  }
  ds = -rp_ - ady_;
}

// A run-away iterate is a certificate when, normalised, it satisfies the Farkas conditions. Multipliers z
// running away along z^ = z / |z| with A'z^ = 0 and g'z^ < 0: no y has g - A y in K (infeasible: an
// over-constrained squeeze). Unknowns running away along y^ = y / |y| with H y^ = 0, f'y^ > 0 and
// -A y^ in K: the objective falls without bound (unbounded: a mechanism).
SolverStatus ConicKkt::certificate(const CompositeCone& cones, const Eigen::VectorXd&, const Eigen::VectorXd& z,
                                   double runAway) {
  const ConicProblem& pb = *pb_;
  const Eigen::VectorXd& y = *y_;
  const double ny = infNorm(y), nz = infNorm(z);
  if (nz > runAway) {
    atz_.setZero();
    A_.transposeAdd(z, atz_);
    if (infNorm(atz_) <= kCertificate * nz && pb.g.dot(z) < -kCertificate * nz) return SolverStatus::Infeasible;
  }
  if (ny > runAway) {
    pb.hessianMultiply(y, hy_);
    A_.multiply(y, ay_);
    ay_ = -ay_;
    if (infNorm(hy_) <= kCertificate * ny && pb.f.dot(y) > kCertificate * ny &&
        cones.minSpectral(ay_) >= -kCertificate * ny)
      return SolverStatus::Unbounded;
  }
  return SolverStatus::Unsolved;
}

bool ConicKkt::diverged(const Eigen::VectorXd&, const Eigen::VectorXd& z, double bound) const {
  return infNorm(*y_) > bound || infNorm(z) > bound;
}

}  // namespace gcd
