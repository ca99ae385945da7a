// Small physical problems with the answer written in the test (paper sections 2.7, 3.2; textbook rolling).
#include "TestScenes.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace gcd::test {
namespace {

StepSettings tightSettings(double dt, double theta = 1.0) {
  StepSettings s;
  s.dt = dt;
  s.theta = theta;
  s.solver.tolerance = 1e-10;
  return s;
}

// Eqs. (16)-(18): momentum is conserved and the normal relative velocity is reversed with e = (1-theta)/theta.
class HeadOnCollision : public ::testing::TestWithParam<double> {};

TEST_P(HeadOnCollision, ConservesMomentumWithRestitutionFromTheta) {
  const double theta = GetParam();
  Scene scene;
  scene.discs.push_back(makeDisc(10, Vec2(-1.0, 0.0), 1.0));
  scene.discs.push_back(makeDisc(11, Vec2(1.0, 0.0), 1.0));  // touching: g0 = 0
  scene.discs[0].vel = Vec2(5.0, 0.0);
  scene.discs[1].vel = Vec2(-5.0, 0.0);
  StepSettings s = tightSettings(0.1, theta);
  ContactDynamics dyn(s);
  const StepResult r = dyn.step(scene);
  ASSERT_TRUE(r.solved()) << toString(r.solve.status);
  const double m = scene.discs[0].mass;
  const Vec2 momentum = m * r.discs[0].vel + m * r.discs[1].vel;
  EXPECT_NEAR(momentum.x(), 0.0, 1e-12 * m * 5.0);
  EXPECT_NEAR(momentum.y(), 0.0, 1e-12 * m * 5.0);
  const double e = (1.0 - theta) / theta;
  const double relBefore = scene.discs[0].vel.x() - scene.discs[1].vel.x();
  const double relAfter = r.discs[0].vel.x() - r.discs[1].vel.x();
  EXPECT_NEAR(relAfter, -e * relBefore, 1e-6 * std::abs(relBefore));
  EXPECT_NEAR(r.discs[0].vel.y(), 0.0, 1e-9);
  EXPECT_NEAR(r.discs[0].angVel, 0.0, 1e-9);
  ASSERT_EQ(r.contacts.size(), 1u);
  EXPECT_GT(r.contacts[0].p, 0.0);
  EXPECT_NEAR(r.contacts[0].q, 0.0, 1e-9 * r.contacts[0].p);
}

INSTANTIATE_TEST_SUITE_P(Theta, HeadOnCollision, ::testing::Values(0.5, 2.0 / 3.0, 1.0));

// A short step (dt = 1e-4 s: the program's length unit is the loads' motion, 1e-5 m, and the kept gap a tenth
// of it) in which a disc strikes a row of two resting on a frictionless floor: the second pair, 2e-4 m apart,
// is outside the program at first and closes during the step. At theta = 1 (rigid, perfectly inelastic) the
// step minimises the kinetic energy of the deviation from free flight: discs 1 and 2 move a = (v0 dt + gap)/3
// together, disc 3 a - gap, so their speeds are 4, 4 and 2 m/s for v0 = 10 m/s; momentum is conserved, no
// pair overlaps (the a posteriori check adds the pair and solves again).
TEST(ShortStep, ImpactClosesAGapOutsideTheProgram) {
  const double r = 0.5, v0 = 10.0, dt = 1e-4, gap = 2e-4;
  Scene scene;
  scene.discs.push_back(makeDisc(1, Vec2(0.0, r), r, 1.0, 0.0));
  scene.discs.push_back(makeDisc(2, Vec2(2 * r, r), r, 1.0, 0.0));  // touching disc 1
  scene.discs.push_back(makeDisc(3, Vec2(4 * r + gap, r), r, 1.0, 0.0));
  scene.walls.push_back(makeWall(4, Vec2(0, 0), Vec2(0, 1), 0.0));
  scene.discs[0].vel = Vec2(v0, 0.0);
  StepSettings s;
  s.dt = dt;
  s.gravity = Vec3(0, -9.81, 0.0);
  s.model = ContactModel::Frictionless;
  ContactDynamics dyn(s);
  const StepResult r0 = dyn.step(scene);
  ASSERT_TRUE(r0.solved()) << toString(r0.solve.status);
  EXPECT_LT(r0.lengthScale, 1e-4 * r) << "the loads' unit, not the radius";
  const double a = (v0 * dt + gap) / 3.0;
  EXPECT_NEAR(r0.discs[0].vel.x(), a / dt, 1e-6 * v0);
  EXPECT_NEAR(r0.discs[1].vel.x(), a / dt, 1e-6 * v0);
  EXPECT_NEAR(r0.discs[2].vel.x(), (a - gap) / dt, 1e-6 * v0);
  const double m = scene.discs[0].mass;
  EXPECT_NEAR(m * (r0.discs[0].vel.x() + r0.discs[1].vel.x() + r0.discs[2].vel.x()), m * v0, 1e-9 * m * v0);
  EXPECT_GT(r0.discs[1].pos.x() - r0.discs[0].pos.x(), 2 * r - 1e-9);
  EXPECT_GT(r0.discs[2].pos.x() - r0.discs[1].pos.x(), 2 * r - 1e-9);
  // The floor's forces under an impact 6,000 times the weights are resolved against the impact's forces (the
  // complementarity is a force-weighted mean): the discs leave the floor at 1.8e-5 of the impact speed. With
  // gaps in mean radii (loadLengthFactor = 0) the speeds were off by 7e-5 of v0 and the discs left the floor at
  // 5e-3 of it, the floor pushing with 55 times their weights.
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r0.discs[i].vel.y(), 0.0, 1e-4 * v0) << "disc " << i;
    EXPECT_NEAR(r0.discs[i].pos.y(), r, 1e-4 * v0 * dt) << "disc " << i;
  }
}

