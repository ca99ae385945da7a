// The KKT system of non-associated sliding in the force form (LcpProblem, paper 4.1-4.3): unknowns y and
// the contact forces sigma, complementarity pairs (z, kappa) in the orthant, z = -Phi' sigma the force
// slacks (the loop's s) and kappa the flow multipliers (the loop's z).
//
//     residuals    r_d = H y - f + B' sigma,  r_k = B y - c - Psi kappa (kinematic: the primal residual),
//                  r_F = Phi' sigma + z (a force)
//     Newton       H dy + B' dsig = -r_d,  B dy - Psi dkappa = -r_k,  Phi' dsig + dz = -r_F,
//                  kappa dz + z dkappa = -d.
// dz and dkappa are eliminated row by row, dkappa = (-d + kappa r_F + kappa Phi' dsig) / z, which leaves
//     [H  B'; B  -W] (dy, dsig) = (-r_d, -r_k + Psi (kappa r_F - d) / z),   W = Psi diag(kappa / z) Phi',
// a k_b x k_b block per contact (k_b = 1, 2, 3 or 5), unsymmetric when Psi != Phi. The rows of a second-order cone
// (LcpProblem::coneSizes) have D = W^{-2} (the cone's Nesterov-Todd scaling) in place of kappa / z, and enter
// the block through its eigenpairs, W_b = sum_j d_j (Psi v_j)(Phi v_j)' + the orthant rows: the same sums of
// rank-one terms with positive weights as orthant rows, so the inverse below applies unchanged. Its regularised inverse
// (W + rho I)^{-1} is formed block by block (Cauchy-Binet determinants and minors: a sliding contact's W is
// rank-one dominated and a e - b c would cancel to noise), and K = H + sum_b B_b' (W_b + rho I)^{-1} B_b, whose
// pattern is symmetric, is factorised by a sparse LU (SolverSettings::forceFormLu: gcd's supernodal LU by
// default, or dense for tests), refined against the unregularised W.
#pragma once

#include "solver/BlockProducts.hpp"
#include "solver/KktSystem.hpp"
#include "solver/LcpProblem.hpp"
#include "solver/LinearSolver.hpp"
#include "solver/ReducedMatrix.hpp"
#include "solver/SolverSettings.hpp"

#include <memory>
#include <vector>

namespace gcd {

class LcpKkt final : public KktSystem {
 public:
  explicit LcpKkt(const SolverSettings& settings);

  /// The problem of the next solve and where its unknowns y and forces sigma live.
  void bind(const LcpProblem& problem, Eigen::VectorXd& y, Eigen::VectorXd& sigma);

  int rows() const override { return pb_->rows(); }
  void buildCones(CompositeCone& cones) const override;
  void prepare(SolveInfo& info) override;
  void assemble(const CompositeCone& cones, const Eigen::VectorXd* s, const Eigen::VectorXd* z) override;
  bool factorize() override { return linear_->factor(K_.values()); }
  void initialPoint(Eigen::VectorXd& s, Eigen::VectorXd& z) override;
  double solveUnconstrained() override;
  ResidualNorms residuals(const CompositeCone& cones, const Eigen::VectorXd& s, const Eigen::VectorXd& z,
                          double mu) override;
  void direction(const CompositeCone& cones, const Eigen::VectorXd& s, const Eigen::VectorXd& z,
                 const Eigen::VectorXd& d, Eigen::VectorXd& ds, Eigen::VectorXd& dz) override;
  void refine(const CompositeCone& cones, const Eigen::VectorXd& s, const Eigen::VectorXd& z,
              const Eigen::VectorXd& d, double refinementTarget, Eigen::VectorXd& ds, Eigen::VectorXd& dz) override;
  void keepDirection() override;
  void restoreDirection() override;
  void step(double alpha) override;
  void keepBest() override;
  void restoreBest() override;
  SolverStatus certificate(const CompositeCone& cones, const Eigen::VectorXd& s, const Eigen::VectorXd& z,
                           double runAway) override;
  bool diverged(const Eigen::VectorXd& s, const Eigen::VectorXd& z, double bound) const override;
  int solves() const override { return solves_; }
  long factorNnz() const override { return linear_->factorNnz(); }
  double substitutionSeconds() const override { return linear_->substitutionSeconds(); }

