#include "solver/LcpKkt.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gcd {
namespace {

// The force form's LU (SolverSettings::forceFormLu). Measured per factorisation on stored steps (gcd-solve
// --lu, nu = 0, the same iterates with each), supernodal / KLU / UMFPACK: the 1,500-disc column's first step at
// 25 steps 9.2 / 58 / - ms, its 5th and 8th steps (8.4 and 12 potential contacts per unknown) 57 / - / 126 and
// 71 / - / 169 ms; gcd-bench's settled deposits (--dilation 0) 1,500 discs 2.1 / 5.5 ms, 10,000 discs 28 / - /
// 105 ms, 3D 1,000 spheres 26 / - / 53 ms. The supernodal LU takes kFrontZeros of CHOLMOD's explicit zeros, as
// the 3D Cholesky does (LinearSolver.hpp).

std::unique_ptr<LinearSolver> makeForceFormLu(const SolverSettings& settings) {
  if (settings.dense) return makeDenseSolver();
  switch (settings.forceFormLu) {
    case ForceFormLu::Klu: return makeKluSolver();
    case ForceFormLu::Umfpack: return makeUmfpackSolver(true);
    case ForceFormLu::Supernodal: break;
  }
  return makeSupernodalLuSolver(settings.ordering, factorisationThreads(settings.threads), settings.reuseOrdering,
                                kFrontZeros);
}

}  // namespace

LcpKkt::LcpKkt(const SolverSettings& settings) : settings_(settings), linear_(makeForceFormLu(settings)) {}

void LcpKkt::bind(const LcpProblem& problem, Eigen::VectorXd& y, Eigen::VectorXd& sigma) {
  pb_ = &problem;
  y_ = &y;
  sigma_ = &sigma;
  groupKind_.clear();
  groupStart_.assign(1, 0);
  coneGroup_.assign(problem.blocks(), -1);
  if (!problem.hasCones()) return;
  for (int b = 0; b < problem.blocks(); ++b) {
    int r = problem.rowStart[b];
    const int r1 = problem.rowStart[b + 1];
    if (problem.coneStart[b + 1] > problem.coneStart[b]) coneGroup_[b] = static_cast<int>(groupKind_.size());
    for (int c = problem.coneStart[b]; c < problem.coneStart[b + 1]; ++c) {
      r += problem.coneSizes[c];
      groupKind_.push_back(ConeKind::SecondOrderCone);
      groupStart_.push_back(r);
    }
    if (r1 > r) {
      groupKind_.push_back(ConeKind::Orthant);
      groupStart_.push_back(r1);
    }
  }
}

void LcpKkt::buildCones(CompositeCone& cones) const {
  if (groupKind_.empty())
    cones.buildOrthant(pb_->rows());
  else
    cones.build(groupKind_, groupStart_);
}

void LcpKkt::coneRows(const CompositeCone& cones, const Eigen::VectorXd& x, const Eigen::VectorXd& d, double sign,
                      double scale, Eigen::VectorXd& v) const {
  if (groupKind_.empty()) return;  // no cones: nothing to replace
  const LcpProblem& pb = *pb_;
  double shift[LcpProblem::kMaxConeRows], t[LcpProblem::kMaxConeRows];
  for (int b = 0; b < pb.blocks(); ++b) {
    if (coneGroup_[b] < 0) continue;
    int r0 = pb.rowStart[b];
    for (int c = pb.coneStart[b], g = coneGroup_[b]; c < pb.coneStart[b + 1]; ++c, ++g) {
      const SecondOrderCone& cone = cones.secondOrderCone(g);
      const int cr = pb.coneSizes[c];
      cone.rhsShift(nullptr, &d[r0], shift);
      for (int i = 0; i < cr; ++i) t[i] = x[r0 + i] + sign * shift[i];
      cone.mulW2inv(t, &v[r0]);
      for (int i = 0; i < cr; ++i) v[r0 + i] *= scale;
      r0 += cr;
    }
  }
}

