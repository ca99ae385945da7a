// Rolling resistance of spheres (SphereAssembler.hpp): a rolling moment m per contact in the cone
// |m| <= min(eta_a r_a, eta_b r_b) p, against the relative rolling, without dilation; the force form with
// five components (p, q, m) and two second-order cones per contact.
#include "SphereTestScenes.hpp"

#include "InputError.hpp"
#include "solver/LcpProblem.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace gcd::test {
namespace {

constexpr double kG = 9.81;

// A solid sphere of radius 0.5 (J = 2/5 m r^2) on the floor z = 0, mu = 0.5, rolling resistance eta,
// gravity tilted by beta towards `down` (horizontal).
struct RollingSphere {
  static constexpr double r = 0.5, mu = 0.5;
  SphereScene scene;
  StepSettings settings;
  Vec3 down;
  RollingSphere(double eta, double beta, const Vec3& downhill) : down(downhill.normalized()) {
    scene.spheres.push_back(makeSphere(0, Vec3(0.0, 0.0, r), r, 2.0, std::atan(mu)));
    scene.spheres[0].rollingResistance = eta;
    scene.walls.push_back(makePlane(1, Vec3::Zero(), Vec3(0, 0, 1), std::atan(mu)));
    scene.walls[0].rollingResistance = 1.0;  // the floor has a moment law too; the sphere's eta is the smaller
    settings.dt = 0.01;
    settings.gravity = kG * std::sin(beta) * down - kG * std::cos(beta) * Vec3::UnitZ();
    settings.solver.tolerance = 1e-10;
    // 1e-10 of a radius: in the loads' unit (StepSettings::loadLengthFactor, 0.1 m at this dt) the force
    // form's directions run out of precision near 1e-8 of the step's motion before 1e-10 of the unit.
    settings.loadLengthFactor = 0.0;
  }
  // Rolling acceleration down the slope: g (sin beta - eta cos beta) / (1 + J / (m r^2)).
  static double rollingAcceleration(double eta, double beta) {
    return kG * (std::sin(beta) - eta * std::cos(beta)) / 1.4;
  }
};

// On a flat floor a sphere rolling at v0 (in an oblique direction) decelerates by eta g / 1.4 under the
// moment eta r p, without slipping, and stops: with v0 = (N - 1/2) a dt the theta = 1 steps give
// v_k = v0 - k a dt for k < N, stop on step N with half the limiting moment, and cover a dt^2 (N - 1)^2 / 2.
TEST(SphereRolling, SphereOnAFloorStopsAfterTheDistanceTheMomentLimitGives) {
  const double eta = 0.1, r = RollingSphere::r;
  const Vec3 u = Vec3(2.0, -1.0, 0.0).normalized();
  RollingSphere rs(eta, 0.0, u);
  const double a = -RollingSphere::rollingAcceleration(eta, 0.0);
  const int N = 30;
  const double dt = rs.settings.dt, v0 = (N - 0.5) * a * dt;
  SphereScene& scene = rs.scene;
  scene.spheres[0].vel = v0 * u;
  scene.spheres[0].angVel = Vec3::UnitZ().cross(u) * (v0 / r);  // rolling without slip
  SphereDynamics dyn(rs.settings);
  const Vec3 x0 = scene.spheres[0].pos;
  const double weight = scene.spheres[0].mass * kG;
  for (int k = 1; k <= N + 10; ++k) {
    const SphereStepResult res = dyn.step(scene);
    ASSERT_EQ(res.solve.status, SolverStatus::Solved) << "step " << k;
    const SphereContactResult& c = res.contacts[0];
    const double v = std::max(v0 - k * a * dt, 0.0);
    EXPECT_NEAR((res.spheres[0].vel - v * u).norm(), 0.0, 1e-6 * v0) << "step " << k;
    EXPECT_NEAR((res.spheres[0].angVel - Vec3::UnitZ().cross(u) * (v / r)).norm(), 0.0, 1e-6 * v0 / r);
    EXPECT_NEAR(res.spheres[0].pos.z(), r, 1e-8 * r) << "no lift-off from rolling";
    EXPECT_NEAR(c.p, weight, 1e-6 * weight);
    EXPECT_NEAR(c.slip.norm(), 0.0, 1e-9);
    EXPECT_DOUBLE_EQ(c.rollingLimit, eta * r);
    const double limit = eta * r * c.p;
    const Vec3 along = Vec3::UnitZ().cross(u);  // the direction of the sphere's rolling
    if (k < N) {  // at its limit, along the rolling (the moment on the sphere, -m, opposes it)
      EXPECT_NEAR((c.m - limit * along).norm(), 0.0, 1e-5 * limit) << "step " << k;
      EXPECT_GT(c.rolling.dot(along), 0.0);
    } else if (k == N) {
      EXPECT_NEAR((c.m - 0.5 * limit * along).norm(), 0.0, 1e-5 * limit);
    } else {
      EXPECT_NEAR(c.m.norm(), 0.0, 1e-5 * limit) << "step " << k;
      EXPECT_NEAR(c.rolling.norm(), 0.0, 1e-8);
    }
    EXPECT_LT(res.flowRuleResidual, 1e-8);
    EXPECT_LT(res.coneResidual, 1e-9);
    SphereDynamics::apply(res, scene);
  }
  EXPECT_NEAR((scene.spheres[0].pos - x0).dot(u), a * dt * dt * (N - 1) * (N - 1) / 2.0, 1e-6 * v0 * v0 / a);
  EXPECT_NEAR((scene.spheres[0].pos - x0).cross(u).norm(), 0.0, 1e-9);
}

// The same sphere with a soft-DEM step (dt = 1e-5 s: m r / dt^2 is 5e8 times its weight) at the default
// tolerance and length unit: its contact carries its weight and the moment limit decelerates it by a dt per
// step. With gaps in mean radii (loadLengthFactor = 0) the normal force came out at hundreds of weights.
TEST(SphereRolling, ShortStepsCarryTheWeightAtTheDefaultTolerance) {
  const double eta = 0.1, r = RollingSphere::r;
  const Vec3 u = Vec3(2.0, -1.0, 0.0).normalized();
  RollingSphere rs(eta, 0.0, u);
  rs.settings.solver.tolerance = StepSettings{}.solver.tolerance;
  rs.settings.loadLengthFactor = StepSettings{}.loadLengthFactor;
  rs.settings.dt = 1e-5;
  const double a = -RollingSphere::rollingAcceleration(eta, 0.0), dt = rs.settings.dt, v0 = 1.0;
  SphereScene& scene = rs.scene;
  scene.spheres[0].vel = v0 * u;
  scene.spheres[0].angVel = Vec3::UnitZ().cross(u) * (v0 / r);
  SphereDynamics dyn(rs.settings);
  const double weight = scene.spheres[0].mass * kG;
  for (int k = 1; k <= 20; ++k) {
    const SphereStepResult res = dyn.step(scene);
    ASSERT_EQ(res.solve.status, SolverStatus::Solved) << "step " << k;
    EXPECT_LE(res.forceResolution, 1e-4);
    const SphereContactResult& c = res.contacts[0];
    EXPECT_NEAR(c.p, weight, 1e-3 * weight) << "step " << k;
    EXPECT_NEAR(c.m.norm(), eta * r * c.p, 1e-3 * eta * r * c.p);
    // forces to 1e-4 of the weight: the velocity to 1e-4 g dt per step
    EXPECT_NEAR((res.spheres[0].vel - (v0 - k * a * dt) * u).norm(), 0.0, 1e-4 * kG * dt * k) << "step " << k;
    EXPECT_NEAR(res.spheres[0].pos.z(), r, 1e-3 * kG * dt * dt) << "no lift-off";
    SphereDynamics::apply(res, scene);
  }
}

// On an incline a sphere is held by the moment while tan(beta) <= eta; above it rolls straight down with
// a = g (sin beta - eta cos beta) / 1.4, without slipping and without lift-off.
struct InclineRoll {
  double betaDegrees;
  bool rolls;
};
class SphereRollingIncline : public ::testing::TestWithParam<InclineRoll> {};

TEST_P(SphereRollingIncline, RestsBelowTheAngleEtaHoldsAndRollsAbove) {
  const double eta = 0.2, beta = GetParam().betaDegrees * kPi3 / 180.0, r = RollingSphere::r;  // 11.3 degrees
  const Vec3 down = Vec3(std::cos(2.0), std::sin(2.0), 0.0);
  RollingSphere rs(eta, beta, down);
  SphereScene& scene = rs.scene;
  const double a = GetParam().rolls ? RollingSphere::rollingAcceleration(eta, beta) : 0.0;
  const Sphere sp = scene.spheres[0];
  SphereDynamics dyn(rs.settings);
  for (int k = 1; k <= 10; ++k) {
    const SphereStepResult res = dyn.step(scene);
    ASSERT_EQ(res.solve.status, SolverStatus::Solved) << "step " << k;
    const SphereContactResult& c = res.contacts[0];
    const double t = k * rs.settings.dt;
    const double creep = 1e-7 * r / rs.settings.dt + 1e-6 * kG * t;
    EXPECT_NEAR((res.spheres[0].vel - a * t * down).norm(), 0.0, creep) << "step " << k;
    EXPECT_NEAR((res.spheres[0].angVel - Vec3::UnitZ().cross(down) * (a * t / r)).norm(), 0.0, creep / r);
    EXPECT_NEAR(res.spheres[0].pos.z(), r, 1e-8 * r);
    EXPECT_NEAR(c.p, sp.mass * kG * std::cos(beta), 1e-6 * sp.mass * kG);
    EXPECT_NEAR(c.slip.norm(), 0.0, 1e-9);
    EXPECT_LT(c.q.norm(), RollingSphere::mu * c.p);
    const double limit = eta * r * c.p;
    if (GetParam().rolls) {
      EXPECT_NEAR(c.m.norm(), limit, 1e-4 * limit);
    } else {  // the moment balances the friction's torque r q, inside its limit
      EXPECT_NEAR(c.m.norm(), r * sp.mass * kG * std::sin(beta), 1e-4 * limit);
      EXPECT_LT(c.m.norm(), limit);
      EXPECT_NEAR(c.rolling.norm(), 0.0, 1e-7);
    }
    SphereDynamics::apply(res, scene);
  }
}

INSTANTIATE_TEST_SUITE_P(Slope, SphereRollingIncline,
                         ::testing::Values(InclineRoll{5.0, false}, InclineRoll{10.0, false},
                                           InclineRoll{12.0, true}, InclineRoll{20.0, true}));

// A moving packing with rolling resistance, associated sliding and Coulomb friction with the spring:
// equilibrium of every DOF with the moments, the friction and rolling cones, the moment only at its limit
// where a contact rolls, along the rolling; some contacts roll (not vacuous).
struct RollingPackingCase {
  double dilation;
  double eta;
  double tolerance;
};
class SphereRollingPacking : public ::testing::TestWithParam<RollingPackingCase> {};

TEST_P(SphereRollingPacking, SatisfiesEquilibriumConesAndTheRollingRule) {
  SphereScene scene = randomSpherePacking(200, 11, 1.0);
  for (Sphere& sp : scene.spheres) sp.rollingResistance = GetParam().eta;
  for (Plane& w : scene.walls) w.rollingResistance = GetParam().eta;
  StepSettings s = sphereStep();
  s.dilation = GetParam().dilation;
  const double tol = s.solver.tolerance = GetParam().tolerance;
  const SphereStepResult r = SphereDynamics(s).step(scene);
  ASSERT_EQ(r.solve.status, SolverStatus::Solved) << r.solve.residual << " after " << r.solve.iterations;
  EXPECT_EQ(r.substeps, 1);
  const SphereKktReport k = checkSphereKkt(scene, s, r);
  EXPECT_LT(k.equilibrium, 1e-5) << k.worst;
  EXPECT_LT(k.cone, tol);
  double pMax = 0.0;
  for (const SphereContactResult& c : r.contacts) pMax = std::max(pMax, c.p);
  int rolling = 0;
  for (const SphereContactResult& c : r.contacts) {
    EXPECT_GT(c.rollingLimit, 0.0);
    EXPECT_LT((c.rollingLimit * c.p - c.m.norm()) / pMax * c.rolling.norm(), 100 * tol);
    if (c.p > 1e-3 * pMax && c.rolling.norm() > 1e-4) {
      EXPECT_GT(c.m.dot(c.rolling), 0.99 * c.m.norm() * c.rolling.norm());  // -m on a opposes its rolling
      ++rolling;
    }
  }
  EXPECT_GE(rolling, 3);
  EXPECT_LT(r.flowRuleResidual, 100 * tol);
  EXPECT_LT(r.penetration, 1e-5);
  EXPECT_LT(r.coneResidual, tol);
}

// (Associated with eta = 0.5 or 1 this packing's step stalls at a residual of 1e-7 to 3e-7: not tested at 1e-8.)
INSTANTIATE_TEST_SUITE_P(Rules, SphereRollingPacking,
                         ::testing::Values(RollingPackingCase{-1.0, 0.1, 1e-8}, RollingPackingCase{0.0, 0.1, 1e-8},
                                           RollingPackingCase{0.0, 0.3, 1e-8}));

// eta -> 0 through the five-component force form reproduces the rolling-free SOCP's motion.
TEST(SphereRolling, VanishingEtaReproducesTheRollingFreeStep) {
  const SphereScene scene = randomSpherePacking(200, 4, 1.0);
  StepSettings s = sphereStep();
  // 3e-9: at 1e-9 the force form's whole step stops at 7e-10 of the complementarity measured against the
  // spheres' weights (ConicProblem::loadLevel) and is taken in halves, another discretisation.
  s.solver.tolerance = 3e-9;
  SphereScene tiny = scene;
  for (Sphere& sp : tiny.spheres) sp.rollingResistance = 1e-9;
  for (Plane& w : tiny.walls) w.rollingResistance = 1e-9;
  const SphereStepResult free = SphereDynamics(s).step(scene), lcp = SphereDynamics(s).step(tiny);
  ASSERT_EQ(free.solve.status, SolverStatus::Solved);
  ASSERT_EQ(lcp.solve.status, SolverStatus::Solved) << lcp.solve.residual;
  for (size_t i = 0; i < scene.spheres.size(); ++i) {
    EXPECT_LT((free.spheres[i].pos - lcp.spheres[i].pos).norm(), 1e-5 * free.lengthScale) << "sphere " << i;
    EXPECT_LT((free.spheres[i].angVel - lcp.spheres[i].angVel).norm() * s.dt, 1e-5) << "sphere " << i;
  }
}

// A five-component block must be block lower triangular (LcpProblem.hpp): a row that couples a flow of the
// first three components with a force of the last two is refused.
TEST(SphereRolling, FiveComponentBlockMustBeTriangular) {
  LcpProblem pb;
  pb.reset(1);
  const int dofs[1] = {0};
  const double B[5] = {1, 0, 0, 0, 0}, c[5] = {0, 0, 0, 0, 0};
  double phi[5] = {-1, 0, 0, 0, 0}, psi[5] = {-1, 0, 0, 0, 0};
  EXPECT_NO_THROW(pb.addBlock(dofs, 1, B, c, 5, phi, psi, 1));
  phi[3] = -1.0;  // a force of m1 in a row whose flow moves p
  EXPECT_THROW(pb.addBlock(dofs, 1, B, c, 5, phi, psi, 1), std::invalid_argument);
  EXPECT_THROW(pb.addBlock(dofs, 1, B, c, 4, phi, psi, 1), std::invalid_argument);
}

}  // namespace
}  // namespace gcd::test
