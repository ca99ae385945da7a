// Rolling resistance (docs/formulation.md, "Rolling resistance"): a rolling moment per contact bounded by
// min(eta_a r_a, eta_b r_b) p that opposes relative rolling and does not open the contact, as YADE's
// CohFrictMat with etaRoll and momentRotationLaw. The force form with a third component per contact.
#include "TestScenes.hpp"

#include "InputError.hpp"
#include "assembly/StepAssembler.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace gcd::test {
namespace {

constexpr double kG = 9.81;

// A disc of radius 0.5 (J = m r^2 / 2) on the floor y = 0, mu = 0.5, rolling resistance eta, gravity
// tilted by beta (down the slope along +x).
struct RollingDisc {
  static constexpr double r = 0.5, mu = 0.5;
  Scene scene;
  StepSettings settings;
  RollingDisc(double eta, double beta) {
    scene.discs.push_back(makeDisc(0, Vec2(0.0, r), r, 2.0, std::atan(mu)));
    scene.discs[0].rollingResistance = eta;
    scene.walls.push_back(makeWall(1, Vec2(0, 0), Vec2(0, 1), std::atan(mu)));
    scene.walls[0].rollingResistance = 1.0;  // the floor has a moment law too; the disc's eta is the smaller
    settings.dt = 0.01;
    settings.gravity = Vec3(kG * std::sin(beta), -kG * std::cos(beta), 0.0);
    settings.solver.tolerance = 1e-10;
  }
  // Rolling acceleration along the slope: (g sin beta - eta g cos beta) / (1 + J / (m r^2)).
  double rollingAcceleration(double eta, double beta) const {
    const Disc& d = scene.discs[0];
    return kG * (std::sin(beta) - eta * std::cos(beta)) / (1.0 + d.inertia / (d.mass * r * r));
  }
};

// On a flat floor a disc rolling at v0 decelerates by eta g / (1 + J/(m r^2)) under the moment eta r p,
// without slipping, and stops. With v0 = (N - 1/2) a dt the theta = 1 steps give v_k = v0 - k a dt for k < N,
// stop on step N with half the limiting moment, and cover a dt^2 (N - 1)^2 / 2; then it stays at rest.
TEST(RollingResistance, DiscOnAFloorStopsAfterTheDistanceTheMomentLimitGives) {
  const double eta = 0.1;
  RollingDisc rd(eta, 0.0);
  const double a = -rd.rollingAcceleration(eta, 0.0);  // deceleration, > 0
  const int N = 40;
  const double dt = rd.settings.dt, v0 = (N - 0.5) * a * dt;
  Scene& scene = rd.scene;
  scene.discs[0].vel = Vec2(v0, 0.0);
  scene.discs[0].angVel = -v0 / RollingDisc::r;  // rolling: clockwise
  ContactDynamics dyn(rd.settings);
  const double x0 = scene.discs[0].pos.x(), weight = scene.discs[0].mass * kG;
  for (int k = 1; k <= N + 20; ++k) {
    const StepResult r = dyn.step(scene);
    ASSERT_EQ(r.solve.status, SolverStatus::Solved) << "step " << k;
    const ContactResult& c = r.contacts[0];
    const double v = std::max(v0 - k * a * dt, 0.0);
    EXPECT_NEAR(r.discs[0].vel.x(), v, 1e-6 * v0) << "step " << k;
    EXPECT_NEAR(r.discs[0].angVel, -v / RollingDisc::r, 1e-6 * v0 / RollingDisc::r) << "step " << k;
    EXPECT_NEAR(r.discs[0].pos.y(), RollingDisc::r, 1e-8 * RollingDisc::r) << "no lift-off from rolling";
    EXPECT_NEAR(c.p, weight, 1e-6 * weight);
    EXPECT_NEAR(c.slip, 0.0, 1e-9);
    EXPECT_DOUBLE_EQ(c.rollingLimit, eta * RollingDisc::r);
    const double limit = eta * RollingDisc::r * c.p;
    if (k < N) {  // rolling: the moment at its limit, against the rolling
      EXPECT_NEAR(c.m, -limit, 1e-5 * limit) << "step " << k;
      EXPECT_LT(c.rolling, 0.0);
    } else if (k == N) {  // stopping: half the limit stops the last half step's rolling
      EXPECT_NEAR(c.m, -0.5 * limit, 1e-5 * limit);
    } else {  // at rest: no moment needed
      EXPECT_NEAR(c.m, 0.0, 1e-5 * limit) << "step " << k;
      EXPECT_NEAR(c.rolling, 0.0, 1e-8);
    }
    EXPECT_LT(r.flowRuleResidual, 1e-8);
    EXPECT_LT(r.coneResidual, 1e-9);
    ContactDynamics::apply(r, scene);
  }
  EXPECT_NEAR(scene.discs[0].pos.x() - x0, a * dt * dt * (N - 1) * (N - 1) / 2.0, 1e-6 * v0 * v0 / a);
  // eta = 0: the same disc rolls on at v0 (the QP, rolling free).
  RollingDisc free(0.0, 0.0);
  free.scene.discs[0].vel = Vec2(v0, 0.0);
  free.scene.discs[0].angVel = -v0 / RollingDisc::r;
  const StepResult r0 = ContactDynamics(free.settings).step(free.scene);
  ASSERT_TRUE(r0.solved());
  EXPECT_NEAR(r0.discs[0].vel.x(), v0, 1e-8 * v0);
  EXPECT_EQ(r0.contacts[0].rollingLimit, 0.0);
  EXPECT_EQ(r0.contacts[0].m, 0.0);
}

// On an incline a disc is held by the moment while tan(beta) <= eta (the friction, mg sin(beta), acts at
// the lever r against a moment up to eta r mg cos(beta)); above it rolls with a = g (sin beta - eta
// cos beta) / (1 + J/(m r^2)), without slipping and without lift-off.
struct InclineRoll {
  double betaDegrees;
  bool rolls;
};
class RollingIncline : public ::testing::TestWithParam<InclineRoll> {};

TEST_P(RollingIncline, RestsBelowTheAngleEtaHoldsAndRollsAbove) {
  const double eta = 0.2, beta = GetParam().betaDegrees * kPi / 180.0;  // eta holds up to 11.3 degrees
  RollingDisc rd(eta, beta);
  Scene& scene = rd.scene;
  const double a = GetParam().rolls ? rd.rollingAcceleration(eta, beta) : 0.0;
  const Disc d = scene.discs[0];
  ContactDynamics dyn(rd.settings);
  for (int k = 1; k <= 10; ++k) {
    const StepResult r = dyn.step(scene);
    ASSERT_EQ(r.solve.status, SolverStatus::Solved) << "step " << k;
    const ContactResult& c = r.contacts[0];
    const double t = k * rd.settings.dt;
    // to the solver's tolerance: a creep below 1e-7 mean radii per step
    const double creep = 1e-7 * RollingDisc::r / rd.settings.dt + 1e-6 * kG * t;
    EXPECT_NEAR(r.discs[0].vel.x(), a * t, creep) << "step " << k;
    EXPECT_NEAR(r.discs[0].angVel, -a * t / RollingDisc::r, creep / RollingDisc::r);
    EXPECT_NEAR(r.discs[0].pos.y(), RollingDisc::r, 1e-8 * RollingDisc::r);
    EXPECT_NEAR(c.p, d.mass * kG * std::cos(beta), 1e-6 * d.mass * kG);
    EXPECT_NEAR(c.slip, 0.0, 1e-9);
    EXPECT_LT(std::abs(c.q), RollingDisc::mu * c.p);  // sticking: no slip
    const double limit = eta * RollingDisc::r * c.p;
    if (GetParam().rolls) {
      EXPECT_NEAR(c.m, -limit, 1e-4 * limit);
    } else {  // the moment balances the friction's torque r q, inside its limit
      EXPECT_NEAR(std::abs(c.m), RollingDisc::r * d.mass * kG * std::sin(beta), 1e-4 * limit);
      EXPECT_LT(std::abs(c.m), limit);
      EXPECT_NEAR(c.rolling, 0.0, 1e-7);
    }
    ContactDynamics::apply(r, scene);
  }
}

INSTANTIATE_TEST_SUITE_P(Slope, RollingIncline,
                         ::testing::Values(InclineRoll{5.0, false}, InclineRoll{10.0, false},
                                           InclineRoll{12.0, true}, InclineRoll{20.0, true}));

// The static limit: a disc on an incline is held by its rolling moment below tan(beta) = eta (an equilibrium
// with the moment r m g sin(beta)); above it nothing can hold it and the increment is a mechanism.
TEST(RollingResistance, StaticLimitHoldsBelowTheAngleAndIsAMechanismAbove) {
  const double eta = 0.2;
  for (const double degrees : {8.0, 14.0}) {
    const double beta = degrees * kPi / 180.0;
    RollingDisc rd(eta, beta);
    rd.settings.mode = StepMode::Static;
    rd.settings.dt = 1.0;
    const StepResult r = ContactDynamics(rd.settings).step(rd.scene);
    const Disc& d = rd.scene.discs[0];
    if (std::tan(beta) < eta) {
      ASSERT_EQ(r.solve.status, SolverStatus::Solved) << degrees;
      const ContactResult& c = r.contacts[0];
      EXPECT_NEAR(c.p, d.mass * kG * std::cos(beta), 1e-6 * d.mass * kG);
      EXPECT_NEAR(std::abs(c.q), d.mass * kG * std::sin(beta), 1e-6 * d.mass * kG);
      EXPECT_NEAR(std::abs(c.m), RollingDisc::r * d.mass * kG * std::sin(beta), 1e-6 * d.mass * kG * RollingDisc::r);
      EXPECT_LT(std::abs(c.m), c.rollingLimit * c.p);
      EXPECT_LT((r.discs[0].pos - d.pos).norm(), 1e-6 * RollingDisc::r);  // held (up to the regularisation)
    } else {
      EXPECT_EQ(r.solve.status, SolverStatus::Unbounded) << degrees << ": " << toString(r.solve.status);
    }
  }
}

// YADE's pair rule: min(eta_a r_a, eta_b r_b); none unless both sides have a moment (eta > 0; a wall
// without one, the default, leaves its discs rolling freely); locked when either side is.
TEST(RollingResistance, PairLimitFollowsYadesRule) {
  Scene scene;
  scene.discs.push_back(makeDisc(0, Vec2(0.0, 0.5), 0.5));
  scene.discs.push_back(makeDisc(1, Vec2(0.0, 1.7), 0.7));
  scene.discs[0].rollingResistance = 0.3;  // 0.15
  scene.discs[1].rollingResistance = 0.2;  // 0.14
  scene.walls.push_back(makeWall(2, Vec2(0, 0), Vec2(0, 1)));
  std::vector<PotentialContact> contacts(2);
  contacts[0].i = 0;
  contacts[0].j = 1;
  contacts[1].i = 0;
  contacts[1].wall = 0;
  EXPECT_DOUBLE_EQ(contactRollingLimit(scene, contacts[0], ContactModel::Rolling), 0.14);
  EXPECT_EQ(contactRollingLimit(scene, contacts[1], ContactModel::Rolling), 0.0);  // the wall has no moment
  scene.walls[0].rollingResistance = 0.1;
  EXPECT_DOUBLE_EQ(contactRollingLimit(scene, contacts[1], ContactModel::Rolling), 0.05);
  scene.walls[0].rollingResistance = 1.0;
  EXPECT_DOUBLE_EQ(contactRollingLimit(scene, contacts[1], ContactModel::Rolling), 0.15);
  scene.discs[1].rollingResistance = kMaxRollingResistance;  // locked: the other side's limit does not count
  EXPECT_DOUBLE_EQ(contactRollingLimit(scene, contacts[0], ContactModel::Rolling), kMaxRollingResistance * 0.5);
  scene.discs[0].rollingResistance = 0.0;  // ... unless it has no moment at all
  EXPECT_EQ(contactRollingLimit(scene, contacts[0], ContactModel::Rolling), 0.0);
  scene.discs[0].rollingResistance = 0.3;
  scene.discs[1].frictionAngle = 0.0;  // a frictionless contact carries no moment in gcd
  EXPECT_EQ(contactRollingLimit(scene, contacts[0], ContactModel::Rolling), 0.0);
  EXPECT_EQ(contactRollingLimit(scene, contacts[0], ContactModel::RotationsLocked), 0.0);
  EXPECT_EQ(contactRollingLimit(scene, contacts[0], ContactModel::Frictionless), 0.0);
}

// A moving packing with rolling resistance: equilibrium of every DOF with the moments, the friction cone
// and the moment limit, the associated sliding rule, and the moment only at its limit where a contact
// rolls, against the rolling; some contacts roll at the limit (not vacuous).
TEST(RollingResistance, PackingSatisfiesEquilibriumConesAndTheRollingRule) {
  Scene scene = randomPacking(300, 6, 1.0);
  for (Disc& d : scene.discs) d.rollingResistance = 0.1;
  StepSettings s = packingStep(-1.0);
  s.solver.tolerance = 1e-9;
  const StepResult r = ContactDynamics(s).step(scene);
  ASSERT_EQ(r.solve.status, SolverStatus::Solved) << r.solve.residual;
  const KktReport k = checkKkt(scene, s, r);
  EXPECT_LT(k.equilibrium, 1e-5) << k.worst;
  EXPECT_LT(k.cone, 1e-9);
  EXPECT_LT(k.penetration, 1e-5);
  double pMax = 0.0;
  for (const ContactResult& c : r.contacts) pMax = std::max(pMax, c.p);
  int rolling = 0;
  for (const ContactResult& c : r.contacts) {
    EXPECT_LE(std::abs(c.m), c.rollingLimit * c.p + 1e-9 * pMax * r.lengthScale);
    EXPECT_LT((c.rollingLimit * c.p - std::abs(c.m)) / pMax * std::abs(c.rolling), 1e-8);
    if (c.p > 1e-3 * pMax && std::abs(c.rolling) > 1e-4) {
      EXPECT_GT(c.m * c.rolling, 0.0);  // the torque -m on a opposes its relative rolling: dissipation
      ++rolling;
    }
  }
  EXPECT_GE(rolling, 3);
  EXPECT_LT(r.flowRuleResidual, 2e-8);
  EXPECT_LT(r.coneResidual, 1e-9);
}

// Coulomb friction (nu = 0) with the default tangential spring and rolling resistance: three components per
// block, two of them compliant or not; equilibrium with the moments, both limits, no dilation at all.
TEST(RollingResistance, CoulombPackingWithTheSpringSatisfiesEquilibriumAndBothLimits) {
  Scene scene = randomPacking(300, 6, 1.0);
  for (Disc& d : scene.discs) d.rollingResistance = 0.2;
  StepSettings s = packingStep(0.0);
  s.tangentialCompliance = StepSettings{}.tangentialCompliance;
  s.solver.tolerance = 1e-8;
  const StepResult r = ContactDynamics(s).step(scene);
  ASSERT_EQ(r.solve.status, SolverStatus::Solved) << r.solve.residual;
  const KktReport k = checkKkt(scene, s, r);
  EXPECT_LT(k.equilibrium, 1e-5) << k.worst;
  double pMax = 0.0;
  for (const ContactResult& c : r.contacts) pMax = std::max(pMax, c.p);
  int rolling = 0, elastic = 0;
  for (const ContactResult& c : r.contacts) {
    EXPECT_LE(std::abs(c.q), c.mu * c.p + 1e-8 * pMax);
    EXPECT_LE(std::abs(c.m), c.rollingLimit * c.p + 1e-8 * pMax * r.lengthScale);
    rolling += c.p > 1e-3 * pMax && std::abs(c.rolling) > 1e-4;
    elastic += c.elasticSlip != 0.0;
  }
  EXPECT_GE(rolling, 3);
  EXPECT_GE(elastic, 10);
  EXPECT_LT(r.flowRuleResidual, 1e-6);
  EXPECT_LT(r.penetration, 1e-6);
}

// eta -> 0 through the force form reproduces the rolling-free QP's motion (the third component's path,
// its 3 x 3 block inverse included, on a packing).
TEST(RollingResistance, VanishingEtaReproducesTheRollingFreeStep) {
  const Scene scene = randomPacking(300, 4, 1.0);
  StepSettings s = packingStep(-1.0);
  s.solver.tolerance = 1e-9;
  Scene tiny = scene;
  for (Disc& d : tiny.discs) d.rollingResistance = 1e-9;
  const StepResult free = ContactDynamics(s).step(scene), lcp = ContactDynamics(s).step(tiny);
  ASSERT_EQ(free.solve.status, SolverStatus::Solved);
  ASSERT_EQ(lcp.solve.status, SolverStatus::Solved) << lcp.solve.residual;
  for (size_t i = 0; i < scene.discs.size(); ++i) {
    EXPECT_LT((free.discs[i].pos - lcp.discs[i].pos).norm(), 1e-4 * free.lengthScale) << "disc " << i;
    EXPECT_NEAR(free.discs[i].angle, lcp.discs[i].angle, 1e-4) << "disc " << i;
  }
}

TEST(RollingResistance, OutOfRangeEtaIsRejectedNamingTheBody) {
  RollingDisc rd(-0.1, 0.0);
  ContactDynamics dyn(rd.settings);
  try {
    dyn.step(rd.scene);
    FAIL() << "accepted a negative rolling resistance";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rollingResistance"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("[0, 100]"), std::string::npos) << e.what();
  }
  rd.scene.discs[0].rollingResistance = 0.1;
  rd.scene.walls[0].rollingResistance = std::nan("");
  EXPECT_THROW(dyn.step(rd.scene), InputError);
}

}  // namespace
}  // namespace gcd::test