void LcpKkt::prepare(SolveInfo& info) {
  const LcpProblem& pb = *pb_;
  const int n = pb.n, m = pb.rows(), k = pb.forces();
  K_.prepareAndAnalyse(n, pb.dofStart, pb.dofs, pb.Hupper, true, *linear_, info);
  B_.bind(pb.blocks(), pb.kinStart, pb.dofStart, pb.dofs, pb.kinValueStart, pb.kin, n,
          factorisationThreads(settings_.threads));
  loadRef_ = std::max(infNorm(pb.f), kLoadFloor);
  complementarityRef_ = complementarityReference(pb.loadLevel, loadRef_);
  solves_ = 0;
  wStart_.assign(1, 0);
  for (int b = 0; b < pb.blocks(); ++b) {
    const int kb = pb.kinStart[b + 1] - pb.kinStart[b];
    wStart_.push_back(wStart_.back() + kb * kb);
  }
  wValues_.assign(wStart_.back(), 0.0);
  xValues_.assign(wStart_.back(), 0.0);
  y_->setZero(n);
  sigma_->setZero(k);
  dForce_.setOnes(m);
  for (Eigen::VectorXd* v : {&rd_, &bts_, &hy_, &r1_, &e1_, &cy_, &rhs_, &dy_, &keepDy_, &bestY_}) v->setZero(n);
  for (Eigen::VectorXd* v : {&rF_, &mv_}) v->setZero(m);
  for (Eigen::VectorXd* v : {&rk_, &r2_, &keepR2_, &e2_, &xr_, &by_, &csig_, &dsig_, &keepDsig_, &bestSig_}) v->setZero(k);
}

namespace {

// (Psi D Phi' + diag(rho))^{-1} of a 3-component block (p, q and a rolling moment), row-major into x, by
// Cauchy-Binet on the rows augmented with the three unit rows of weight rho_i: A = sum_r w_r psi_r phi_r',
// det A = sum over row triples T of w_T det[psi_T] det[phi_T], and each 2 x 2 minor likewise over row pairs,
// so that no product of two huge weights is ever subtracted from another (see the 2-component case).
void inverse3(const double* d, const double* ps, const double* ph, int nr, const double* rho, double* x) {
  constexpr int kMaxRows = LcpProblem::kMaxRows3 + 3;
  double w[kMaxRows], u[kMaxRows][3], v[kMaxRows][3];  // weight, psi_r, phi_r of the augmented rows
  int n = 0;
  for (int r = 0; r < nr; ++r) {  // nr <= LcpProblem::kMaxRows3 (addBlock)
    if (d[r] == 0.0) continue;
    w[n] = d[r];
    for (int i = 0; i < 3; ++i) {
      u[n][i] = ps[i * nr + r];
      v[n][i] = ph[i * nr + r];
    }
    ++n;
  }
  for (int i = 0; i < 3; ++i, ++n) {
    w[n] = rho[i];
    for (int j = 0; j < 3; ++j) u[n][j] = v[n][j] = i == j ? 1.0 : 0.0;
  }
  // minor[i][j]: det of A without row i and column j; the remaining rows / columns of i are (i+1)%3,
  // (i+2)%3 in cyclic order, which makes cofactor C_ij = minor (the cyclic order carries the sign).
  double minor[3][3] = {};
  double det = 0.0;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) {
      double du[3], dv[3];
      for (int i = 0; i < 3; ++i) {
        const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
        du[i] = u[a][i1] * u[b][i2] - u[a][i2] * u[b][i1];
        dv[i] = v[a][i1] * v[b][i2] - v[a][i2] * v[b][i1];
      }
      const double wab = w[a] * w[b];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) minor[i][j] += wab * du[i] * dv[j];
      for (int c = b + 1; c < n; ++c) {
        // det[u_a u_b u_c] = u_c . (u_a x u_b), the cross product's components being du in cyclic order
        const double tu = u[c][0] * du[0] + u[c][1] * du[1] + u[c][2] * du[2];
        const double tv = v[c][0] * dv[0] + v[c][1] * dv[1] + v[c][2] * dv[2];
        det += wab * w[c] * tu * tv;
      }
    }
  // A^{-1} = adj(A) / det, adj(A)_{ji} = C_ij.
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) x[j * 3 + i] = minor[i][j] / det;
}

