// The Newton directions of the two KKT systems (ConicKkt: the associated program; LcpKkt: the force form
// of the non-associated rule) at a badly scaled interior point of a packing step: a direction first solved
// without refinement and then refined (how the loop treats a Gondzio corrector) equals the direction
// refined from the start, and the unrefined one is measurably worse. Plus the solve's cost accounting.
#include "TestScenes.hpp"

#include "solver/ConicKkt.hpp"
#include "solver/InteriorPointSolver.hpp"
#include "solver/LcpKkt.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace gcd::test {
namespace {

using Vec = Eigen::VectorXd;

// An interior point whose products s_i z_i are all mu but whose ratios s_i / z_i span 1e-8 .. 1e8, as near
// the end of a solve (active rows: s -> 0; inactive: z -> 0).
void spreadPoint(int m, double mu, Vec& s, Vec& z) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  s.resize(m);
  z.resize(m);
  for (int i = 0; i < m; ++i) {
    s[i] = std::sqrt(mu) * std::pow(10.0, u(rng));
    z[i] = mu / s[i];
  }
}

struct Directions {
  Vec refinedDs, refinedDz;  // refined from the start
  Vec firstDs, firstDz;      // the first solve only
  Vec laterDs, laterDz;      // the first solve, then refined
};

Directions directions(KktSystem& kkt, double target) {
  SolveInfo info;
  kkt.prepare(info);
  CompositeCone cones;
  kkt.buildCones(cones);
  const int m = kkt.rows();
  Vec s, z, d = Vec::Zero(m);
  spreadPoint(m, 1e-6, s, z);
  EXPECT_TRUE(cones.updateScaling(s, z, SolverSettings().dualRegularization));
  kkt.assemble(cones, &s, &z);
  EXPECT_TRUE(kkt.factorize());
  kkt.residuals(cones, s, z, s.dot(z) / cones.degree());
  cones.affineRhs(s, z, d);
  Directions out;
  for (Vec* v : {&out.refinedDs, &out.refinedDz, &out.firstDs, &out.firstDz}) v->setZero(m);
  kkt.direction(cones, s, z, d, target, out.refinedDs, out.refinedDz);
  kkt.direction(cones, s, z, d, kNoRefinement, out.firstDs, out.firstDz);
  out.laterDs = out.firstDs;
  out.laterDz = out.firstDz;
  kkt.refine(cones, s, z, d, target, out.laterDs, out.laterDz);
  return out;
}

void expectRefinedLaterEqualsRefined(const Directions& r) {
  const double scale = r.refinedDs.lpNorm<Eigen::Infinity>();
  const double later = (r.laterDs - r.refinedDs).lpNorm<Eigen::Infinity>() / scale;
  const double first = (r.firstDs - r.refinedDs).lpNorm<Eigen::Infinity>() / scale;
  EXPECT_LT(later, 1e-9) << "first " << first;
  EXPECT_GT(first, 10.0 * later);  // the refinement did something
  EXPECT_LT((r.laterDz - r.refinedDz).lpNorm<Eigen::Infinity>(), 1e-9 * r.refinedDz.lpNorm<Eigen::Infinity>());
}

TEST(KktDirection, ConicRefinedLaterEqualsRefinedFromTheStart) {
  const Scene scene = randomPacking(300, 11, 0.5);
  ConicProblem conic;
  LcpProblem lcp;
  const StepAssembly as = assembleProgram(scene, packingStep(), conic, lcp);
  ASSERT_FALSE(as.forceForm);
  ConicKkt kkt{SolverSettings()};
  Vec y;
  kkt.bind(conic, y);
  expectRefinedLaterEqualsRefined(directions(kkt, 1e-12));
}

TEST(KktDirection, ForceFormRefinedLaterEqualsRefinedFromTheStart) {
  const Scene scene = randomPacking(300, 11, 0.5);
  ConicProblem conic;
  LcpProblem lcp;
  const StepAssembly as = assembleProgram(scene, packingStep(0.0), conic, lcp);
  ASSERT_TRUE(as.forceForm);
  LcpKkt kkt{SolverSettings()};
  Vec y, sigma;
  kkt.bind(lcp, y, sigma);
  expectRefinedLaterEqualsRefined(directions(kkt, 1e-12));
}

// A whole solve counts its substitutions and their time; a settled packing needs few per factorisation
// (the predictor, the corrector, up to two centrality correctors, and refinement near the end).
TEST(KktDirection, SolveCountsItsSubstitutions) {
  const Scene scene = randomPacking(300, 11, 0.0);
  ConicProblem conic;
  LcpProblem lcp;
  assembleProgram(scene, packingStep(), conic, lcp);
  InteriorPointSolver solver{SolverSettings()};
  ConicSolution sol;
  const SolveInfo info = solver.solve(conic, sol);
  ASSERT_EQ(info.status, SolverStatus::Solved);
  EXPECT_GT(info.substitutionSeconds, 0.0);
  EXPECT_LT(info.substitutionSeconds, info.solveSeconds);
  EXPECT_GE(info.solves, 2 * info.iterations);
  EXPECT_LE(info.solves, 6 * info.factorizations);
}

}  // namespace
}  // namespace gcd::test
