#include "solver/ConicProblem.hpp"

#include "solver/BlockAlgebra.hpp"
#include "solver/SecondOrderCone.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

namespace gcd {

void SparseUpper::multiplyAdd(const Eigen::VectorXd& x, Eigen::VectorXd& out) const {
  for (int j = 0; j + 1 < static_cast<int>(colStart.size()); ++j)
    for (int k = colStart[j]; k < colStart[j + 1]; ++k) {
      out[rows[k]] += values[k] * x[j];
      out[j] += values[k] * x[rows[k]];
    }
}

SparseUpper SparseUpper::fromTriplets(int n, const std::vector<int>& r, const std::vector<int>& c,
                                      const std::vector<double>& v) {
  std::vector<int> order(r.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return c[a] != c[b] ? c[a] < c[b] : r[a] < r[b]; });
  SparseUpper u;
  u.colStart.assign(static_cast<size_t>(n) + 1, 0);
  int lastRow = -1, lastCol = -1;
  for (int k : order) {
    if (r[k] >= c[k]) throw std::invalid_argument("SparseUpper: entries need row < column");
    if (r[k] == lastRow && c[k] == lastCol) {
      u.values.back() += v[k];
      continue;
    }
    u.rows.push_back(r[k]);
    u.values.push_back(v[k]);
    ++u.colStart[c[k] + 1];
    lastRow = r[k];
    lastCol = c[k];
  }
  for (int j = 0; j < n; ++j) u.colStart[j + 1] += u.colStart[j];
  return u;
}

void hessianMultiply(const Eigen::VectorXd& diagonal, const SparseUpper& upper, const Eigen::VectorXd& y,
                     Eigen::VectorXd& out) {
  out = diagonal.cwiseProduct(y);
  if (!upper.empty()) upper.multiplyAdd(y, out);
}

double quadraticObjective(const Eigen::VectorXd& diagonal, const SparseUpper& upper, const Eigen::VectorXd& f,
                          const Eigen::VectorXd& y) {
  double quadratic = y.dot(diagonal.cwiseProduct(y));
  if (!upper.empty()) {
    Eigen::VectorXd hy = Eigen::VectorXd::Zero(y.size());
    upper.multiplyAdd(y, hy);
    quadratic += y.dot(hy);
  }
  return 0.5 * quadratic - f.dot(y);
}

void ConicProblem::reset(int unknowns) {
  n = unknowns;
  H = Eigen::VectorXd::Zero(n);
  Hupper = SparseUpper{};
  f = Eigen::VectorXd::Zero(n);
  g.resize(0);
  loadLevel = 0.0;
  rowStart.assign(1, 0);
  dofStart.assign(1, 0);
  valueStart.assign(1, 0);
  dofs.clear();
  values.clear();
  cone.clear();
}

int ConicProblem::addBlock(ConeKind kind, const int* blockDofs, int ndofs, const double* a, const double* rhs,
                           int nrows) {
  if (kind == ConeKind::SecondOrderCone &&
      (nrows < 2 || nrows > SecondOrderCone::kMaxSize || ndofs > SecondOrderCone::kMaxDofs))
    throw std::invalid_argument("ConicProblem::addBlock: a second-order cone has 2 to " +
                                std::to_string(SecondOrderCone::kMaxSize) + " rows and at most " +
                                std::to_string(SecondOrderCone::kMaxDofs) + " unknowns, got " +
                                std::to_string(nrows) + " rows and " + std::to_string(ndofs) + " unknowns");
  const int m0 = rows();
  dofs.insert(dofs.end(), blockDofs, blockDofs + ndofs);
  values.insert(values.end(), a, a + static_cast<long>(nrows) * ndofs);
  rowStart.push_back(m0 + nrows);
  dofStart.push_back(static_cast<int>(dofs.size()));
  valueStart.push_back(static_cast<int>(values.size()));
  cone.push_back(kind);
  g.conservativeResize(m0 + nrows);
  for (int r = 0; r < nrows; ++r) g[m0 + r] = rhs[r];
  return blocks() - 1;
}

double ConicProblem::objective(const Eigen::VectorXd& y) const { return quadraticObjective(H, Hupper, f, y); }

void ConicProblem::hessianMultiply(const Eigen::VectorXd& y, Eigen::VectorXd& out) const {
  gcd::hessianMultiply(H, Hupper, y, out);
}

void ConicProblem::multiply(const Eigen::VectorXd& y, Eigen::VectorXd& out) const {
  blockMultiply(blocks(), rowStart, dofStart, dofs, valueStart, values, y, out);
}

void ConicProblem::multiplyTransposeAdd(const Eigen::VectorXd& x, Eigen::VectorXd& out) const {
  blockTransposeAdd<+1>(blocks(), rowStart, dofStart, dofs, valueStart, values, x, out);
}

void ConicProblem::multiplyTransposeSubtract(const Eigen::VectorXd& x, Eigen::VectorXd& out) const {
  blockTransposeAdd<-1>(blocks(), rowStart, dofStart, dofs, valueStart, values, x, out);
}

}  // namespace gcd