// (Psi D Phi' + diag(rho0, rho1))^{-1} of two components (rows ps[r], ps[nr + r]), row-major into x, with
// w00 .. w11 its unregularised entries. det by Cauchy-Binet, sum_{r<t} d_r d_t det[psi_r psi_t]
// det[phi_r phi_t] + rho_1 sum_r d_r psi_r0 phi_r0 + rho_0 sum_r d_r psi_r1 phi_r1 + rho_0 rho_1: a sliding
// contact's W is rank-one dominated (d_r ~ 1e15 on one row), and a e - b c would cancel to noise. (With the
// compliance R in rho: det(W + diag(rho + R)) = det W + rho_1 W_00 + rho_0 W_11 + rho_0 rho_1.)
void inverse2(const double* d, const double* ps, const double* ph, int nr, double w00, double w01, double w10,
              double w11, double rho0, double rho1, double* x) {
  double det = rho0 * rho1;
  for (int r = 0; r < nr; ++r) {
    det += d[r] * (rho1 * ps[r] * ph[r] + rho0 * ps[nr + r] * ph[nr + r]);
    for (int t = r + 1; t < nr; ++t)
      det += d[r] * d[t] * (ps[r] * ps[nr + t] - ps[t] * ps[nr + r]) * (ph[r] * ph[nr + t] - ph[t] * ph[nr + r]);
  }
  x[0] = (w11 + rho1) / det;
  x[1] = -w01 / det;
  x[2] = -w10 / det;
  x[3] = (w00 + rho0) / det;
}

}  // namespace

