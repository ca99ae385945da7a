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
  /// Optional, same layout as `values`: the constraint (flow) rows G when they differ from the force rows
  /// F = `values` — non-associated sliding, the LCP of paper 4.1 (eqs. 45-46): equilibrium
  /// H y - f + F' lambda = 0, constraints G y <= g. Empty: G = F, the QP.
  std::vector<double> gvalues;
  bool associated() const { return gvalues.empty(); }

  int rows() const { return rowStart.back(); }
  int blocks() const { return static_cast<int>(cone.size()); }

  /// Starts an empty problem with n unknowns (H, f zero; no rows).
  void reset(int unknowns);
  /// Appends a block: `ndofs` unknowns `blockDofs`, `nrows` rows of the row-major matrix `a` and the
  /// right-hand sides `rhs`; `flow` (optional) its constraint rows when they differ (see gvalues). Returns
  /// the block index. Either every block has constraint rows or none.
  int addBlock(ConeKind kind, const int* blockDofs, int ndofs, const double* a, const double* rhs, int nrows,
               const double* flow = nullptr);

  /// y' H y / 2 - f' y
  double objective(const Eigen::VectorXd& y) const;
  /// out = G y, the constraint rows (size m; G = F in the QP)
  void multiply(const Eigen::VectorXd& y, Eigen::VectorXd& out) const;
  /// out += F' x, the force rows (size n)
  void multiplyTransposeAdd(const Eigen::VectorXd& x, Eigen::VectorXd& out) const;
};

}  // namespace gcd
