#include "solver/JamRelease.hpp"

#include <algorithm>
#include <utility>

namespace gcd {

std::vector<int> jammedBlocks(const LcpProblem& pb, const LcpSolution& sol) {
  std::vector<int> out;
  const int blocks = pb.blocks();
  if (pb.compliance.size() != pb.forces() || sol.z.size() != pb.rows() || sol.kappa.size() != pb.rows())
    return out;
  // The mean product over the loop's degree: one per orthant row, one per second-order cone.
  int degree = pb.rows();
  for (int b = 0; b < blocks; ++b)
    for (int c = pb.coneStart[b]; c < pb.coneStart[b + 1]; ++c) degree -= pb.coneSizes[c] - 1;
  if (degree <= 0) return out;
  const double mean = sol.z.dot(sol.kappa) / degree;
  if (!(mean > 0.0)) return out;
  for (int b = 0; b < blocks; ++b) {
    bool spring = false;
    for (int k = pb.kinStart[b]; k < pb.kinStart[b + 1]; ++k) spring = spring || pb.compliance[k] > 0.0;
    if (!spring) continue;
    int r = pb.rowStart[b];
    double smallest = mean;
    for (int c = pb.coneStart[b]; c < pb.coneStart[b + 1]; ++c) {
      const int size = pb.coneSizes[c];
      smallest = std::min(smallest, sol.z.segment(r, size).dot(sol.kappa.segment(r, size)));
      r += size;
    }
    for (; r < pb.rowStart[b + 1]; ++r) smallest = std::min(smallest, sol.z[r] * sol.kappa[r]);
    if (smallest < kJammedProduct * mean) out.push_back(b);
  }
  return out;
}

namespace {

// A solve that failed: stalled or out of iterations above the acceptable tolerance. An AlmostSolved one is
// released only at the driver's last level (almostSolvedToo); above it, it is taken in halves instead
// (StepSettings::splitAlmostSolved: on the 1,500-disc column, releasing every AlmostSolved solve took 60.5 /
// 42.2 / 31.1 iterations per step at 25 / 50 / 100 steps against 56.7 / 39.4 / 30.6).
bool failed(SolverStatus s) { return s == SolverStatus::Stalled || s == SolverStatus::MaxIterations; }

}  // namespace

void softenSpring(LcpProblem& pb, Eigen::VectorXd& springOffset, int b, double factor) {
  for (int k = pb.kinStart[b]; k < pb.kinStart[b + 1]; ++k) {
    if (!(pb.compliance[k] > 0.0)) continue;
    pb.c[k] += (1.0 - factor) * springOffset[k];
    springOffset[k] *= factor;
    pb.compliance[k] *= factor;
  }
}

SolveInfo solveReleasingJams(InteriorPointSolver& solver, LcpProblem& pb, Eigen::VectorXd& springOffset,
                             LcpSolution& sol, int rounds, bool almostSolvedToo) {
  SolveInfo info = solver.solve(pb, sol);
  if (springOffset.size() != pb.forces()) return info;
  const int cap = std::max(kJamMinimum, static_cast<int>(kJamFraction * pb.blocks()));
  const auto retry = [&](SolverStatus s) {
    return failed(s) || (almostSolvedToo && s == SolverStatus::AlmostSolved);
  };
  for (int round = 0; round < rounds && retry(info.status); ++round) {
    const std::vector<int> jammed = jammedBlocks(pb, sol);
    if (jammed.empty() || static_cast<int>(jammed.size()) > cap) break;
    const Eigen::VectorXd c = pb.c, compliance = pb.compliance, offset = springOffset;
    const LcpSolution before = sol;
    for (int b : jammed) softenSpring(pb, springOffset, b, kJamSoftening);
    SolveInfo again = solver.solve(pb, sol);
    const bool better = again.status == SolverStatus::Solved ||
                        (again.status == SolverStatus::AlmostSolved && failed(info.status)) ||
                        (again.status == info.status && again.residual < info.residual);
    if (!better) {
      info.accumulateCost(again);
      pb.c = c;
      pb.compliance = compliance;
      springOffset = offset;
      sol = before;
      break;
    }
    again.accumulateCost(info);
    again.softenedContacts += static_cast<int>(jammed.size());
    info = std::move(again);
  }
  return info;
}

}  // namespace gcd