// W_b = Psi_b diag(d) Phi_b' and X_b = (W_b + rho I)^{-1} of every block (k_b = 1, 2, 3 or 5).
void LcpKkt::blockInverses(const CompositeCone& cones, const Eigen::VectorXd& dAll) {
  const LcpProblem& pb = *pb_;
  const double rho = settings_.dualRegularization;
  constexpr int kMaxEff = LcpProblem::kMaxRows3;
  double dEff[kMaxEff], psEff[LcpProblem::kMaxForces * kMaxEff], phEff[LcpProblem::kMaxForces * kMaxEff];
  for (int b = 0; b < pb.blocks(); ++b) {
    const int k = pb.kinStart[b + 1] - pb.kinStart[b];
    int r0 = pb.rowStart[b], nr = pb.rowStart[b + 1] - r0;
    const double* ph = &pb.phi[pb.flowValueStart[b]];
    const double* ps = &pb.psi[pb.flowValueStart[b]];
    const double* d = dAll.data();
    if (coneGroup_[b] >= 0) {
      // Each cone's rows as its eigenpairs (d_j, v_j): columns Psi v_j, Phi v_j; the orthant rows as they are.
      int first = 0;  // the cone's first row within the block
      for (int c = pb.coneStart[b], g = coneGroup_[b]; c < pb.coneStart[b + 1]; ++c, ++g) {
        const int cr = pb.coneSizes[c];
        double values[LcpProblem::kMaxConeRows], vectors[LcpProblem::kMaxConeRows * LcpProblem::kMaxConeRows];
        cones.secondOrderCone(g).inverseSquareSpectrum(values, vectors);
        for (int j = 0; j < cr; ++j) {
          dEff[first + j] = values[j];
          for (int i = 0; i < k; ++i) {
            double vp = 0.0, vf = 0.0;
            for (int r = 0; r < cr; ++r) {
              vp += ps[i * nr + first + r] * vectors[j * cr + r];
              vf += ph[i * nr + first + r] * vectors[j * cr + r];
            }
            psEff[i * nr + first + j] = vp;
            phEff[i * nr + first + j] = vf;
          }
        }
        first += cr;
      }
      for (int j = first; j < nr; ++j) {
        dEff[j] = d[r0 + j];
        for (int i = 0; i < k; ++i) {
          psEff[i * nr + j] = ps[i * nr + j];
          phEff[i * nr + j] = ph[i * nr + j];
        }
      }
      ps = psEff;
      ph = phEff;
      d = dEff;
      r0 = 0;
    }
    double* w = &wValues_[wStart_[b]];
    double* x = &xValues_[wStart_[b]];
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k; ++j) {
        double v = 0.0;
        for (int r = 0; r < nr; ++r) v += d[r0 + r] * ps[i * nr + r] * ph[j * nr + r];
        w[i * k + j] = v;
      }
    // The inverse is of W + diag(rho + R) (R the compliance, if any); the refinement's W is W + R.
    const int k0 = pb.kinStart[b];
    const bool compliant = pb.compliance.size() > 0;
    double rhoK[LcpProblem::kMaxForces];
    for (int i = 0; i < k; ++i) rhoK[i] = rho + (compliant ? pb.compliance[k0 + i] : 0.0);
    if (k == 1) {
      x[0] = 1.0 / (w[0] + rhoK[0]);
    } else if (k == 2) {
      inverse2(&d[r0], ps, ph, nr, w[0], w[1], w[2], w[3], rhoK[0], rhoK[1], x);
    } else if (k == 3) {
      inverse3(&d[r0], ps, ph, nr, rhoK, x);
    } else {
      // k = 5, block lower triangular (LcpProblem.hpp): W + rho = [A 0; C M], inverse [A^-1 0; -M^-1 C A^-1 M^-1],
      // A^-1 and M^-1 each by Cauchy-Binet on its own components' rows.
      double ai[9], mi[4];
      inverse3(&d[r0], ps, ph, nr, rhoK, ai);
      inverse2(&d[r0], ps + 3 * nr, ph + 3 * nr, nr, w[18], w[19], w[23], w[24], rhoK[3], rhoK[4], mi);
      double cai[6];  // C A^-1, C = W[3..4][0..2]
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 3; ++j) {
          double v = 0.0;
          for (int l = 0; l < 3; ++l) v += w[(3 + i) * 5 + l] * ai[l * 3 + j];
          cai[i * 3 + j] = v;
        }
      std::fill(x, x + 25, 0.0);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) x[i * 5 + j] = ai[i * 3 + j];
      for (int i = 0; i < 2; ++i) {
        for (int j = 0; j < 3; ++j) x[(3 + i) * 5 + j] = -(mi[i * 2] * cai[j] + mi[i * 2 + 1] * cai[3 + j]);
        for (int j = 0; j < 2; ++j) x[(3 + i) * 5 + 3 + j] = mi[i * 2 + j];
      }
    }
    if (compliant)
      for (int i = 0; i < k; ++i) w[i * k + i] += pb.compliance[k0 + i];
  }
}

void LcpKkt::assemble(const CompositeCone& cones, const Eigen::VectorXd* s, const Eigen::VectorXd* z) {
  const LcpProblem& pb = *pb_;
  if (s && z)
    dForce_ = z->cwiseQuotient(*s);  // kappa / z
  else
    dForce_.setOnes();
  blockInverses(cones, dForce_);
  K_.setHessian(pb.H, pb.Hupper);
  double* values = K_.values();
  for (int b = 0; b < pb.blocks(); ++b) {
    // K_b = B_b' X_b B_b (whole block: X_b is unsymmetric when Psi != Phi).
    const int nd = pb.dofStart[b + 1] - pb.dofStart[b];
    const int k = pb.kinStart[b + 1] - pb.kinStart[b];
    const double* B = &pb.kin[pb.kinValueStart[b]];
    const double* x = &xValues_[wStart_[b]];
    double xb[LcpProblem::kMaxForces * LcpProblem::kMaxDofs];
    for (int a = 0; a < k; ++a)
      for (int j = 0; j < nd; ++j) {
        double v = 0.0;
        for (int c = 0; c < k; ++c) v += x[a * k + c] * B[c * nd + j];
        xb[a * nd + j] = v;
      }
    const int* map = K_.blockMap(b);
    for (int i = 0; i < nd; ++i)
      for (int j = 0; j < nd; ++j) {
        double v = 0.0;
        for (int a = 0; a < k; ++a) v += B[a * nd + i] * xb[a * nd + j];
        values[*map++] += v;
      }
  }
  K_.regularizeDiagonal(settings_.regularization);
}