TEST(DiscOnFloor, CarriesItsWeightWithoutSlipOrPenetration) {
  Scene scene;
  scene.discs.push_back(makeDisc(0, Vec2(0.3, 0.5), 0.5, 2.0, std::atan(0.4)));
  scene.walls.push_back(makeWall(1, Vec2(0, 0), Vec2(0, 1), std::atan(0.4)));
  StepSettings s = tightSettings(0.05);
  s.gravity = Vec3(0, -9.81, 0.0);
  ContactDynamics dyn(s);
  const double mg = scene.discs[0].mass * 9.81;
  for (int step = 0; step < 10; ++step) {
    const StepResult r = dyn.step(scene);
    ASSERT_TRUE(r.solved());
    ASSERT_EQ(r.contacts.size(), 1u);
    EXPECT_NEAR(r.contacts[0].p, mg, 1e-7 * mg);
    EXPECT_NEAR(r.contacts[0].q, 0.0, 1e-7 * mg);
    EXPECT_EQ(r.contacts[0].state, ContactState::Sticking);
    EXPECT_NEAR(r.discs[0].pos.y(), 0.5, 1e-9);
    EXPECT_NEAR(r.discs[0].pos.x(), 0.3, 1e-9);
    EXPECT_NEAR(r.discs[0].vel.norm(), 0.0, 1e-8);
    ContactDynamics::apply(r, scene);
  }
}

