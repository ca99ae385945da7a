#include "solver/LcpProblem.hpp"

#include "solver/BlockAlgebra.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace gcd {

void LcpProblem::reset(int unknowns) {
  n = unknowns;
  H = Eigen::VectorXd::Zero(n);
  Hupper = SparseUpper{};
  f = Eigen::VectorXd::Zero(n);
  loadLevel = 0.0;
  rowStart.assign(1, 0);
  dofStart.assign(1, 0);
  dofs.clear();
  kinStart.assign(1, 0);
  kinValueStart.assign(1, 0);
  kin.clear();
  c.resize(0);
  compliance.resize(0);
  flowValueStart.assign(1, 0);
  phi.clear();
  psi.clear();
  coneStart.assign(1, 0);
  coneSizes.clear();
}

int LcpProblem::addBlock(const int* blockDofs, int ndofs, const double* b, const double* offsets, int k,
                         const double* phiCols, const double* psiCols, int nrows, const std::vector<int>& cones) {
  if (k < 1 || k > kMaxForces || k == 4)
    throw std::invalid_argument("LcpProblem::addBlock: a block has 1, 2, 3 or 5 force components, got " +
                                std::to_string(k));
  if ((k >= 3 || !cones.empty()) && nrows > kMaxRows3)
    throw std::invalid_argument("LcpProblem::addBlock: a block of three or more force components, or with cones, "
                                "has at most " + std::to_string(kMaxRows3) + " rows, got " + std::to_string(nrows));
  int coneRows = 0;
  for (int size : cones) {
    if (size < 2 || size > kMaxConeRows)
      throw std::invalid_argument("LcpProblem::addBlock: a second-order cone has 2 to " +
                                  std::to_string(kMaxConeRows) + " rows, got " + std::to_string(size));
    coneRows += size;
  }
  if (coneRows > nrows)
    throw std::invalid_argument("LcpProblem::addBlock: the cones have " + std::to_string(coneRows) +
                                " rows, the block " + std::to_string(nrows));
  if (k == kMaxForces) {
    // Block lower triangular: each orthant row, and each cone as a whole, has no flow on the first three
    // components or no force on the other two.
    const auto flowHead = [&](int r) { return psiCols[0 * nrows + r] != 0 || psiCols[1 * nrows + r] != 0 ||
                                              psiCols[2 * nrows + r] != 0; };
    const auto forceTail = [&](int r) { return phiCols[3 * nrows + r] != 0 || phiCols[4 * nrows + r] != 0; };
    int r = 0;
    const auto check = [&](int first, int count) {
      bool head = false, tail = false;
      for (int t = first; t < first + count; ++t) {
        head = head || flowHead(t);
        tail = tail || forceTail(t);
      }
      if (head && tail)
        throw std::invalid_argument("LcpProblem::addBlock: row " + std::to_string(first) +
                                    " couples a flow of the first three components with a force of the last two");
    };
    for (int size : cones) {
      check(r, size);
      r += size;
    }
    for (; r < nrows; ++r) check(r, 1);
  }
  if (ndofs > kMaxDofs)
    throw std::invalid_argument("LcpProblem::addBlock: a block has at most " + std::to_string(kMaxDofs) +
                                " unknowns, got " + std::to_string(ndofs));
  const int m0 = rows(), k0 = forces();
  dofs.insert(dofs.end(), blockDofs, blockDofs + ndofs);
  rowStart.push_back(m0 + nrows);
  dofStart.push_back(static_cast<int>(dofs.size()));
  kin.insert(kin.end(), b, b + static_cast<long>(k) * ndofs);
  kinStart.push_back(k0 + k);
  kinValueStart.push_back(static_cast<int>(kin.size()));
  c.conservativeResize(k0 + k);
  for (int i = 0; i < k; ++i) c[k0 + i] = offsets[i];
  phi.insert(phi.end(), phiCols, phiCols + static_cast<long>(k) * nrows);
  psi.insert(psi.end(), psiCols, psiCols + static_cast<long>(k) * nrows);
  flowValueStart.push_back(static_cast<int>(phi.size()));
  coneSizes.insert(coneSizes.end(), cones.begin(), cones.end());
  coneStart.push_back(static_cast<int>(coneSizes.size()));
  return blocks() - 1;
}

double LcpProblem::delassusDiagonal(int b, int i) const {
  const int nd = dofStart[b + 1] - dofStart[b];
  const double* B = &kin[kinValueStart[b] + i * nd];
  double w = 0.0;
  for (int j = 0; j < nd; ++j) {
    const double h = H[dofs[dofStart[b] + j]];
    if (B[j] != 0.0 && h > 0.0) w += B[j] * B[j] / h;
  }
  return w;
}

bool LcpProblem::hasCones() const {
  return !coneSizes.empty();
}

double LcpProblem::objective(const Eigen::VectorXd& y) const { return quadraticObjective(H, Hupper, f, y); }

void LcpProblem::hessianMultiply(const Eigen::VectorXd& y, Eigen::VectorXd& out) const {
  gcd::hessianMultiply(H, Hupper, y, out);
}

void LcpProblem::kinematics(const Eigen::VectorXd& y, Eigen::VectorXd& out) const {
  blockMultiply(blocks(), kinStart, dofStart, dofs, kinValueStart, kin, y, out);
}

void LcpProblem::kinematicsTransposeAdd(const Eigen::VectorXd& sigma, Eigen::VectorXd& out) const {
  blockTransposeAdd<+1>(blocks(), kinStart, dofStart, dofs, kinValueStart, kin, sigma, out);
}

void LcpProblem::kinematicsTransposeSubtract(const Eigen::VectorXd& sigma, Eigen::VectorXd& out) const {
  blockTransposeAdd<-1>(blocks(), kinStart, dofStart, dofs, kinValueStart, kin, sigma, out);
}

void LcpProblem::forceRows(const Eigen::VectorXd& sigma, Eigen::VectorXd& out) const {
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

namespace {

template <int Sign>
void flow(const LcpProblem& pb, const Eigen::VectorXd& x, Eigen::VectorXd& out) {
  for (int b = 0; b < pb.blocks(); ++b) {
    const int k = pb.kinStart[b + 1] - pb.kinStart[b], r0 = pb.rowStart[b], nr = pb.rowStart[b + 1] - r0;
    const double* p = &pb.psi[pb.flowValueStart[b]];
    for (int i = 0; i < k; ++i) {
      double sum = 0.0;
      for (int r = 0; r < nr; ++r) sum += p[i * nr + r] * x[r0 + r];
      if (Sign > 0)
        out[pb.kinStart[b] + i] += sum;
      else
        out[pb.kinStart[b] + i] -= sum;
    }
  }
}

}  // namespace

void LcpProblem::flowAdd(const Eigen::VectorXd& x, Eigen::VectorXd& out) const { flow<+1>(*this, x, out); }

void LcpProblem::flowSubtract(const Eigen::VectorXd& x, Eigen::VectorXd& out) const { flow<-1>(*this, x, out); }

}  // namespace gcd