void LcpKkt::applyInverse(const Eigen::VectorXd& v, Eigen::VectorXd& out) const {
  const LcpProblem& pb = *pb_;
  for (int b = 0; b < pb.blocks(); ++b) {
    const int k0 = pb.kinStart[b], k = pb.kinStart[b + 1] - k0;
    const double* x = &xValues_[wStart_[b]];
    for (int i = 0; i < k; ++i) {
      double sum = 0.0;
      for (int j = 0; j < k; ++j) sum += x[i * k + j] * v[k0 + j];
      out[k0 + i] = sum;
    }
  }
}

// The regularised system [H B'; B -(W + rho I)] (dy, dsig) = (r1, r2) reduced to
// K dy = r1 + B' X r2, dsig = X (B dy - r2), X = (W + rho I)^{-1} block by block.
void LcpKkt::solveReduced(const Eigen::VectorXd& r1, const Eigen::VectorXd& r2, Eigen::VectorXd& dy,
                          Eigen::VectorXd& dsig) {
  applyInverse(r2, xr_);
  rhs_ = r1;
  B_.transposeAdd(xr_, rhs_);
  linear_->solve(rhs_.data(), dy.data());
  ++solves_;
  B_.multiply(dy, by_);
  by_ -= r2;
  applyInverse(by_, dsig);
}

// The initial point: [H B'; B -Psi Phi'] (y, sigma) = (f, c), z = -Phi' sigma, kappa = -z (for Psi = Phi
// the least-squares point of the QP, in the other variables).
void LcpKkt::initialPoint(Eigen::VectorXd& s, Eigen::VectorXd& z) {
  solveReduced(pb_->f, pb_->c, *y_, *sigma_);
  pb_->forceRows(*sigma_, z);
  s = -z;
}

double LcpKkt::solveUnconstrained() {
  const LcpProblem& pb = *pb_;
  Eigen::VectorXd& y = *y_;
  solveReduced(pb.f, pb.c, y, *sigma_);
  return refineUnconstrained(*linear_, pb.H, pb.Hupper, pb.f, loadRef_, y, rhs_, dy_, hy_, solves_);
}

// Residuals on the scaled problem; complementarity relative to the force level, as in ConicKkt, the forces
// being the force slacks here.
ResidualNorms LcpKkt::residuals(const CompositeCone& cones, const Eigen::VectorXd& s, const Eigen::VectorXd& z,
                                double mu) {
  const LcpProblem& pb = *pb_;
  const Eigen::VectorXd& y = *y_;
  const Eigen::VectorXd& sig = *sigma_;
  bts_.setZero();
  B_.transposeAdd(sig, bts_);
  B_.multiply(y, rk_);
  rk_ -= pb.c;
  if (pb.compliance.size() > 0) rk_ -= pb.compliance.cwiseProduct(sig);
  pb.flowSubtract(z, rk_);
  pb.forceRows(sig, rF_);
  rF_ += s;
  pb.hessianMultiply(y, hy_);
  rd_ = hy_ - pb.f + bts_;
  dualScale_ = std::max(loadRef_, infNorm(bts_));
  ResidualNorms r;
  r.primal = infNorm(rk_);
  r.dual = std::max(infNorm(rd_), infNorm(rF_)) / dualScale_;
  r.complementarity = complementarityResidual(cones, s, z, mu, s, complementarityRef_);
  return r;
}