// A disc rolling on top of a fixed disc a thousand times larger (a drum, a boulder) rolls on as on a floor:
// blocked grains do not set the step's units (scaleGrains). Measured before: in the units of the fixed
// disc's radius and mass the rolling disc's inertia fell below the solver's regularisation and one step
// stopped it (its speed 5 * 10^-4 of v0), with a contact force 150 times its weight.
TEST(DiscOnFloor, RollsOnAMuchLargerFixedDisc) {
  const double r = 1.0, R = 1000.0, v0 = 1.0, g = 9.81;
  for (const double dilation : {-1.0, 0.0}) {
    Scene scene;
    scene.discs.push_back(makeDisc(0, Vec2(0.0, r), r, 2.0, std::atan(0.5)));
    scene.discs.push_back(makeDisc(1, Vec2(0.0, -R), R, 2.0, std::atan(0.5)));
    scene.discs[1].blocked = kDofAll;
    scene.discs[0].vel = Vec2(v0, 0.0);
    scene.discs[0].angVel = -v0 / r;  // rolling without slip
    StepSettings s = tightSettings(0.01);
    s.gravity = Vec3(0, -g, 0.0);
    s.dilation = dilation;
    ContactDynamics dyn(s);
    for (int step = 0; step < 5; ++step) {
      const StepResult r0 = dyn.step(scene);
      ASSERT_TRUE(r0.solved()) << toString(r0.solve.status);
      scene.discs[0].pos = r0.discs[0].pos;
      scene.discs[0].angle = r0.discs[0].angle;
      scene.discs[0].vel = r0.discs[0].vel;
      scene.discs[0].angVel = r0.discs[0].angVel;
      // On the top of the large disc the slope is below 1e-4: the speed stays v0 to 1e-4, still rolling, and
      // the contact carries the weight.
      EXPECT_NEAR(r0.discs[0].vel.x(), v0, 1e-4 * v0) << "dilation " << dilation << ", step " << step;
      EXPECT_NEAR(r0.discs[0].angVel * r, -r0.discs[0].vel.x(), 1e-6 * v0);
      EXPECT_NEAR(r0.discs[0].vel.y(), 0.0, 1e-4 * v0);
      ASSERT_EQ(r0.contacts.size(), 1u);
      EXPECT_NEAR(r0.contacts[0].p, scene.discs[0].mass * g, 1e-3 * scene.discs[0].mass * g);
    }
  }
}

TEST(DiscOnFloor, StaticLimitCarriesItsWeight) {
  Scene scene;
  scene.discs.push_back(makeDisc(0, Vec2(0.0, 0.5), 0.5, 2.0));
  scene.walls.push_back(makeWall(1, Vec2(0, 0), Vec2(0, 1)));
  StepSettings s = tightSettings(1.0);
  s.mode = StepMode::Static;
  s.gravity = Vec3(0, -9.81, 0.0);
  ContactDynamics dyn(s);
  const StepResult r = dyn.step(scene);
  ASSERT_TRUE(r.solved()) << toString(r.solve.status);
  const double mg = scene.discs[0].mass * 9.81;
  EXPECT_NEAR(r.contacts[0].p, mg, 1e-6 * mg);
  EXPECT_NEAR(r.contacts[0].q, 0.0, 1e-6 * mg);
  EXPECT_NEAR(r.discs[0].pos.y(), 0.5, 1e-6);
}

// A disc on a floor with gravity tilted by beta: the incline of the textbook.
struct Incline {
  Scene scene;
  StepSettings settings;
  double g = 9.81;
  Incline(double beta, double mu) : settings(tightSettings(0.02)) {
    scene.discs.push_back(makeDisc(0, Vec2(0.0, 0.25), 0.25, 3.0, std::atan(mu)));
    scene.walls.push_back(makeWall(1, Vec2(0, 0), Vec2(0, 1), std::atan(mu)));
    settings.gravity = Vec3(g * std::sin(beta), -g * std::cos(beta), 0.0);
  }
};

