#include "solver/QpProblem.hpp"

#include <stdexcept>

namespace gcd {

void QpProblem::reset(int unknowns) {
  n = unknowns;
  H = Eigen::VectorXd::Zero(n);
  f = Eigen::VectorXd::Zero(n);
  g.resize(0);
  rowStart.assign(1, 0);
  dofStart.assign(1, 0);
  valueStart.assign(1, 0);
  dofs.clear();
  values.clear();
  cone.clear();
  kinStart.assign(1, 0);
  kinValueStart.assign(1, 0);
  kin.clear();
  c.resize(0);
  flowValueStart.assign(1, 0);
  phi.clear();
  psi.clear();
}

int QpProblem::addBlock(ConeKind kind, const int* blockDofs, int ndofs, const double* a, const double* rhs,
                        int nrows) {
  if (forceForm()) throw std::logic_error("QpProblem::addBlock: the problem is in the force form");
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

int QpProblem::addForceBlock(const int* blockDofs, int ndofs, const double* b, const double* offsets, int k,
                             const double* phiCols, const double* psiCols, int nrows) {
  if (!values.empty()) throw std::logic_error("QpProblem::addForceBlock: the problem is in the displacement form");
  const int m0 = rows(), k0 = forces();
  dofs.insert(dofs.end(), blockDofs, blockDofs + ndofs);
  rowStart.push_back(m0 + nrows);
  dofStart.push_back(static_cast<int>(dofs.size()));
  valueStart.push_back(0);
  cone.push_back(ConeKind::Orthant);
  kin.insert(kin.end(), b, b + static_cast<long>(k) * ndofs);
  kinStart.push_back(k0 + k);
  kinValueStart.push_back(static_cast<int>(kin.size()));
  c.conservativeResize(k0 + k);
  for (int i = 0; i < k; ++i) c[k0 + i] = offsets[i];
  phi.insert(phi.end(), phiCols, phiCols + static_cast<long>(k) * nrows);
  psi.insert(psi.end(), psiCols, psiCols + static_cast<long>(k) * nrows);
  flowValueStart.push_back(static_cast<int>(phi.size()));
  return blocks() - 1;
}

double QpProblem::objective(const Eigen::VectorXd& y) const {
  return 0.5 * y.dot(H.cwiseProduct(y)) - f.dot(y);
}

namespace {

// out_r = sum_k a_rk x_{d_k} over the blocks' row-major matrices (rows per block from `start`).
void blockMultiply(const QpProblem& pb, const std::vector<int>& start, const std::vector<int>& valueStart,
                   const std::vector<double>& values, const Eigen::VectorXd& y, Eigen::VectorXd& out) {
  out.resize(start.back());
  for (int b = 0; b < pb.blocks(); ++b) {
    const int nd = pb.dofStart[b + 1] - pb.dofStart[b];
    const int* d = &pb.dofs[pb.dofStart[b]];
    const double* a = values.data() + valueStart[b];
    for (int r = start[b]; r < start[b + 1]; ++r, a += nd) {
      double sum = 0.0;
      for (int k = 0; k < nd; ++k) sum += a[k] * y[d[k]];
      out[r] = sum;
    }
  }
}

void blockTransposeAdd(const QpProblem& pb, const std::vector<int>& start, const std::vector<int>& valueStart,
                       const std::vector<double>& values, const Eigen::VectorXd& x, Eigen::VectorXd& out) {
  for (int b = 0; b < pb.blocks(); ++b) {
    const int nd = pb.dofStart[b + 1] - pb.dofStart[b];
    const int* d = &pb.dofs[pb.dofStart[b]];
    const double* a = values.data() + valueStart[b];
    for (int r = start[b]; r < start[b + 1]; ++r, a += nd) {
      const double xr = x[r];
      if (xr == 0.0) continue;
      for (int k = 0; k < nd; ++k) out[d[k]] += a[k] * xr;
    }
  }
}

}  // namespace

void QpProblem::multiply(const Eigen::VectorXd& y, Eigen::VectorXd& out) const {
  blockMultiply(*this, rowStart, valueStart, values, y, out);
}

void QpProblem::multiplyTransposeAdd(const Eigen::VectorXd& x, Eigen::VectorXd& out) const {
  blockTransposeAdd(*this, rowStart, valueStart, values, x, out);
}

void QpProblem::kinematics(const Eigen::VectorXd& y, Eigen::VectorXd& out) const {
  blockMultiply(*this, kinStart, kinValueStart, kin, y, out);
}

void QpProblem::kinematicsTransposeAdd(const Eigen::VectorXd& sigma, Eigen::VectorXd& out) const {
  blockTransposeAdd(*this, kinStart, kinValueStart, kin, sigma, out);
}

void QpProblem::forceRows(const Eigen::VectorXd& sigma, Eigen::VectorXd& out) const {
  out.resize(rows());
  for (int b = 0; b < blocks(); ++b) {
    const int k = kinStart[b + 1] - kinStart[b], r0 = rowStart[b], nr = rowStart[b + 1] - r0;
    const double* p = &phi[flowValueStart[b]];
    for (int r = 0; r < nr; ++r) {
      double sum = 0.0;
      for (int i = 0; i < k; ++i) sum += p[i * nr + r] * sigma[kinStart[b] + i];
      out[r0 + r] = sum;
    }
  }
}

void QpProblem::flowAdd(const Eigen::VectorXd& x, Eigen::VectorXd& out) const {
  for (int b = 0; b < blocks(); ++b) {
    const int k = kinStart[b + 1] - kinStart[b], r0 = rowStart[b], nr = rowStart[b + 1] - r0;
    const double* p = &psi[flowValueStart[b]];
    for (int i = 0; i < k; ++i) {
      double sum = 0.0;
      for (int r = 0; r < nr; ++r) sum += p[i * nr + r] * x[r0 + r];
      out[kinStart[b] + i] += sum;
    }
  }
}

}  // namespace gcd
