// Releasing a jammed contact of a force-form step (solver/JamRelease.hpp): which contacts count as jammed,
// the spring's bookkeeping when one is softened, and a solve that is left alone when it needs nothing.
#include "solver/JamRelease.hpp"
#include "solver/ProblemIO.hpp"

#include <gtest/gtest.h>

#include <string>

namespace gcd::test {
namespace {

const std::string kProblems = GCD_PROBLEM_DIR;

// The stored 3D Coulomb step (300 spheres, the default tangential spring, rolling resistance: two cones per
// contact), solved to the tolerance by the defaults.
struct Spheres {
  StoredProblem stored = readProblem(kProblems + "/spheres_300_coulomb_rolling.json");
  LcpSolution sol;
  SolveInfo info;
  Spheres() {
    stored.settings.threads = 1;
    InteriorPointSolver solver(stored.settings);
    info = solver.solve(stored.lcp, sol);
  }
  int springBlock(int skip = 0) const {
    const LcpProblem& pb = stored.lcp;
    for (int b = 0; b < pb.blocks(); ++b)
      if (pb.compliance.size() == pb.forces() && pb.compliance[pb.kinStart[b] + 1] > 0.0 && skip-- == 0) return b;
    return -1;
  }
};

TEST(JamRelease, ACentredSolutionHasNoJamAndOneCollapsedConeIsFound) {
  Spheres s;
  ASSERT_EQ(s.info.status, SolverStatus::Solved);
  EXPECT_TRUE(jammedBlocks(s.stored.lcp, s.sol).empty());
  // One contact's friction cone pushed to the boundary (its product a millionth of the others').
  const int b = s.springBlock(3);
  ASSERT_GE(b, 0);
  const LcpProblem& pb = s.stored.lcp;
  ASSERT_GT(pb.coneStart[b + 1], pb.coneStart[b]);
  const int r = pb.rowStart[b], size = pb.coneSizes[pb.coneStart[b]];
  s.sol.kappa.segment(r, size) *= 1e-6;
  EXPECT_EQ(jammedBlocks(pb, s.sol), std::vector<int>{b});
  // A contact without the spring is not a candidate, however collapsed.
  LcpProblem rigid = pb;
  rigid.compliance.setZero();
  EXPECT_TRUE(jammedBlocks(rigid, s.sol).empty());
}

TEST(JamRelease, ASoftenedSpringKeepsItsElasticReference) {
  Spheres s;
  LcpProblem pb = s.stored.lcp;
  const int b = s.springBlock();
  ASSERT_GE(b, 0);
  // A remembered tangential force q_prev (scaled) on both tangential components: c carries -R q_prev.
  Eigen::VectorXd offset = Eigen::VectorXd::Zero(pb.forces());
  const int k0 = pb.kinStart[b];
  const double qPrev[2] = {0.7, -0.3};
  for (int t = 0; t < 2; ++t) {
    offset[k0 + 1 + t] = pb.compliance[k0 + 1 + t] * qPrev[t];
    pb.c[k0 + 1 + t] -= offset[k0 + 1 + t];
  }
  const Eigen::VectorXd rigid = pb.c + offset, compliance = pb.compliance;
  softenSpring(pb, offset, b, 3.0);
  for (int k = 0; k < pb.forces(); ++k) {
    EXPECT_NEAR(pb.c[k] + offset[k], rigid[k], 1e-15 * (1.0 + std::abs(rigid[k])));
    const bool mine = k == k0 + 1 || k == k0 + 2;
    EXPECT_DOUBLE_EQ(pb.compliance[k], (mine ? 3.0 : 1.0) * compliance[k]);
  }
  for (int t = 0; t < 2; ++t) EXPECT_NEAR(offset[k0 + 1 + t] / pb.compliance[k0 + 1 + t], qPrev[t], 1e-14);
}

TEST(JamRelease, ASolvedStepIsLeftAsItIs) {
  Spheres s;
  LcpProblem pb = s.stored.lcp;
  Eigen::VectorXd offset = Eigen::VectorXd::Zero(pb.forces());
  InteriorPointSolver solver(s.stored.settings);
  LcpSolution sol;
  const SolveInfo info = solveReleasingJams(solver, pb, offset, sol, 2);
  EXPECT_EQ(info.status, SolverStatus::Solved);
  EXPECT_EQ(info.iterations, s.info.iterations);
  EXPECT_EQ(info.softenedContacts, 0);
  EXPECT_TRUE((pb.compliance.array() == s.stored.lcp.compliance.array()).all());
  EXPECT_TRUE((sol.sigma.array() == s.sol.sigma.array()).all());
}

// A real jam: the 15th step of the 1,500-disc column in 100 steps with Coulomb friction stalls at 1.7e-4
// (make_problems.py); the spring of its one jammed contact three times softer, it is solved. (The stored
// program carries no remembered tangential forces apart from its offsets: zero spring offsets here.)
TEST(JamRelease, AStalledColumnStepIsSolvedWithOneSpringSofter) {
  StoredProblem stored = readProblem(kProblems + "/column_1500_coulomb_jam.json");
  stored.settings.threads = 1;
  const LcpProblem original = stored.lcp;
  Eigen::VectorXd offset = Eigen::VectorXd::Zero(original.forces());

  InteriorPointSolver plain(stored.settings);
  LcpSolution sol;
  LcpProblem off = original;
  const SolveInfo stalled = solveReleasingJams(plain, off, offset, sol, 0);
  EXPECT_EQ(stalled.status, SolverStatus::Stalled);
  EXPECT_GT(stalled.residual, stored.settings.acceptableTolerance);
  EXPECT_EQ(jammedBlocks(off, sol).size(), 1u);

  InteriorPointSolver solver(stored.settings);
  LcpProblem pb = original;
  const SolveInfo info = solveReleasingJams(solver, pb, offset, sol, 2);
  EXPECT_EQ(info.status, SolverStatus::Solved);
  EXPECT_LE(info.residual, stored.settings.tolerance);
  EXPECT_EQ(info.softenedContacts, 1);
  EXPECT_GT(info.iterations, stalled.iterations);  // the stalled attempt's cost is counted
  int changed = 0;
  for (int k = 0; k < pb.forces(); ++k)
    if (pb.compliance[k] != original.compliance[k]) {
      ++changed;
      EXPECT_DOUBLE_EQ(pb.compliance[k], kJamSoftening * original.compliance[k]);
    }
  EXPECT_EQ(changed, 1);  // the one jammed contact's tangential spring (2D)
}

}  // namespace
}  // namespace gcd::test