TEST(Incline, BelowThresholdRollsWithoutSlip) {
  const double mu = 0.5, beta = 30.0 * kPi / 180.0;  // tan(beta) = 0.58 < mu (1 + m r^2 / J) = 1.5
  Incline inc(beta, mu);
  const Disc& d = inc.scene.discs[0];
  const double a = inc.g * std::sin(beta) / (1.0 + d.inertia / (d.mass * d.radius * d.radius));
  ContactDynamics dyn(inc.settings);
  for (int step = 1; step <= 20; ++step) {
    const StepResult r = dyn.step(inc.scene);
    ASSERT_TRUE(r.solved());
    const double t = step * inc.settings.dt;
    EXPECT_NEAR(r.discs[0].vel.x(), a * t, 1e-6 * a * t) << "step " << step;
    EXPECT_NEAR(r.discs[0].angVel * d.radius, -a * t, 1e-6 * a * t);  // rolling: v = -omega r
    EXPECT_NEAR(r.discs[0].pos.y(), 0.25, 1e-8);                        // no lift-off
    EXPECT_NEAR(r.contacts[0].slip, 0.0, 1e-8);
    EXPECT_EQ(r.contacts[0].state, ContactState::Sticking);
    EXPECT_LT(std::abs(r.contacts[0].q), mu * r.contacts[0].p);
    ContactDynamics::apply(r, inc.scene);
  }
}

TEST(Incline, AboveThresholdSlidesOnTheCone) {
  const double mu = 0.2, beta = 40.0 * kPi / 180.0;  // tan(beta) = 0.84 > mu (1 + m r^2 / J) = 0.6
  Incline inc(beta, mu);
  const Disc& d = inc.scene.discs[0];
  ContactDynamics dyn(inc.settings);
  const StepResult r = dyn.step(inc.scene);
  ASSERT_TRUE(r.solved());
  const ContactResult& c = r.contacts[0];
  const double dt = inc.settings.dt;
  EXPECT_EQ(c.state, ContactState::Sliding);
  EXPECT_NEAR(std::abs(c.q), mu * c.p, 1e-6 * c.p);  // the inactive row carries ~ tol * F L / slack
  EXPECT_GT(std::abs(c.slip), 1e-6);
  // Associated rule, eq. (20): the slip dilates the contact by mu |du_T| (g0 = 0 on this first step).
  EXPECT_NEAR(c.closing, -mu * std::abs(c.slip), 1e-9);
  // Newton for translation and rotation with the Coulomb force (theta = 1, from rest: a = v / dt).
  EXPECT_NEAR(d.mass * r.discs[0].vel.x() / dt, d.mass * inc.g * std::sin(beta) - std::abs(c.q),
              1e-6 * d.mass * inc.g);
  EXPECT_NEAR(d.inertia * r.discs[0].angVel / dt, -std::abs(c.q) * d.radius, 1e-6 * d.mass * inc.g * d.radius);
  // Sliding: the contact point moves, unlike rolling.
  EXPECT_GT(r.discs[0].vel.x() + r.discs[0].angVel * d.radius, 1e-3);
}

// A frictional impact of a rolling disc on a fixed disc, against the rigid-body answer (perfectly inelastic:
// theta = 1). Disc A (radius r, inertia k m r^2) moves at (V, 0) with the spin -V/r of rolling on a floor and
// touches the fixed disc B at the normal n = (-sin 30, cos 30) from B to A. The normal impulse m jn stops the
// approach (jn = V sin 30); the tangential one m jt along t = (n_y, -n_x) stops the contact point's slip
// s0 = v.t + omega r, jt = -s0 / (1 + 1/k), when |jt| <= mu jn, else jt = -mu jn sign(s0) (either way the
// angular momentum about the contact point is conserved: every impulse acts there). Both rules give it: the slip of a sticking impact is zero
// and a sliding one (Coulomb friction) does not open the contact; the associated rule is checked only where
// the impact sticks (when it slides it opens the contact by mu |slip|, eq. 20).
struct ImpactCase {
  double mu;
  double dilation;  // -1: associated
};

class FrictionalImpact : public ::testing::TestWithParam<ImpactCase> {};