void LcpKkt::direction(const CompositeCone& cones, const Eigen::VectorXd& s, const Eigen::VectorXd& z,
                       const Eigen::VectorXd& d, Eigen::VectorXd& ds, Eigen::VectorXd& dz) {
  const LcpProblem& pb = *pb_;
  mv_ = (z.cwiseProduct(rF_) - d).cwiseQuotient(s);  // orthant rows; a cone's rows are replaced
  coneRows(cones, rF_, d, -1.0, 1.0, mv_);
  r1_ = -rd_;
  r2_ = -rk_;
  pb.flowAdd(mv_, r2_);
  solveReduced(r1_, r2_, dy_, dsig_);
  slackDirections(cones, s, z, d, ds, dz);
}

void LcpKkt::refine(const CompositeCone& cones, const Eigen::VectorXd& s, const Eigen::VectorXd& z,
                    const Eigen::VectorXd& d, double refinementTarget, Eigen::VectorXd& ds, Eigen::VectorXd& dz) {
  const LcpProblem& pb = *pb_;
  double previous = std::numeric_limits<double>::infinity();
  for (int it = 0; it < kRefinementSteps; ++it) {
    pb.hessianMultiply(dy_, hy_);
    e1_ = r1_ - hy_;
    B_.transposeSubtract(dsig_, e1_);
    B_.multiply(dy_, by_);
    e2_ = r2_ - by_;
    for (int b = 0; b < pb.blocks(); ++b) {  // + W dsig
      const int k0 = pb.kinStart[b], k = pb.kinStart[b + 1] - k0;
      const double* w = &wValues_[wStart_[b]];
      for (int i = 0; i < k; ++i)
        for (int j = 0; j < k; ++j) e2_[k0 + i] += w[i * k + j] * dsig_[k0 + j];
    }
    const double error = std::max(infNorm(e1_) / dualScale_, infNorm(e2_));
    if (error <= refinementTarget || error > kRefinementStagnation * previous) break;
    previous = error;
    solveReduced(e1_, e2_, cy_, csig_);
    dy_ += cy_;
    dsig_ += csig_;
  }
  slackDirections(cones, s, z, d, ds, dz);
}

void LcpKkt::slackDirections(const CompositeCone& cones, const Eigen::VectorXd& s, const Eigen::VectorXd& z,
                             const Eigen::VectorXd& d, Eigen::VectorXd& ds, Eigen::VectorXd& dz) {
  const LcpProblem& pb = *pb_;
  pb.forceRows(dsig_, ds);
  ds = -rF_ - ds;
  dz = -(d + z.cwiseProduct(ds)).cwiseQuotient(s);
  coneRows(cones, ds, d, 1.0, -1.0, dz);
}

void LcpKkt::keepDirection() {
  keepDy_ = dy_;
  keepDsig_ = dsig_;
  keepR2_ = r2_;
}

void LcpKkt::restoreDirection() {
  dy_ = keepDy_;
  dsig_ = keepDsig_;
  r2_ = keepR2_;
}

void LcpKkt::step(double alpha) {
  *y_ += alpha * dy_;
  *sigma_ += alpha * dsig_;
}

void LcpKkt::keepBest() {
  bestY_ = *y_;
  bestSig_ = *sigma_;
}

void LcpKkt::restoreBest() {
  *y_ = bestY_;
  *sigma_ = bestSig_;
}

// The force form has no Farkas certificate of its own: a run-away iterate does not say which.
SolverStatus LcpKkt::certificate(const CompositeCone&, const Eigen::VectorXd&, const Eigen::VectorXd&, double) {
  return SolverStatus::Unsolved;
}

bool LcpKkt::diverged(const Eigen::VectorXd& s, const Eigen::VectorXd&, double bound) const {
  return infNorm(*y_) > bound || infNorm(s) > bound;
}

}  // namespace gcd
