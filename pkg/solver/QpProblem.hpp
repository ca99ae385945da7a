// The convex program one step solves, in the displacement form of eq. (33):
//
//     minimise  1/2 y' H y - f' y   subject to  A y <= g,
//
// with H diagonal (the lumped masses and inertias M-bar, J-bar of eqs. 5, 27; zero in the static limit) and
// A made of small dense blocks, one per potential contact. Each block owns a few consecutive rows and the few
// unknowns they touch (3 or 6 in 2D). The rows of a block belong to one cone: in 2D the non-negative orthant
// (the two rows B_N +- mu B_T of eq. 33 per frictional contact, one row when mu = 0); 3D's second-order cones
// are a second kind of block, handled by the same loop.
//
// Units: the assembler (StepProblem) hands the solver a non-dimensionalised problem, so that the solver's
// tolerances are relative.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace gcd {

enum class ConeKind {
  Orthant,  ///< each row r: (g - A y)_r >= 0
};

struct QpProblem {
  int n = 0;            ///< unknowns
  Eigen::VectorXd H;    ///< (n) diagonal of the Hessian, >= 0
  Eigen::VectorXd f;    ///< (n) linear term
  Eigen::VectorXd g;    ///< (m) right-hand side

  // Block b: rows [rowStart[b], rowStart[b+1]), unknowns dofs[dofStart[b] .. dofStart[b+1]), and its dense
  // row-major local matrix at values[valueStart[b]], size rows_b x dofs_b.
  std::vector<int> rowStart{0};     ///< (blocks + 1)
  std::vector<int> dofStart{0};     ///< (blocks + 1)
  std::vector<int> dofs;            ///< (sum of dofs_b) global unknown indices, distinct within a block
  std::vector<int> valueStart{0};   ///< (blocks + 1)
  std::vector<double> values;       ///< (sum of rows_b * dofs_b)
  std::vector<ConeKind> cone;       ///< (blocks)
  // Force form (non-associated sliding, the LCP of paper 4.1, eqs. 39-46), used when `forceForm()`. Each
  // block then has k_b force components sigma_b (p, q of a contact: k_b = 2; p alone when frictionless) with
  // their kinematic rows B_b (k_b x dofs_b, row-major at kin[kinValueStart[b]]) and offsets c_b, and r_b
  // complementarity rows (rowStart as above) with force-constraint columns phi_r and flow columns psi_r
  // (k_b x r_b, row-major at phi/psi[flowValueStart[b]]):
  //     equilibrium  H y - f + B' sigma = 0
  //     kinematics   B y - c = Psi kappa          (closing minus gap, and slip, over the step)
  //     forces       Phi' sigma + z = 0           (z >= 0: phi_r' sigma <= 0, e.g. q - mu p <= 0)
  //     complementarity  z_r kappa_r = 0, z, kappa >= 0.
  // Psi = Phi is the associated QP again (in its force form); psi_r = (-nu, +-1) != phi_r = (-mu, +-1)
  // makes it an LCP, and nu = 0 needs the row p >= 0 (phi = psi = (-1, 0)) to close it. `values`, `g` and
  // the displacement-form rows are unused in this form.
  std::vector<int> kinStart{0};        ///< (blocks + 1) into sigma and c
  std::vector<int> kinValueStart{0};   ///< (blocks + 1) into kin
  std::vector<double> kin;             ///< B_b, k_b x dofs_b
  Eigen::VectorXd c;                   ///< (k) kinematic offsets
  std::vector<int> flowValueStart{0};  ///< (blocks + 1) into phi and psi
  std::vector<double> phi;             ///< k_b x r_b
  std::vector<double> psi;             ///< k_b x r_b
  bool forceForm() const { return kinStart.size() > 1; }
  /// Force components (size of sigma).
  int forces() const { return kinStart.back(); }

  int rows() const { return rowStart.back(); }
  int blocks() const { return static_cast<int>(cone.size()); }

  /// Starts an empty problem with n unknowns (H, f zero; no rows).
  void reset(int unknowns);
  /// Appends a displacement-form block: `ndofs` unknowns `blockDofs`, `nrows` rows of the row-major matrix
  /// `a` and the right-hand sides `rhs`. Returns the block index.
  int addBlock(ConeKind kind, const int* blockDofs, int ndofs, const double* a, const double* rhs, int nrows);
  /// Appends a force-form block (see above): `k` force components with kinematic rows `b` (k x ndofs) and
  /// offsets `offsets`, `nrows` complementarity rows with columns `phiCols`, `psiCols` (k x nrows). A problem
  /// holds blocks of one form only. Returns the block index.
  int addForceBlock(const int* blockDofs, int ndofs, const double* b, const double* offsets, int k,
                    const double* phiCols, const double* psiCols, int nrows);

  /// y' H y / 2 - f' y
  double objective(const Eigen::VectorXd& y) const;
  /// out = A y, the displacement-form rows (size m)
  void multiply(const Eigen::VectorXd& y, Eigen::VectorXd& out) const;
  /// out += A' x (size n)
  void multiplyTransposeAdd(const Eigen::VectorXd& x, Eigen::VectorXd& out) const;
  /// Force form: out = B y (size k)
  void kinematics(const Eigen::VectorXd& y, Eigen::VectorXd& out) const;
  /// Force form: out += B' sigma (size n)
  void kinematicsTransposeAdd(const Eigen::VectorXd& sigma, Eigen::VectorXd& out) const;
  /// Force form: out = Phi' sigma (size m)
  void forceRows(const Eigen::VectorXd& sigma, Eigen::VectorXd& out) const;
  /// Force form: out += Psi x (size k), x of size m
  void flowAdd(const Eigen::VectorXd& x, Eigen::VectorXd& out) const;
};

}  // namespace gcd
