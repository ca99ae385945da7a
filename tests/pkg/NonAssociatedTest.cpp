// Non-associated sliding (paper 4, nu < mu): the LCP solved by the same interior-point loop with an
// unsymmetric factorisation (UMFPACK).
#include "TestScenes.hpp"

#include "InputError.hpp"
#include "assembly/StepAssembler.hpp"
#include "solver/InteriorPointSolver.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace gcd::test {
namespace {

TEST(NonAssociated, LcpPathWithGEqualFReproducesTheQp) {
  const Scene scene = randomPacking(300, 4, 1.0);
  StepSettings s;
  s.dt = 0.08;
  s.gravity = Vec2(0, -9.81);
  PotentialContactFinder finder;
  std::vector<PotentialContact> contacts;
  finder.find(scene, stepReach(scene, s), TriangulationKind::Regular, contacts);
  StepAssembly as;
  QpProblem qp;
  assembleStep(scene, s, contacts, as, qp);
  QpProblem lcp = qp;
  lcp.gvalues = lcp.values;  // G = F through the unsymmetric path
  ASSERT_FALSE(lcp.associated());
  SolverSettings tight;
  tight.tolerance = 1e-9;
  InteriorPointSolver a(tight), b(tight);
  QpSolution x, z;
  ASSERT_EQ(a.solve(qp, x).status, SolverStatus::Solved);
  const SolveInfo info = b.solve(lcp, z);
  ASSERT_EQ(info.status, SolverStatus::Solved);
  EXPECT_LT((x.y - z.y).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_LT((x.lambda - z.lambda).lpNorm<Eigen::Infinity>(), 1e-5 * std::max(1.0, x.lambda.maxCoeff()));
}

TEST(NonAssociated, QuasiStaticSlidingDilatesByNuNotMu) {
  const double mu = 0.4, nu = 0.01, du = 0.01;
  Scene scene;
  scene.discs.push_back(makeDisc(0, Vec2(0.0, 1.0), 1.0, 1.0, std::atan(mu)));
  scene.discs[0].blocked = kDofX;
  scene.discs[0].vel = Vec2(du, 0.0);
  scene.walls.push_back(makeWall(1, Vec2(0, 0), Vec2(0, 1), std::atan(mu)));
  StepSettings s;
  s.dt = 1.0;
  s.mode = StepMode::Static;
  s.model = ContactModel::RotationsLocked;
  s.gravity = Vec2(0, -9.81);
  s.dilation = nu;
  // The two rows of a contact differ by 2 nu |slip| only, so the inactive one keeps a multiplier of about
  // tolerance / (2 nu |slip|): a tight tolerance is needed to see the force on the cone.
  s.solver.tolerance = 1e-10;
  ContactDynamics dyn(s);
  for (int inc = 1; inc <= 3; ++inc) {
    const StepResult r = dyn.step(scene);
    ASSERT_TRUE(r.solved()) << toString(r.solve.status);
    const double lift = r.discs[0].pos.y() - scene.discs[0].pos.y();
    EXPECT_NEAR(lift, inc == 1 ? nu * du : 0.0, 1e-7) << "increment " << inc;  // associated: mu du
    EXPECT_NEAR(std::abs(r.contacts[0].q), mu * r.contacts[0].p, 1e-3 * r.contacts[0].p);
    ContactDynamics::apply(r, scene);
  }
}

TEST(NonAssociated, InclineAboveThresholdSlidesOnTheConeWithSmallDilation) {
  const double mu = 0.2, nu = 0.01, beta = 40.0 * kPi / 180.0, g = 9.81;
  Scene scene;
  scene.discs.push_back(makeDisc(0, Vec2(0.0, 0.25), 0.25, 3.0, std::atan(mu)));
  scene.walls.push_back(makeWall(1, Vec2(0, 0), Vec2(0, 1), std::atan(mu)));
  StepSettings s;
  s.dt = 0.02;
  s.gravity = Vec2(g * std::sin(beta), -g * std::cos(beta));
  s.dilation = nu;
  s.solver.tolerance = 1e-10;
  ContactDynamics dyn(s);
  const StepResult r = dyn.step(scene);
  ASSERT_TRUE(r.solved());
  const ContactResult& c = r.contacts[0];
  const Disc& d = scene.discs[0];
  EXPECT_EQ(c.state, ContactState::Sliding);
  EXPECT_NEAR(std::abs(c.q), mu * c.p, 1e-4 * c.p);  // see QuasiStaticSlidingDilatesByNuNotMu
  EXPECT_NEAR(c.closing, -nu * std::abs(c.slip), 1e-9);  // eq. (39)
  EXPECT_NEAR(d.mass * r.discs[0].vel.x() / s.dt, d.mass * g * std::sin(beta) - std::abs(c.q), 1e-6 * d.mass * g);
  // Almost no kick off the floor: p within nu of the weight's normal component (associated: mu).
  const double weight = d.mass * g * std::cos(beta);
  EXPECT_LT(std::abs(c.p - weight), 0.05 * weight);
}

TEST(NonAssociated, PackingSatisfiesEquilibriumConeAndTheFlowRule) {
  const Scene scene = randomPacking(300, 6, 1.0);
  StepSettings s;
  s.dt = 0.08;
  s.gravity = Vec2(0, -9.81);
  s.dilation = 0.05;
  ContactDynamics dyn(s);
  const StepResult r = dyn.step(scene);
  ASSERT_TRUE(r.solved()) << toString(r.solve.status) << " residual " << r.solve.residual;
  const KktReport k = checkKkt(scene, s, r);
  EXPECT_LT(k.equilibrium, 1e-5) << k.worst;
  EXPECT_LT(k.cone, 1e-9);
  for (const ContactResult& c : r.contacts) {
    const double nu = std::min(s.dilation, c.mu);
    EXPECT_LT(c.closing + nu * std::abs(c.slip) - c.gap, 1e-5 * r.lengthScale);
  }
}

TEST(NonAssociated, ZeroDilationIsRejectedWithAReason) {
  StepSettings s;
  s.dt = 0.1;
  s.dilation = 0.0;
  try {
    ContactDynamics dyn(s);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dilation = 0"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gcd::test