TEST_P(FrictionalImpact, MatchesTheRigidImpulses) {
  const ImpactCase ic = GetParam();
  const double V = 2.0, r = 1.0, alpha = 30.0 * kPi / 180.0;
  const Vec2 n(-std::sin(alpha), std::cos(alpha)), t(n.y(), -n.x());
  Scene scene;
  scene.discs.push_back(makeDisc(7, 2.0 * r * n, r, 1.0, std::atan(ic.mu)));
  scene.discs.push_back(makeDisc(8, Vec2(0.0, 0.0), r, 1.0, std::atan(ic.mu)));
  scene.discs[1].blocked = kDofAll;
  scene.discs[0].vel = Vec2(V, 0.0);
  scene.discs[0].angVel = -V / r;
  StepSettings s = tightSettings(1e-3);
  s.dilation = ic.dilation;
  s.tangentialCompliance = 0.0;  // rigid Coulomb friction: no spring in the impact
  ContactDynamics dyn(s);
  const StepResult res = dyn.step(scene);
  ASSERT_TRUE(res.solved()) << toString(res.solve.status);
  const Disc& a = scene.discs[0];
  const double k = a.inertia / (a.mass * r * r);
  const double jn = -a.vel.dot(n);
  const double s0 = a.vel.dot(t) + a.angVel * r;
  double jt = -s0 / (1.0 + 1.0 / k);
  const bool sticks = std::abs(jt) <= ic.mu * jn;
  EXPECT_EQ(sticks, ic.mu > 0.1) << "mu " << ic.mu;  // the cases cover both (the stick needs mu >= 0.09)
  if (!sticks) jt = -ic.mu * jn * (s0 > 0 ? 1.0 : -1.0);
  const Vec2 v = a.vel + jn * n + jt * t;
  const double omega = a.angVel + jt / (k * r);
  EXPECT_NEAR(res.discs[0].vel.x(), v.x(), 1e-6 * V) << "mu " << ic.mu << (sticks ? " sticking" : " sliding");
  EXPECT_NEAR(res.discs[0].vel.y(), v.y(), 1e-6 * V);
  EXPECT_NEAR(res.discs[0].angVel * r, omega * r, 1e-6 * V);
  EXPECT_NEAR(res.discs[1].vel.norm(), 0.0, 1e-12);
  // The impulses: p dt = m jn along the normal, |q| dt = m |jt| (over the one step of the impact).
  ASSERT_EQ(res.contacts.size(), 1u);
  EXPECT_NEAR(res.contacts[0].p * s.dt, a.mass * jn, 1e-6 * a.mass * V);
  EXPECT_NEAR(std::abs(res.contacts[0].q) * s.dt, a.mass * std::abs(jt), 1e-6 * a.mass * V);
}

// mu = 0.02 slides (the stick needs |jt| / jn = 0.09 here), 0.5 and 10 stick; mu = 0 is frictionless.
INSTANTIATE_TEST_SUITE_P(Rules, FrictionalImpact,
                         ::testing::Values(ImpactCase{0.0, 0.0}, ImpactCase{0.02, 0.0}, ImpactCase{0.5, 0.0},
                                           ImpactCase{10.0, 0.0}, ImpactCase{0.5, -1.0}, ImpactCase{10.0, -1.0}));

