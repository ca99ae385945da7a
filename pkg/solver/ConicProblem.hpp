// The convex program of one step in the displacement form (eq. 33 in 2D, the SOCP of section 3.8 in 3D), as
// a conic QP:
//
//     minimise  1/2 y' H y - f' y   subject to  g - A y in K,   K = K_1 x ... x K_p (one cone per block),
//
// with H symmetric positive semidefinite (the lumped masses and inertias M-bar, J-bar of eqs. 5, 27: a
// diagonal, zero in the static limit; a stored problem may add off-diagonal entries) and A made of small
// dense blocks, one per potential contact. Each block owns a few consecutive rows and the few unknowns they
// touch (3 or 6 in 2D, up to 12 in 3D). The rows of a block belong to one cone kind (ConeKind): the
// non-negative orthant (each row r: (g - A y)_r >= 0; in 2D the two rows B_N +- mu B_T of eq. 33 per
// frictional contact, one row when mu = 0) or one second-order cone (s_0 >= |(s_1, ..., s_{d-1})|; in 3D
// the contact's (g0 - closing, mu slip) of section 3.8). docs/formulation.md has the programs of each mode.
//
// Units: the assembler (StepAssembler) hands the solver a non-dimensionalised problem, so that the solver's
// tolerances are relative.
#pragma once

#include "solver/Cone.hpp"

#include <Eigen/Core>

#include <vector>

namespace gcd {

/// The strictly upper off-diagonal part of a symmetric matrix, in compressed columns (rows sorted).
struct SparseUpper {
  std::vector<int> colStart{0};  ///< (n + 1), or {0} when there is none
  std::vector<int> rows;         ///< (nnz) row < column
  std::vector<double> values;    ///< (nnz)
  bool empty() const { return rows.empty(); }
  /// out += (U + U') x
  void multiplyAdd(const Eigen::VectorXd& x, Eigen::VectorXd& out) const;
  /// The strictly upper part of `n` x `n` from upper-triangle triplets (row < column; duplicates summed).
  /// @throws std::invalid_argument for an entry on or below the diagonal.
  static SparseUpper fromTriplets(int n, const std::vector<int>& rows, const std::vector<int>& cols,
                                  const std::vector<double>& vals);
};

/// out = (diag(diagonal) + U + U') y
void hessianMultiply(const Eigen::VectorXd& diagonal, const SparseUpper& upper, const Eigen::VectorXd& y,
                     Eigen::VectorXd& out);
/// y' H y / 2 - f' y for H = diag(diagonal) + U + U'
double quadraticObjective(const Eigen::VectorXd& diagonal, const SparseUpper& upper, const Eigen::VectorXd& f,
                          const Eigen::VectorXd& y);

struct ConicProblem {
  int n = 0;             ///< unknowns
  Eigen::VectorXd H;     ///< (n) diagonal of the Hessian, >= 0
  SparseUpper Hupper;    ///< off-diagonal part of the Hessian (empty for the programs of a step)
  Eigen::VectorXd f;     ///< (n) linear term
  Eigen::VectorXd g;     ///< (m) right-hand side
  /// The force level of the loads that act on the grains themselves (scaled: their weights and applied forces,
  /// without the inertial terms of f), or 0 when unknown. The complementarity residual counts a contact's gap
  /// by its force relative to the contact forces plus this level (at least kLoadFloor); without it, by the
  /// largest entry of f, which in a dynamic step with a short dt is the grains' momentum and in a static
  /// increment a platen's whole force, either dwarfing a contact's (docs/formulation.md, "Residuals").
  double loadLevel = 0.0;

  // Block b: rows [rowStart[b], rowStart[b+1]), unknowns dofs[dofStart[b] .. dofStart[b+1]), and its dense
  // row-major local matrix at values[valueStart[b]], size rows_b x dofs_b.
  std::vector<int> rowStart{0};     ///< (blocks + 1)
  std::vector<int> dofStart{0};     ///< (blocks + 1)
  std::vector<int> dofs;            ///< (sum of dofs_b) global unknown indices, distinct within a block
  std::vector<int> valueStart{0};   ///< (blocks + 1)
  std::vector<double> values;       ///< (sum of rows_b * dofs_b)
  std::vector<ConeKind> cone;       ///< (blocks)

  int rows() const { return rowStart.back(); }
  int blocks() const { return static_cast<int>(cone.size()); }

  /// Starts an empty problem with n unknowns (H, f zero; no rows).
  void reset(int unknowns);
  /// Appends a block of cone `kind`: `ndofs` unknowns `blockDofs`, `nrows` rows of the row-major matrix
  /// `a` and the right-hand sides `rhs` (a second-order cone: 2 <= nrows <= SecondOrderCone::kMaxSize).
  /// Returns the block index.
  /// @throws std::invalid_argument for a second-order cone of another size.
  int addBlock(ConeKind kind, const int* blockDofs, int ndofs, const double* a, const double* rhs, int nrows);

  /// y' H y / 2 - f' y
  double objective(const Eigen::VectorXd& y) const;
  /// out = H y
  void hessianMultiply(const Eigen::VectorXd& y, Eigen::VectorXd& out) const;
  /// out = A y (size m)
  void multiply(const Eigen::VectorXd& y, Eigen::VectorXd& out) const;
  /// out += A' x (size n)
  void multiplyTransposeAdd(const Eigen::VectorXd& x, Eigen::VectorXd& out) const;
  /// out -= A' x (size n)
  void multiplyTransposeSubtract(const Eigen::VectorXd& x, Eigen::VectorXd& out) const;
};

}  // namespace gcd
