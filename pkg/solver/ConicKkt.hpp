// The KKT system of the conic QP (ConicProblem): minimise 1/2 y'Hy - f'y subject to s = g - A y in K.
//
//     residuals    r_p = A y + s - g,  r_d = H y - f + A'z
//     Newton       [H  A'; A  -W^2] (dy, dz) = (-r_d, -r_p + W (lambda \ d)),   ds = -r_p - A dy,
//
// solved through the reduced matrix K = H + sum_b A_b' (W_b^2 + rho I)^{-1} A_b (symmetric positive definite,
// one Cholesky per iteration: SolverSettings::conicCholesky, or dense for tests), each block's term written by its cone
// (Cone::addReduced) through the index map of ReducedMatrix. The factorised matrix carries the dual
// regularisation rho and the static regularisation of K's diagonal; iterative refinement on the augmented
// system, not the reduced one, removes their effect and keeps the error in dz free of the W^{-2} factors that
// reach 1e20 near the solution.
#pragma once

#include "solver/BlockProducts.hpp"
#include "solver/ConicProblem.hpp"
#include "solver/KktSystem.hpp"
#include "solver/LinearSolver.hpp"
#include "solver/ReducedMatrix.hpp"
#include "solver/SolverSettings.hpp"

#include <memory>

namespace gcd {

class ConicKkt final : public KktSystem {
 public:
  explicit ConicKkt(const SolverSettings& settings);

  /// The problem of the next solve and where its unknowns y live; both must outlive the solve.
  void bind(const ConicProblem& problem, Eigen::VectorXd& y);

  int rows() const override { return pb_->rows(); }
  void buildCones(CompositeCone& cones) const override;
  void prepare(SolveInfo& info) override;
  void assemble(const CompositeCone& cones, const Eigen::VectorXd* s, const Eigen::VectorXd* z) override;
  bool factorize() override { return linear_->factor(K_.values()); }
  void initialPoint(Eigen::VectorXd& s, Eigen::VectorXd& z) override;
  bool restingPoint(Eigen::VectorXd& s, Eigen::VectorXd& z) override;
  void useLeastSquaresPoint() override { *y_ = leastSquaresY_; }
  bool warmPoint(const Eigen::VectorXd& y, const Eigen::VectorXd& z0, Eigen::VectorXd& s, Eigen::VectorXd& z) override;
  double solveUnconstrained() override;
  ResidualNorms residuals(const CompositeCone& cones, const Eigen::VectorXd& s, const Eigen::VectorXd& z,
                          double mu) override;
  void direction(const CompositeCone& cones, const Eigen::VectorXd& s, const Eigen::VectorXd& z,
                 const Eigen::VectorXd& d, Eigen::VectorXd& ds, Eigen::VectorXd& dz) override;
  void refine(const CompositeCone& cones, const Eigen::VectorXd& s, const Eigen::VectorXd& z,
              const Eigen::VectorXd& d, double refinementTarget, Eigen::VectorXd& ds, Eigen::VectorXd& dz) override;
  void keepDirection() override {
    keepDy_ = dy_;
    keepR2_ = r2_;
    keepAdy_ = ady_;
  }
  void restoreDirection() override {
    dy_ = keepDy_;
    r2_ = keepR2_;
    ady_ = keepAdy_;
  }
  void step(double alpha) override { *y_ += alpha * dy_; }
  void keepBest() override { bestY_ = *y_; }
  void restoreBest() override { *y_ = bestY_; }
  SolverStatus certificate(const CompositeCone& cones, const Eigen::VectorXd& s, const Eigen::VectorXd& z,
                           double runAway) override;
  bool diverged(const Eigen::VectorXd& s, const Eigen::VectorXd& z, double bound) const override;
  int solves() const override { return solves_; }
  long factorNnz() const override { return linear_->factorNnz(); }
  double substitutionSeconds() const override { return linear_->substitutionSeconds(); }

 private:
  void solveReduced(const CompositeCone& cones, const Eigen::VectorXd& r1, const Eigen::VectorXd& r2,
                    Eigen::VectorXd& dy, Eigen::VectorXd& dz, Eigen::VectorXd& ady);

  SolverSettings settings_;
  int factorisation_ = 0;  ///< linear_'s Cholesky: 2D or 3D multifrontal, or CHOLMOD's (ConicKkt.cpp, choose())
  std::unique_ptr<LinearSolver> linear_;
  ReducedMatrix K_;
  BlockProducts A_;  ///< products with pb.A, on the factorisations' threads
  const ConicProblem* pb_ = nullptr;
  Eigen::VectorXd* y_ = nullptr;
  double loadRef_ = 1.0;    ///< largest generalised load (floored): the force reference of the residuals
  double complementarityRef_ = 1.0;  ///< the force level a gap is weighed against (ConicProblem::loadLevel)
  double dualScale_ = 1.0;  ///< force reference of the dual residual this iteration
  int solves_ = 0;

  // Workspace (n unknowns, m rows), sized by prepare().
  Eigen::VectorXd rd_;      ///< (n) dual residual H y - f + A'z
  Eigen::VectorXd atz_;     ///< (n) A'z
  Eigen::VectorXd hy_;      ///< (n) H times a vector
  Eigen::VectorXd rp_;      ///< (m) primal residual A y + s - g
  Eigen::VectorXd r1_;      ///< (n) -rd
  Eigen::VectorXd r2_;      ///< (m) -rp + W (lambda \ d)
  Eigen::VectorXd shift_;   ///< (m) W (lambda \ d)
  Eigen::VectorXd w_;       ///< (m) (W^2 + rho I)^{-1} r2
  Eigen::VectorXd e1_;      ///< (n) refinement residual, first block
  Eigen::VectorXd e2_;      ///< (m) refinement residual, second block
  Eigen::VectorXd w2dz_;    ///< (m) W^2 dz
  Eigen::VectorXd cy_;      ///< (n) refinement correction
  Eigen::VectorXd cz_;      ///< (m) refinement correction
  Eigen::VectorXd rhs_;     ///< (n) reduced right-hand side
  Eigen::VectorXd ay_;      ///< (m) A y, or A times a refinement's correction
  Eigen::VectorXd ady_;     ///< (m) A dy of the current direction
  Eigen::VectorXd dy_;      ///< (n) direction
  Eigen::VectorXd keepDy_;  ///< (n) direction before a centrality corrector
  Eigen::VectorXd keepR2_;  ///< (m) its r2
  Eigen::VectorXd keepAdy_; ///< (m) its A dy
  Eigen::VectorXd bestY_;   ///< (n) unknowns of the best iterate
  Eigen::VectorXd leastSquaresY_;  ///< (n) the unknowns of initialPoint(), while the resting point is tried
};

}  // namespace gcd