// Section 3.2, Fig. 4: imposed tangential increments in the static limit dilate by mu du_T once.
TEST(PaperSliding, QuasiStaticDilationLayerOnFirstIncrementOnly) {
  const double mu = 0.4, du = 0.01;
  Scene scene;
  scene.discs.push_back(makeDisc(0, Vec2(0.0, 1.0), 1.0, 1.0, std::atan(mu)));
  scene.discs[0].blocked = kDofX;
  scene.discs[0].vel = Vec2(du, 0.0);  // dt = 1: du per increment
  scene.walls.push_back(makeWall(1, Vec2(0, 0), Vec2(0, 1), std::atan(mu)));
  StepSettings s = tightSettings(1.0);
  s.mode = StepMode::Static;
  s.model = ContactModel::RotationsLocked;
  s.gravity = Vec3(0, -9.81, 0.0);
  ContactDynamics dyn(s);
  for (int inc = 1; inc <= 5; ++inc) {
    const StepResult r = dyn.step(scene);
    ASSERT_TRUE(r.solved()) << toString(r.solve.status);
    const double lift = r.discs[0].pos.y() - scene.discs[0].pos.y();
    EXPECT_NEAR(lift, inc == 1 ? mu * du : 0.0, 1e-8) << "increment " << inc;
    EXPECT_NEAR(r.discs[0].pos.y(), 1.0 + mu * du, 1e-8);
    // Up to the static regularisation's force epsilon * lift / L (StepSettings::staticRegularization).
    EXPECT_NEAR(r.contacts[0].p, scene.discs[0].mass * 9.81, 1e-5 * scene.discs[0].mass * 9.81);
    ContactDynamics::apply(r, scene);
  }
}

// Section 3.2, Fig. 5 and eqs. (22)-(23): a disc sliding at v_T inside the dilation layer g0.
TEST(PaperSliding, DynamicLiftAndCriticalTimeStep) {
  const double mu = 0.5, vT = 2.0, g0 = 0.01;
  const double dtCritical = g0 / (mu * vT);  // eq. (23)
  for (double factor : {0.5, 2.0, 4.0}) {
    Scene scene;
    scene.discs.push_back(makeDisc(0, Vec2(0.0, 1.0 + g0), 1.0, 1.0, std::atan(mu)));
    scene.discs[0].vel = Vec2(vT, 0.0);
    scene.walls.push_back(makeWall(1, Vec2(0, 0), Vec2(0, 1), std::atan(mu)));
    StepSettings s = tightSettings(factor * dtCritical);
    s.model = ContactModel::RotationsLocked;
    s.contacts.minGap = 1.0;  // keep the wall a potential contact even below the critical step
    ContactDynamics dyn(s);
    const StepResult r = dyn.step(scene);
    ASSERT_TRUE(r.solved());
    const double lift = r.discs[0].pos.y() - scene.discs[0].pos.y();
    const double expected = factor <= 1.0 ? 0.0 : (mu * vT * s.dt - g0) / (1.0 + mu * mu);  // eq. (22)
    EXPECT_NEAR(lift, expected, 1e-8) << "dt / dt_cr = " << factor;
    if (factor <= 1.0) {  // no force, to the solver's tolerance on the momentum scale m vT / dt
      EXPECT_NEAR(r.contacts[0].p, 0.0, 1e-8 * scene.discs[0].mass * vT / s.dt);
    }
  }
}

TEST(Friction, VanishingMuReproducesFrictionlessWithoutRotation) {
  Scene scene = randomPacking(150, 3, 0.5, 1e-10);
  for (Disc& d : scene.discs) d.angVel = 0.0;
  StepSettings s;
  s.dt = 0.05;
  s.gravity = Vec3(0, -9.81, 0.0);
  s.solver.tolerance = 1e-9;
  StepSettings sf = s;
  sf.model = ContactModel::Frictionless;
  ContactDynamics rolling(s), frictionless(sf);
  const StepResult a = rolling.step(scene);
  const StepResult b = frictionless.step(scene);
  ASSERT_TRUE(a.solved());
  ASSERT_TRUE(b.solved());
  double dpos = 0.0, spin = 0.0;
  for (size_t i = 0; i < scene.discs.size(); ++i) {
    dpos = std::max(dpos, (a.discs[i].pos - b.discs[i].pos).norm());
    spin = std::max(spin, std::abs(a.discs[i].angVel));
    EXPECT_EQ(b.discs[i].angVel, 0.0);
    EXPECT_EQ(b.discs[i].angle, 0.0);
  }
  EXPECT_LT(dpos, 1e-6);
  EXPECT_LT(spin, 1e-6);
}

}  // namespace
}  // namespace gcd::test