 private:
  void blockInverses(const CompositeCone& cones, const Eigen::VectorXd& d);
  /// ds, dz from (dy, dsig) and d.
  void slackDirections(const CompositeCone& cones, const Eigen::VectorXd& s, const Eigen::VectorXd& z,
                       const Eigen::VectorXd& d, Eigen::VectorXd& ds, Eigen::VectorXd& dz);
  /// The second-order-cone rows of every block with them: v = scale W^{-2} (x + sign W (lambda \ d)), the
  /// cones' part of the elimination: mv = W^{-2} (r_F - W (lambda \ d)) (scale 1, sign -1) and
  /// dkappa = -W^{-2} (ds + W (lambda \ d)) (scale -1, sign 1).
  void coneRows(const CompositeCone& cones, const Eigen::VectorXd& x, const Eigen::VectorXd& d, double sign,
                double scale, Eigen::VectorXd& v) const;
  void applyInverse(const Eigen::VectorXd& v, Eigen::VectorXd& out) const;
  void solveReduced(const Eigen::VectorXd& r1, const Eigen::VectorXd& r2, Eigen::VectorXd& dy,
                    Eigen::VectorXd& dsig);

  SolverSettings settings_;
  std::unique_ptr<LinearSolver> linear_;
  ReducedMatrix K_;
  BlockProducts B_;  ///< products with pb's kinematic matrix B, on the factorisations' threads
  const LcpProblem* pb_ = nullptr;
  Eigen::VectorXd* y_ = nullptr;
  Eigen::VectorXd* sigma_ = nullptr;
  double loadRef_ = 1.0;
  double complementarityRef_ = 1.0;  ///< as ConicKkt's
  double dualScale_ = 1.0;
  int solves_ = 0;
  // The cones of the rows (LcpProblem::coneSizes): groups of rows in order, each one second-order cone or a
  // run of orthant rows; coneGroup_[b] is the group of block b's first cone (its others follow), or -1.
  std::vector<ConeKind> groupKind_;
  std::vector<int> groupStart_;
  std::vector<int> coneGroup_;

  // Workspace (n unknowns, m complementarity rows, k force components), sized by prepare().
  std::vector<int> wStart_;       ///< (blocks + 1) into wValues_, xValues_: k_b x k_b per block
  std::vector<double> wValues_;   ///< W_b = Psi_b D_b Phi_b', row-major, unregularised
  std::vector<double> xValues_;   ///< (W_b + rho I)^{-1}, row-major
  Eigen::VectorXd dForce_;  ///< (m) D = kappa / z of the factorised K
  Eigen::VectorXd rd_;      ///< (n) dual residual H y - f + B' sigma
  Eigen::VectorXd bts_;     ///< (n) B' sigma
  Eigen::VectorXd hy_;      ///< (n) H times a vector
  Eigen::VectorXd rk_;      ///< (k) kinematic residual B y - c - Psi kappa
  Eigen::VectorXd rF_;      ///< (m) force residual Phi' sigma + z
  Eigen::VectorXd mv_;      ///< (m) (kappa r_F - d) / z
  Eigen::VectorXd r1_;      ///< (n) -rd
  Eigen::VectorXd r2_;      ///< (k) second block of the reduced right-hand side
  Eigen::VectorXd e1_;      ///< (n) refinement residual, first block
  Eigen::VectorXd e2_;      ///< (k) refinement residual, second block
  Eigen::VectorXd xr_;      ///< (k) X r2
  Eigen::VectorXd by_;      ///< (k) B dy
  Eigen::VectorXd cy_;      ///< (n) refinement correction
  Eigen::VectorXd csig_;    ///< (k) refinement correction
  Eigen::VectorXd rhs_;     ///< (n) reduced right-hand side
  Eigen::VectorXd dy_;      ///< (n) direction
  Eigen::VectorXd dsig_;    ///< (k) direction
  Eigen::VectorXd keepDy_;  ///< (n) direction before a centrality corrector
  Eigen::VectorXd keepDsig_;  ///< (k)
  Eigen::VectorXd keepR2_;  ///< (k) its r2
  Eigen::VectorXd bestY_;   ///< (n) unknowns of the best iterate
  Eigen::VectorXd bestSig_; ///< (k)
};

}  // namespace gcd
