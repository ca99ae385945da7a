#include "solver/QpProblem.hpp"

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
  gvalues.clear();
  cone.clear();
}

int QpProblem::addBlock(ConeKind kind, const int* blockDofs, int ndofs, const double* a, const double* rhs,
                        int nrows, const double* flow) {
  const int m0 = rows();
  dofs.insert(dofs.end(), blockDofs, blockDofs + ndofs);
  values.insert(values.end(), a, a + static_cast<long>(nrows) * ndofs);
  if (flow != nullptr) gvalues.insert(gvalues.end(), flow, flow + static_cast<long>(nrows) * ndofs);
  rowStart.push_back(m0 + nrows);
  dofStart.push_back(static_cast<int>(dofs.size()));
  valueStart.push_back(static_cast<int>(values.size()));
  cone.push_back(kind);
  g.conservativeResize(m0 + nrows);
  for (int r = 0; r < nrows; ++r) g[m0 + r] = rhs[r];
  return blocks() - 1;
}

double QpProblem::objective(const Eigen::VectorXd& y) const {
  return 0.5 * y.dot(H.cwiseProduct(y)) - f.dot(y);
}

void QpProblem::multiply(const Eigen::VectorXd& y, Eigen::VectorXd& out) const {
  out.resize(rows());
  const std::vector<double>& rowsG = associated() ? values : gvalues;
  for (int b = 0; b < blocks(); ++b) {
    const int nd = dofStart[b + 1] - dofStart[b];
    const int* d = &dofs[dofStart[b]];
    const double* a = &rowsG[valueStart[b]];
    for (int r = rowStart[b]; r < rowStart[b + 1]; ++r, a += nd) {
      double sum = 0.0;
      for (int k = 0; k < nd; ++k) sum += a[k] * y[d[k]];
      out[r] = sum;
    }
  }
}

void QpProblem::multiplyTransposeAdd(const Eigen::VectorXd& x, Eigen::VectorXd& out) const {
  for (int b = 0; b < blocks(); ++b) {
    const int nd = dofStart[b + 1] - dofStart[b];
    const int* d = &dofs[dofStart[b]];
    const double* a = &values[valueStart[b]];
    for (int r = rowStart[b]; r < rowStart[b + 1]; ++r, a += nd) {
      const double xr = x[r];
      if (xr == 0.0) continue;
      for (int k = 0; k < nd; ++k) out[d[k]] += a[k] * xr;
    }
  }
}

}  // namespace gcd
