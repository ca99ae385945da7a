// Non-associated sliding (paper 4.1, eqs. 39-46) in the force form: the LCP of a step, solved by the same
// interior-point loop as the conic QP through its own KKT system (LcpKkt).
//
// Each block (a contact) has k_b force components sigma_b (p, q of a 2D contact: k_b = 2; p alone when
// frictionless; p, q and the rolling moment m with rolling resistance: k_b = 3) with their kinematic rows B_b (k_b x dofs_b, row-major at kin[kinValueStart[b]]) and offsets
// c_b, and r_b complementarity rows (rowStart) with force-constraint columns phi_r and flow columns psi_r
// (k_b x r_b, row-major at phi/psi[flowValueStart[b]]):
//     equilibrium      H y - f + B' sigma = 0
//     kinematics       B y - c = Psi kappa          (closing minus gap, and slip, over the step)
//     forces           Phi' sigma + z = 0           (z >= 0: phi_r' sigma <= 0, e.g. q - mu p <= 0)
//     complementarity  z_r kappa_r = 0,  z, kappa >= 0.
// Psi = Phi is the associated QP again (in its force form); psi_r = (-nu, +-1) != phi_r = (-mu, +-1) makes
// it an LCP, and nu = 0 needs the row p >= 0 (phi = psi = (-1, 0)) to close it. An optional compliance R
// (diagonal, per force component) relaxes the kinematics to B y - c - R sigma = Psi kappa.
//
// Second-order cones (3D Coulomb friction): a block may declare that its first rows form second-order cones
// (`coneSizes`, in order) instead of independent orthant rows, for each cone z_c = -Phi_c' sigma in K and kappa_c in K (self-dual),
// z_c o kappa_c = 0 in the cone's Jordan algebra. A 3D contact has phi_c = -diag(mu, 1, 1) (z_c = (mu p, q):
// |q| <= mu p) and psi_c = -diag(nu, 1, 1): on the cone kappa_c = t (mu p, -q), the slip -kappa_t runs along
// q and the gap opens by nu |slip| (De Saxce's bipotential; nu = mu is the associated SOCP again).
// A 3D contact with rolling resistance has k = 5, sigma = (p, q1, q2, m1, m2), and a second cone
// (rho p, m1, m2) with flow (0, -1, -1) on it (rolling along m, no dilation). Blocks of more than three
// components must be block lower triangular: no row couples a flow of the first three components with a force
// of the others (psi_r[0..2] phi_r[3..]' = 0 for every row, every cone's rows taken together), so that
// W_b = [A 0; C M] and its inverse is formed from the inverses of A (3 x 3) and M without any cancellation.
#pragma once

#include "solver/ConicProblem.hpp"

#include <Eigen/Core>

#include <vector>

namespace gcd {

struct LcpProblem {
  static constexpr int kMaxDofs = 64;    ///< largest number of unknowns of one block
  static constexpr int kMaxForces = 5;   ///< largest number of force components of one block (1, 2, 3 or 5)
  static constexpr int kMaxRows3 = 13;   ///< largest number of complementarity rows of a block of >= 3
                                         ///< components, or of a block with cones
  static constexpr int kMaxConeRows = 3; ///< largest second-order cone of a block

  int n = 0;             ///< unknowns
  Eigen::VectorXd H;     ///< (n) diagonal of the Hessian, >= 0
  SparseUpper Hupper;    ///< off-diagonal part of the Hessian (empty for the programs of a step)
  Eigen::VectorXd f;     ///< (n) linear term
  /// The force level of the grains' own loads, as ConicProblem::loadLevel.
  double loadLevel = 0.0;

  std::vector<int> rowStart{0};        ///< (blocks + 1) into the complementarity rows (z, kappa)
  std::vector<int> dofStart{0};        ///< (blocks + 1) into dofs
  std::vector<int> dofs;               ///< global unknown indices, distinct within a block
  std::vector<int> kinStart{0};        ///< (blocks + 1) into sigma and c
  std::vector<int> kinValueStart{0};   ///< (blocks + 1) into kin
  std::vector<double> kin;             ///< B_b, k_b x dofs_b
  Eigen::VectorXd c;                   ///< (k) kinematic offsets
  std::vector<int> flowValueStart{0};  ///< (blocks + 1) into phi and psi
  std::vector<double> phi;             ///< k_b x r_b
  std::vector<double> psi;             ///< k_b x r_b
  std::vector<int> coneStart{0};       ///< (blocks + 1) into coneSizes
  std::vector<int> coneSizes;          ///< the second-order cones at the start of each block's rows, in order
  /// (k) compliance R >= 0 of each force component, or empty (rigid): the kinematics become
  /// B y - c - R sigma = Psi kappa, a contact closing by R p under its force p (scaled units).
  Eigen::VectorXd compliance;

  int rows() const { return rowStart.back(); }
  int blocks() const { return static_cast<int>(rowStart.size()) - 1; }
  /// Force components (size of sigma).
  int forces() const { return kinStart.back(); }

  /// Starts an empty problem with n unknowns (H, f zero; no blocks).
  void reset(int unknowns);
  /// Appends a block: `k` (1, 2, 3 or 5) force components with kinematic rows `b` (k x ndofs) and offsets
  /// `offsets`, `nrows` complementarity rows with columns `phiCols`, `psiCols` (k x nrows), the first of them
  /// the second-order cones of sizes `cones` (none: all orthant). Returns its index.
  /// @throws std::invalid_argument unless k is 1, 2, 3 or 5, ndofs <= kMaxDofs, nrows <= kMaxRows3 for
  /// k >= 3 or with cones, each cone has 2 to kMaxConeRows rows within nrows, and a 5-component block is block
  /// lower triangular (header).
  int addBlock(const int* blockDofs, int ndofs, const double* b, const double* offsets, int k,
               const double* phiCols, const double* psiCols, int nrows, const std::vector<int>& cones = {});
  /// The diagonal Delassus term sum_j B_ij^2 / H_jj of force component i of block b over its unknowns with
  /// H_jj > 0 (a massless unknown adds none): the compliance reference of a contact's spring.
  double delassusDiagonal(int block, int component) const;
  /// True when some block has a second-order cone.
  bool hasCones() const;

  /// y' H y / 2 - f' y
  double objective(const Eigen::VectorXd& y) const;
  /// out = H y
  void hessianMultiply(const Eigen::VectorXd& y, Eigen::VectorXd& out) const;
  /// out = B y (size k)
  void kinematics(const Eigen::VectorXd& y, Eigen::VectorXd& out) const;
  /// out += B' sigma, out -= B' sigma (size n)
  void kinematicsTransposeAdd(const Eigen::VectorXd& sigma, Eigen::VectorXd& out) const;
  void kinematicsTransposeSubtract(const Eigen::VectorXd& sigma, Eigen::VectorXd& out) const;
  /// out = Phi' sigma (size m)
  void forceRows(const Eigen::VectorXd& sigma, Eigen::VectorXd& out) const;
  /// out += Psi x, out -= Psi x (size k), x of size m
  void flowAdd(const Eigen::VectorXd& x, Eigen::VectorXd& out) const;
  void flowSubtract(const Eigen::VectorXd& x, Eigen::VectorXd& out) const;
};

}  // namespace gcd
