// 3D steps against answers written in the tests: collisions (momentum, restitution (1 - theta)/theta), a
// sphere at rest on a floor and on three spheres (statics), rolling and sliding on a tilted floor (the
// textbook accelerations, no sideways drift), a planar scene against the 2D solver, random packings checked
// by their optimality conditions, the other contact models, the static limit, bad input.
#include "SphereTestScenes.hpp"
#include "TestScenes.hpp"

#include "InputError.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace gcd::test {
namespace {

SphereScene twoSpheres(const Vec3& normal, const Vec3& velA, double frictionAngle = 0.5) {
  SphereScene scene;
  scene.spheres.push_back(makeSphere(1, Vec3::Zero(), 1.0, 1.0, frictionAngle));
  scene.spheres.push_back(makeSphere(2, 2.0 * normal.normalized(), 1.0, 1.0, frictionAngle));
  scene.spheres[0].vel = velA;
  return scene;
}

class HeadOn : public ::testing::TestWithParam<double> {};

TEST_P(HeadOn, RestitutionAndMomentum) {
  const double theta = GetParam();
  SphereScene scene = twoSpheres(Vec3(1, 0, 0), Vec3(5, 0, 0));
  scene.spheres[1].vel = Vec3(-5, 0, 0);
  StepSettings s;
  s.dt = 0.1;
  s.theta = theta;
  s.solver.tolerance = 1e-10;
  SphereDynamics dyn(s);
  const SphereStepResult r = dyn.step(scene);
  ASSERT_EQ(r.solve.status, SolverStatus::Solved);
  const Vec3 va = r.spheres[0].vel, vb = r.spheres[1].vel;
  EXPECT_LT((va + vb).norm(), 1e-9);  // equal masses: total momentum zero
  EXPECT_NEAR(va.x() - vb.x(), -(1 - theta) / theta * 10.0, 1e-6);
  EXPECT_LT(va.tail<2>().norm() + r.spheres[0].angVel.norm(), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Theta, HeadOn, ::testing::Values(0.5, 2.0 / 3.0, 1.0));

TEST(SpherePhysics, ObliqueFrictionlessCollision) {
  // A hits B (at rest, touching along n) with v: only the normal component is exchanged; theta = 1/2 is
  // elastic (v_A' = v - (v.n) n, v_B' = (v.n) n), theta = 1 perfectly inelastic (halves).
  const Vec3 n = Vec3(1, 1, 1).normalized(), v(5, -1, 0.5);
  for (double theta : {0.5, 1.0}) {
    SphereScene scene = twoSpheres(n, v, 0.0);
    StepSettings s;
    s.dt = 0.1;
    s.theta = theta;
    s.model = ContactModel::Frictionless;
    s.solver.tolerance = 1e-10;
    SphereDynamics dyn(s);
    const SphereStepResult r = dyn.step(scene);
    ASSERT_EQ(r.solve.status, SolverStatus::Solved);
    const double e = (1 - theta) / theta, vn = v.dot(n);
    EXPECT_LT((r.spheres[0].vel - (v - 0.5 * (1 + e) * vn * n)).norm(), 1e-6) << "theta " << theta;
    EXPECT_LT((r.spheres[1].vel - 0.5 * (1 + e) * vn * n).norm(), 1e-6) << "theta " << theta;
    EXPECT_LT((r.spheres[0].vel + r.spheres[1].vel - v).norm(), 1e-9);  // momentum
  }
}

TEST(SpherePhysics, ObliqueFrictionalCollisionConservesMomentum) {
  // With friction the impulse has a tangential part too: linear momentum is conserved, angular momentum
  // about the contact point as well (each sphere's spin balances its tangential impulse).
  const Vec3 n = Vec3(1, 0.3, -0.2).normalized(), v(4, 2, -1);
  SphereScene scene = twoSpheres(n, v, 0.5);
  StepSettings s;
  s.dt = 0.1;
  s.solver.tolerance = 1e-10;
  SphereDynamics dyn(s);
  const SphereStepResult r = dyn.step(scene);
  ASSERT_EQ(r.solve.status, SolverStatus::Solved);
  EXPECT_LT((r.spheres[0].vel + r.spheres[1].vel - v).norm(), 1e-9);
  // Angular momentum about the origin: m x x v + J omega, before and after (no external torque).
  const auto angular = [&](const std::vector<SphereState>& st, const SphereScene& sc) {
    Vec3 h = Vec3::Zero();
    for (size_t i = 0; i < st.size(); ++i) h += sc.spheres[i].mass * st[i].pos.cross(st[i].vel) + sc.spheres[i].inertia * st[i].angVel;
    return h;
  };
  std::vector<SphereState> before(2);
  for (int i = 0; i < 2; ++i) before[i] = {scene.spheres[i].pos, scene.spheres[i].ori, scene.spheres[i].vel, scene.spheres[i].angVel};
  // Impulses act at one point: compare at the start positions with the step's mean velocity (theta = 1:
  // the new one) — m x0 x v + J omega is conserved by the impulse balance.
  std::vector<SphereState> after = r.spheres;
  for (int i = 0; i < 2; ++i) after[i].pos = scene.spheres[i].pos;
  EXPECT_LT((angular(after, scene) - angular(before, scene)).norm(), 1e-8 * scene.spheres[0].mass * v.norm());
  EXPECT_GT(r.spheres[0].angVel.norm(), 1e-3);  // friction acted
  ASSERT_EQ(r.contacts.size(), 1u);
  EXPECT_LE(r.contacts[0].q.norm(), r.contacts[0].mu * r.contacts[0].p * (1 + 1e-6));
}

// An oblique frictional impact of a spinning sphere on a fixed sphere, against the rigid-body answer (theta = 1,
// as FrictionalImpact in PhysicsTest.cpp, in 3D): the normal impulse m jn stops the approach; the tangential one
// m jt stops the contact point's tangential slip u_t, jt = -u_t / (1 + 1/k) (k = J / m r^2), when |jt| <= mu jn,
// else jt = -mu jn u_t / |u_t| (a fixed target: the slip keeps its direction); the spin about the normal is
// untouched. Coulomb friction (nu = 0, rigid) sticking and sliding, and the associated SOCP where it sticks.
TEST(SpherePhysics, ObliqueImpactOnAFixedSphereMatchesTheRigidImpulses) {
  const Vec3 n = Vec3(-0.4, 0.3, 1.0).normalized();  // from the fixed sphere to the moving one
  const Vec3 v0(2.0, -0.5, -1.0), w0(0.7, 2.5, -1.2);
  for (const auto& [mu, dilation] : {std::pair{0.02, 0.0}, std::pair{0.6, 0.0}, std::pair{0.6, -1.0}}) {
    SphereScene scene;
    scene.spheres.push_back(makeSphere(3, 2.0 * n, 1.0, 1.0, std::atan(mu)));
    scene.spheres.push_back(makeSphere(4, Vec3::Zero(), 1.0, 1.0, std::atan(mu)));
    scene.spheres[1].blocked = kSphereDofAll;
    scene.spheres[0].vel = v0;
    scene.spheres[0].angVel = w0;
    StepSettings s;
    s.dt = 1e-3;
    s.dilation = dilation;
    s.tangentialCompliance = 0.0;
    s.solver.tolerance = 1e-10;
    SphereDynamics dyn(s);
    const SphereStepResult r = dyn.step(scene);
    ASSERT_EQ(r.solve.status, SolverStatus::Solved) << "mu " << mu;
    const Sphere& a = scene.spheres[0];
    const double k = a.inertia / (a.mass * a.radius * a.radius);
    const double jn = -v0.dot(n);
    ASSERT_GT(jn, 0.0);
    const Vec3 u = v0 + w0.cross(-a.radius * n);
    const Vec3 ut = u - u.dot(n) * n;
    Vec3 jt = -ut / (1.0 + 1.0 / k);
    const bool sticks = jt.norm() <= mu * jn;
    if (!sticks) jt = -mu * jn * ut.normalized();
    const Vec3 v = v0 + jn * n + jt;
    const Vec3 w = w0 + (-a.radius * n).cross(jt) / (k * a.radius * a.radius);
    EXPECT_LT((r.spheres[0].vel - v).norm(), 1e-6 * v0.norm()) << "mu " << mu << (sticks ? " sticking" : " sliding");
    EXPECT_LT((r.spheres[0].angVel - w).norm() * a.radius, 1e-6 * v0.norm()) << "mu " << mu;
    EXPECT_NEAR(r.spheres[0].angVel.dot(n), w0.dot(n), 1e-9);  // no twist from the contact
    EXPECT_EQ(sticks, mu > 0.1) << "mu " << mu;                  // the cases cover both
    ASSERT_EQ(r.contacts.size(), 1u);
    EXPECT_NEAR(r.contacts[0].p * s.dt, a.mass * jn, 1e-6 * a.mass * v0.norm());
  }
}

// A sphere rolling on top of a fixed sphere a thousand times larger rolls on as on a floor (blocked grains do
// not set the step's units, scaleGrains; before, one step stopped it).
TEST(SpherePhysics, RollsOnAMuchLargerFixedSphere) {
  const double r = 1.0, R = 1000.0, v0 = 1.0, g = 9.81;
  SphereScene scene;
  scene.spheres.push_back(makeSphere(0, Vec3(0.0, 0.0, r), r, 2.0, std::atan(0.5)));
  scene.spheres.push_back(makeSphere(1, Vec3(0.0, 0.0, -R), R, 2.0, std::atan(0.5)));
  scene.spheres[1].blocked = kSphereDofAll;
  scene.spheres[0].vel = Vec3(v0, 0.0, 0.0);
  scene.spheres[0].angVel = Vec3(0.0, v0 / r, 0.0);  // rolling along x without slip
  StepSettings s;
  s.dt = 0.01;
  s.gravity = Vec3(0, 0, -g);
  s.solver.tolerance = 1e-10;
  SphereDynamics dyn(s);
  const SphereStepResult res = dyn.step(scene);
  ASSERT_EQ(res.solve.status, SolverStatus::Solved);
  EXPECT_NEAR(res.spheres[0].vel.x(), v0, 1e-4 * v0);
  EXPECT_NEAR(res.spheres[0].angVel.y() * r, res.spheres[0].vel.x(), 1e-6 * v0);
  EXPECT_NEAR(res.spheres[0].vel.z(), 0.0, 1e-4 * v0);
  ASSERT_EQ(res.contacts.size(), 1u);
  EXPECT_NEAR(res.contacts[0].p, scene.spheres[0].mass * g, 1e-3 * scene.spheres[0].mass * g);
}

TEST(SpherePhysics, SphereAtRestOnAFloorCarriesItsWeight) {
  for (StepMode mode : {StepMode::Dynamic, StepMode::Static}) {
    SphereScene scene;
    scene.spheres.push_back(makeSphere(1, Vec3(0.3, -0.2, 0.5), 0.5));
    scene.walls.push_back(makePlane(9, Vec3::Zero(), Vec3(0, 0, 1)));
    StepSettings s;
    s.dt = 0.02;
    s.mode = mode;
    s.gravity = Vec3(0, 0, -9.81);
    s.solver.tolerance = 1e-10;
    if (mode == StepMode::Static) {
      s.gravity = Vec3::Zero();
      scene.spheres[0].force = Vec3(0, 0, -9.81 * scene.spheres[0].mass);
    }
    SphereDynamics dyn(s);
    for (int k = 0; k < 10; ++k) {
      const SphereStepResult r = dyn.step(scene);
      ASSERT_EQ(r.solve.status, SolverStatus::Solved);
      ASSERT_EQ(r.contacts.size(), 1u);
      EXPECT_NEAR(r.contacts[0].p, scene.spheres[0].mass * 9.81, 1e-6 * scene.spheres[0].mass * 9.81);
      EXPECT_LT(r.contacts[0].q.norm(), 1e-6);
      SphereDynamics::apply(r, scene);
    }
    EXPECT_NEAR(scene.spheres[0].pos.z(), 0.5, 1e-7);
    EXPECT_LT((scene.spheres[0].pos.head<2>() - Vec2(0.3, -0.2)).norm(), 1e-9);
  }
}

TEST(SpherePhysics, SphereOnThreeSpheresByStatics) {
  // Three fixed spheres of radius 1 touching in a triangle of side 2; a fourth on top. Frictionless, statics
  // determines the forces: each contact carries m g / (3 n_z), n_z = sqrt(2/3). With friction the support is
  // statically indeterminate (tangential forces can share the load): the three contacts are still equal by
  // symmetry and balance the weight together, inside the cone, and nothing moves.
  SphereScene scene;
  for (int k = 0; k < 3; ++k) {
    const double a = 2 * kPi3 * k / 3;
    Sphere base = makeSphere(k, Vec3(2 / std::sqrt(3.0) * std::cos(a), 2 / std::sqrt(3.0) * std::sin(a), 1.0), 1.0);
    base.blocked = kSphereDofAll;
    scene.spheres.push_back(base);
  }
  scene.spheres.push_back(makeSphere(3, Vec3(0, 0, 1 + std::sqrt(8.0 / 3.0)), 1.0));
  const double weight = scene.spheres[3].mass * 9.81;
  for (ContactModel model : {ContactModel::Frictionless, ContactModel::Rolling}) {
    StepSettings s;
    s.dt = 0.05;
    s.gravity = Vec3(0, 0, -9.81);
    s.model = model;
    s.solver.tolerance = 1e-10;
    SphereDynamics dyn(s);
    const SphereStepResult r = dyn.step(scene);
    ASSERT_EQ(r.solve.status, SolverStatus::Solved);
    std::vector<const SphereContactResult*> top;
    for (const SphereContactResult& c : r.contacts)
      if (c.indexB == 3 || c.indexA == 3) top.push_back(&c);
    ASSERT_EQ(top.size(), 3u);
    Vec3 total = Vec3::Zero();  // contact forces on the top sphere (index b of each pair)
    for (const SphereContactResult* c : top) {
      total += c->p * c->normal + c->q;
      EXPECT_NEAR(c->p, top[0]->p, 1e-6 * weight);
      EXPECT_NEAR(c->q.norm(), top[0]->q.norm(), 1e-6 * weight);
      EXPECT_LE(c->q.norm(), c->mu * c->p * (1 + 1e-9) + 1e-12);
      if (model == ContactModel::Frictionless) {
        EXPECT_NEAR(c->p, weight / (3 * std::sqrt(2.0 / 3.0)), 1e-7 * weight);
        EXPECT_EQ(c->q, Vec3::Zero());
      }
    }
    EXPECT_LT((total - Vec3(0, 0, weight)).norm(), 1e-7 * weight);
    EXPECT_LT((r.spheres[3].pos - scene.spheres[3].pos).norm(), 1e-8);
  }
}

// A sphere on a floor with gravity tilted by beta towards the oblique direction u, below the threshold
// tan(beta) = 7/2 mu: it rolls with a = 5/7 g sin(beta) = g sin(beta) / (1 + J / (m r^2)), omega = e_z x v / r,
// and never drifts sideways or lifts off.
class TiltedFloorRolling : public ::testing::TestWithParam<std::pair<double, double>> {};

struct TiltedFloor {
  SphereScene scene;
  StepSettings settings;
  Vec3 u = Vec3(std::cos(0.6), std::sin(0.6), 0.0);  // downhill, oblique to the axes
  Vec3 side = Vec3::UnitZ().cross(Vec3(std::cos(0.6), std::sin(0.6), 0.0));
  double g = 9.81;
  TiltedFloor(double beta, double mu) {
    scene.spheres.push_back(makeSphere(1, Vec3(0, 0, 0.5), 0.5, 1.0, std::atan(mu)));
    scene.walls.push_back(makePlane(9, Vec3::Zero(), Vec3(0, 0, 1), std::atan(mu)));
    settings.dt = 0.01;
    settings.gravity = g * (std::sin(beta) * u - std::cos(beta) * Vec3::UnitZ());
    settings.solver.tolerance = 1e-10;
  }
};

TEST_P(TiltedFloorRolling, RollsWithFiveSeventhsOfGSinBeta) {
  const auto [betaDeg, mu] = GetParam();
  const double beta = betaDeg * kPi3 / 180;
  ASSERT_LT(std::tan(beta), 3.5 * mu);
  TiltedFloor f(beta, mu);
  SphereDynamics dyn(f.settings);
  const double a = 5.0 / 7.0 * f.g * std::sin(beta);
  const int steps = 20;
  for (int k = 0; k < steps; ++k) {
    const SphereStepResult r = dyn.step(f.scene);
    ASSERT_EQ(r.solve.status, SolverStatus::Solved) << "step " << k;
    const SphereContactResult& c = r.contacts[0];
    EXPECT_NEAR(c.p, f.scene.spheres[0].mass * f.g * std::cos(beta), 1e-6 * f.scene.spheres[0].mass * f.g);
    EXPECT_EQ(c.state, ContactState::Sticking);
    EXPECT_LT(c.slip.norm(), 1e-8);
    SphereDynamics::apply(r, f.scene);
  }
  const Sphere& sp = f.scene.spheres[0];
  const double t = steps * f.settings.dt;
  EXPECT_NEAR(sp.vel.dot(f.u), a * t, 1e-6 * a * t);  // theta = 1: exact for a constant acceleration
  EXPECT_LT(std::abs(sp.vel.dot(f.side)) + std::abs(sp.vel.z()), 1e-7 * a * t);
  EXPECT_NEAR(sp.pos.z(), 0.5, 1e-8);
  EXPECT_LT((sp.angVel - Vec3::UnitZ().cross(sp.vel) / sp.radius).norm(), 1e-6 * sp.vel.norm() / sp.radius);
}

INSTANTIATE_TEST_SUITE_P(Beta, TiltedFloorRolling,
                         ::testing::Values(std::make_pair(20.0, 0.5), std::make_pair(55.0, 0.5),
                                           std::make_pair(10.0, 0.1)));

// Above the threshold it slides on the cone, |q| = mu p, along the slope: q opposes u, no sideways force or
// drift. The associated rule (eq. 20) opens the sliding contact by mu |slip|, so the normal force is the
// weight's component plus the push of that dilation, p = m g cos(beta) + m mu |slip| / (theta dt^2), and
// Newton's law along the slope is m a = m g sin(beta) - mu p (the Coulomb answer g (sin(beta) - mu cos(beta))
// is the non-associated rule's, nu = 0). The friction torque r mu p spins it up about e_z x u.
class TiltedFloorSliding : public ::testing::TestWithParam<std::pair<double, double>> {};

TEST_P(TiltedFloorSliding, SlidesOnTheConeWithTheAssociatedDilation) {
  const auto [betaDeg, mu] = GetParam();
  const double beta = betaDeg * kPi3 / 180;
  ASSERT_GT(std::tan(beta), 3.5 * mu);
  TiltedFloor f(beta, mu);
  const Sphere& sp = f.scene.spheres[0];
  SphereDynamics dyn(f.settings);
  const SphereStepResult r = dyn.step(f.scene);
  ASSERT_EQ(r.solve.status, SolverStatus::Solved);
  const SphereContactResult& c = r.contacts[0];
  const double dt = f.settings.dt, m = sp.mass;
  EXPECT_EQ(c.state, ContactState::Sliding);
  EXPECT_NEAR(c.q.norm(), mu * c.p, 1e-6 * c.p);
  EXPECT_LT(c.q.dot(f.side), 1e-9 * c.p);
  EXPECT_LT((c.q / c.q.norm() - f.u).norm(), 1e-8);  // the force on the sphere is -q: up the slope
  EXPECT_NEAR(c.closing, -mu * c.slip.norm(), 1e-12);  // eq. (20) on the first step (g0 = 0)
  EXPECT_NEAR(c.p, m * f.g * std::cos(beta) + m * mu * c.slip.norm() / (dt * dt), 1e-6 * m * f.g);
  const SphereState& o = r.spheres[0];
  EXPECT_NEAR(m * o.vel.dot(f.u) / dt, m * f.g * std::sin(beta) - mu * c.p, 1e-6 * m * f.g);
  EXPECT_LT(std::abs(o.vel.dot(f.side)), 1e-9);
  EXPECT_LT((sp.inertia * o.angVel / dt - sp.radius * mu * c.p * Vec3::UnitZ().cross(f.u)).norm(),
            1e-6 * m * f.g * sp.radius);
  EXPECT_GT(o.vel.dot(f.u) - o.angVel.norm() * sp.radius, 1e-3);  // the contact point slips
}

// Over many steps the associated sliding sphere rides on its dilation: every step ends with the gap equal to
// mu |slip| (the cone's boundary, g0 - closing = mu |slip|), so the sphere stands off the floor by a distance
// that grows with its speed. Momentum along u and along the floor normal gives m d(v_u + mu v_n) =
// m g (sin(beta) - mu cos(beta)) dt, because the friction impulse is mu times the normal impulse (and so also
// in any step without contact): the combination v_u + mu v_n accelerates at Coulomb's g (sin(beta) -
// mu cos(beta)) at every step. With |v_n| <= mu v_u the slope velocity lies within [1/(1 + mu^2),
// 1/(1 - mu^2)] of Coulomb's a t; it never drifts sideways and never enters the floor.
TEST_P(TiltedFloorSliding, SlidesAtCoulombsRateOverManySteps) {
  const auto [betaDeg, mu] = GetParam();
  const double beta = betaDeg * kPi3 / 180;
  TiltedFloor f(beta, mu);
  SphereDynamics dyn(f.settings);
  const double a = f.g * (std::sin(beta) - mu * std::cos(beta)), dt = f.settings.dt;
  const int steps = 150;
  int sliding = 0;
  for (int k = 1; k <= steps; ++k) {
    const SphereStepResult r = dyn.step(f.scene);
    ASSERT_EQ(r.solve.status, SolverStatus::Solved) << "step " << k;
    ASSERT_EQ(r.contacts.size(), 1u);
    const double standOff = mu * r.contacts[0].slip.norm();
    sliding += r.contacts[0].state == ContactState::Sliding;
    SphereDynamics::apply(r, f.scene);
    const Sphere& sp = f.scene.spheres[0];
    const double t = k * dt, vu = sp.vel.dot(f.u), vn = sp.vel.z();
    ASSERT_NEAR(vu + mu * vn, a * t, 1e-6 * a * t) << "step " << k;
    ASSERT_LT(std::abs(sp.vel.dot(f.side)), 1e-9 * a * t) << "step " << k;
    ASSERT_NEAR(sp.pos.z() - 0.5, standOff, 1e-8) << "step " << k;
    ASSERT_LE(std::abs(vn), mu * vu * (1 + 1e-6) + f.g * dt) << "step " << k;
    ASSERT_GT(vu, a * t / (1 + mu * mu) - f.g * dt) << "step " << k;
    ASSERT_LT(vu, a * t / (1 - mu * mu) + f.g * dt) << "step " << k;
  }
  EXPECT_EQ(sliding, steps);
}

INSTANTIATE_TEST_SUITE_P(Beta, TiltedFloorSliding,
                         ::testing::Values(std::make_pair(45.0, 0.2), std::make_pair(70.0, 0.3)));

// Spheres with centres in z = 0, moving in the plane under gravity in the plane: the 3D step gives the 2D
// solver's answer for discs with the same masses and inertias.
TEST(SpherePhysics, PlanarSceneMatchesTheTwoDimensionalSolver) {
  const Scene discs = randomPacking(120, 5, 1.0);
  SphereScene spheres;
  for (const Disc& d : discs.discs) {
    Sphere s = makeSphere(d.id, Vec3(d.pos.x(), d.pos.y(), 0.0), d.radius, 1.0, d.frictionAngle);
    s.mass = d.mass;
    s.inertia = d.inertia;
    s.vel = Vec3(d.vel.x(), d.vel.y(), 0.0);
    s.angVel = Vec3(0, 0, d.angVel);
    spheres.spheres.push_back(s);
  }
  for (const Wall& w : discs.walls) {
    Plane p = makePlane(w.id, Vec3(w.point.x(), w.point.y(), 0.0), Vec3(w.normal.x(), w.normal.y(), 0.0),
                        w.frictionAngle);
    spheres.walls.push_back(p);
  }
  StepSettings s = packingStep();
  s.solver.tolerance = 1e-10;
  s.solver.acceptableTolerance = 1e-8;
  ContactDynamics two(s);
  SphereDynamics three(s);
  const StepResult a = two.step(discs);
  const SphereStepResult b = three.step(spheres);
  ASSERT_TRUE(a.solved());
  ASSERT_TRUE(b.solved()) << toString(b.solve.status);
  const double L = a.lengthScale;
  double dPos = 0, dVel = 0, dSpin = 0, outOfPlane = 0;
  for (size_t i = 0; i < discs.discs.size(); ++i) {
    dPos = std::max(dPos, (b.spheres[i].pos.head<2>() - a.discs[i].pos).norm() / L);
    dVel = std::max(dVel, (b.spheres[i].vel.head<2>() - a.discs[i].vel).norm());
    dSpin = std::max(dSpin, std::abs(b.spheres[i].angVel.z() - a.discs[i].angVel) * discs.discs[i].radius);
    outOfPlane = std::max({outOfPlane, std::abs(b.spheres[i].pos.z()) / L, b.spheres[i].angVel.head<2>().norm()});
  }
  EXPECT_LT(dPos, 1e-6);
  EXPECT_LT(dVel, 1e-4);
  EXPECT_LT(dSpin, 1e-4);
  EXPECT_LT(outOfPlane, 1e-9);
}

class SphereRandomPacking : public ::testing::TestWithParam<int> {};

TEST_P(SphereRandomPacking, SatisfiesKktConeAndNonPenetration) {
  const int n = GetParam();
  const SphereScene scene = randomSpherePacking(n, 7, 1.0);
  const StepSettings s = sphereStep();
  SphereDynamics dyn(s);
  const SphereStepResult r = dyn.step(scene);
  ASSERT_EQ(r.solve.status, SolverStatus::Solved) << r.solve.residual;
  EXPECT_LE(r.solve.iterations, 30);
  const SphereKktReport k = checkSphereKkt(scene, s, r);
  EXPECT_LT(k.equilibrium, 1e-5) << k.worst;
  EXPECT_LT(k.penetration, 1e-5);
  EXPECT_LT(k.cone, 1e-9);
  EXPECT_LT(k.complementarity, 1e-4);
  // Zero duality gap, contact by contact: p (g0 - closing) - q . slip (the cones' s'z) sums to ~0.
  double gap = 0, work = 0;
  int sliding = 0, sticking = 0;
  for (const SphereContactResult& c : r.contacts) {
    gap += c.p * (c.gap - c.closing) - c.q.dot(c.slip);
    work += c.p * r.lengthScale;
    sliding += c.state == ContactState::Sliding;
    sticking += c.state == ContactState::Sticking;
  }
  EXPECT_LT(std::abs(gap), 1e-5 * work);
  EXPECT_GT(sliding, 0);
  EXPECT_GT(sticking, 0);
  EXPECT_LT(r.maxOverlap, 1e-4);
}

INSTANTIATE_TEST_SUITE_P(Sizes, SphereRandomPacking, ::testing::Values(100, 500, 2000));

TEST(SpherePhysics, RotationsLockedAndFrictionlessModels) {
  const SphereScene scene = randomSpherePacking(200, 3, 1.0);
  {
    StepSettings s = sphereStep();
    s.model = ContactModel::RotationsLocked;
    SphereDynamics dyn(s);
    const SphereStepResult r = dyn.step(scene);
    ASSERT_EQ(r.solve.status, SolverStatus::Solved);
    for (size_t i = 0; i < scene.spheres.size(); ++i) {
      EXPECT_EQ(r.spheres[i].angVel, Vec3::Zero());
      EXPECT_TRUE(r.spheres[i].ori.isApprox(scene.spheres[i].ori, 1e-15));
    }
    const SphereKktReport k = checkSphereKkt(scene, s, r);
    EXPECT_LT(k.equilibrium, 1e-5) << k.worst;
    EXPECT_LT(k.cone, 1e-9);
  }
  {
    StepSettings s = sphereStep();
    s.model = ContactModel::Frictionless;
    SphereDynamics dyn(s);
    const SphereStepResult r = dyn.step(scene);
    ASSERT_EQ(r.solve.status, SolverStatus::Solved);
    for (const SphereContactResult& c : r.contacts) EXPECT_EQ(c.q, Vec3::Zero());
    for (size_t i = 0; i < scene.spheres.size(); ++i)  // spins are ballistic: unchanged
      EXPECT_LT((r.spheres[i].angVel - scene.spheres[i].angVel).norm(), 1e-12);
    const SphereKktReport k = checkSphereKkt(scene, s, r);
    EXPECT_LT(k.equilibrium, 1e-5) << k.worst;
  }
}

// The increment is a rotation in the global frame, applied on the left of the orientation (as YADE's
// NewtonIntegrator does): a non-trivial starting orientation tells dq * q from q * dq.
TEST(SpherePhysics, OrientationTurnsByTheRotationIncrement) {
  SphereScene scene;
  scene.spheres.push_back(makeSphere(1, Vec3::Zero(), 1.0));
  const Quat start(Eigen::AngleAxisd(0.7, Vec3(1, 1, 0).normalized()));
  scene.spheres[0].ori = start;
  scene.spheres[0].angVel = Vec3(0, 0, 2.0);
  StepSettings s;
  s.dt = 0.25;
  SphereDynamics dyn(s);
  const SphereStepResult r = dyn.step(scene);
  ASSERT_TRUE(r.solved());
  const Quat expected = Quat(Eigen::AngleAxisd(0.5, Vec3::UnitZ())) * start;
  EXPECT_TRUE(r.spheres[0].ori.isApprox(expected, 1e-12));
  EXPECT_FALSE(r.spheres[0].ori.isApprox(start * Quat(Eigen::AngleAxisd(0.5, Vec3::UnitZ())), 1e-3));
  EXPECT_NEAR(r.spheres[0].ori.norm(), 1.0, 1e-15);
}

TEST(SpherePhysics, StaticLimitPlatenAndMechanism) {
  // A sphere between the floor and a force-controlled top platen: both contacts carry the platen's force.
  SphereScene scene;
  scene.spheres.push_back(makeSphere(1, Vec3(0, 0, 1), 1.0));
  scene.walls.push_back(makePlane(8, Vec3::Zero(), Vec3(0, 0, 1)));
  Plane top = makePlane(9, Vec3(0, 0, 2), Vec3(0, 0, -1));
  top.forceControlled = true;
  top.force = 10.0;
  scene.walls.push_back(top);
  StepSettings s;
  s.dt = 1.0;
  s.mode = StepMode::Static;
  SphereDynamics dyn(s);
  const SphereStepResult r = dyn.step(scene);
  ASSERT_EQ(r.solve.status, SolverStatus::Solved);
  for (const SphereContactResult& c : r.contacts) EXPECT_NEAR(c.p, 10.0, 1e-5);
  EXPECT_NEAR(r.wallPoints[1].z(), 2.0, 1e-5);
  EXPECT_NEAR(r.wallForces[1].z(), 10.0, 1e-5);
  // Pushed sideways on a frictionless floor with nothing to hold it: a mechanism.
  SphereScene loose;
  loose.spheres.push_back(makeSphere(1, Vec3(0, 0, 1), 1.0, 1.0, 0.0));
  loose.spheres[0].force = Vec3(1.0, 0.0, -1.0);
  loose.walls.push_back(makePlane(8, Vec3::Zero(), Vec3(0, 0, 1), 0.0));
  SphereDynamics stat(s);
  const SphereStepResult m = stat.step(loose);
  EXPECT_EQ(m.solve.status, SolverStatus::Unbounded);
  EXPECT_TRUE(m.spheres.empty());
}

std::string errorOf(const SphereScene& scene, const StepSettings& s = sphereStep()) {
  try {
    SphereDynamics dyn(s);
    dyn.step(scene);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SpherePhysics, BadInputNamesTheSphereAndTheRange) {
  SphereScene ok;
  ok.spheres.push_back(makeSphere(7, Vec3(0, 0, 1), 0.5));
  ok.spheres.push_back(makeSphere(42, Vec3(2, 0, 1), 0.5));
  ok.walls.push_back(makePlane(3, Vec3::Zero(), Vec3(0, 0, 1)));
  EXPECT_EQ(errorOf(ok), "");
  const auto expectMentions = [](const std::string& message, std::initializer_list<const char*> words) {
    ASSERT_FALSE(message.empty());
    for (const char* w : words) EXPECT_NE(message.find(w), std::string::npos) << message << " lacks " << w;
  };
  SphereScene a = ok;
  a.spheres[1].pos.y() = std::nan("");
  expectMentions(errorOf(a), {"sphere 42", "pos[1]", "finite"});
  a = ok;
  a.spheres[0].radius = -1;
  expectMentions(errorOf(a), {"sphere 7", "radius", "(0, inf)"});
  a = ok;
  a.spheres[1].inertia = 0;
  expectMentions(errorOf(a), {"sphere 42", "inertia"});
  a = ok;
  a.spheres[0].ori.coeffs() *= 2.0;
  expectMentions(errorOf(a), {"sphere 7", "|ori|", "unit quaternion"});
  a = ok;
  a.spheres[0].blocked = 64;
  expectMentions(errorOf(a), {"sphere 7", "blocked", "[0, 63]"});
  a = ok;
  a.spheres[1].pos = Vec3(0.1, 0, 1);  // overlap 0.9 > radius 0.5
  expectMentions(errorOf(a), {"sphere 7", "sphere 42", "overlap by", "smaller radius"});
  a = ok;
  a.spheres[0].pos.z() = -0.2;  // crosses the floor by 0.7
  expectMentions(errorOf(a), {"sphere 7", "crosses wall 3", "its radius"});
  a = ok;
  a.walls[0].normal = Vec3::Zero();
  expectMentions(errorOf(a), {"wall 3", "|normal|"});
  StepSettings nonAssociated = sphereStep();
  nonAssociated.dilation = std::nan("");
  expectMentions(errorOf(ok, nonAssociated), {"dilation", "[0, inf)"});
}

// The a posteriori check in 3D, for a pair that passes through each other within the step and ends apart: a
// sphere flying at a resting one fast enough to come out on the other side is stopped against it once the
// pair is added (theta = 1: the pair ends touching, displacements (3.0 +- 0.05) / 2 along the line of centres).
TEST(SpherePhysics, PairsThatPassThroughEachOtherWithinTheStepAreAdded) {
  SphereScene scene;
  const Vec3 dir = Vec3(1.0, 2.0, 2.0) / 3.0;
  scene.spheres.push_back(makeSphere(1, Vec3::Zero(), 0.5));
  scene.spheres.push_back(makeSphere(2, 1.05 * dir, 0.5));
  scene.spheres[0].vel = 30.0 * dir;
  StepSettings s = blindStep(0.1);
  const SphereStepResult blind = SphereDynamics(s).step(scene);
  ASSERT_TRUE(blind.solved());
  EXPECT_NEAR((blind.spheres[0].pos - 3.0 * dir).norm(), 0.0, 1e-8);
  EXPECT_NEAR(blind.maxOverlap, 2.0, 1e-8);  // the centres met on the way
  s.contacts.verifyRounds = 3;
  const SphereStepResult r = SphereDynamics(s).step(scene);
  ASSERT_TRUE(r.solved());
  EXPECT_EQ(r.addedContacts, 1);
  EXPECT_LT(r.maxOverlap, 1e-6);
  EXPECT_NEAR((r.spheres[1].pos - r.spheres[0].pos).norm(), 1.0, 1e-6);  // touching, sphere 1 still behind
  EXPECT_NEAR((r.spheres[0].vel - 15.25 * dir).norm(), 0.0, 1e-6);
  EXPECT_NEAR((r.spheres[1].vel - 14.75 * dir).norm(), 0.0, 1e-6);
}

// The reserve in 3D (ContactSettings::programReach; ContactDynamicsTest has the 2D column): a collapsing block
// of spheres, one side wall removed, in long steps. Associated (at 1e-9): the same positions (to 5e-7 L) and
// potential contacts as with the whole potential set in the program, the reserve open with no force, and the
// full model's KKT conditions on every listed pair. Non-associated (nu = 0.2, default tolerance): the flow rule
// on every listed pair (SphereStepResult::penetration). Without the re-solves a reserve pair's constraint is
// violated by 0.26-0.48 (associated) and up to 1.2 mean radii (nu = 0.2), the positions off by up to 0.46 L.
TEST(SpherePhysics, TheReserveGivesTheAnswerOfTheWholePotentialSet) {
  SphereDepositionSpec spec;
  spec.count = 300;
  spec.width = 6.0;
  spec.depth = 6.0;
  spec.seed = 3;
  const SphereScene start = [&] {
    SphereScene s = depositedSphereBox(spec);
    s.walls.pop_back();  // a side wall opens
    return s;
  }();
  for (const double nu : {-1.0, 0.2}) {
    SphereScene scene = start;
    StepSettings reserved = sphereStep();
    reserved.dt = 0.4;
    reserved.dilation = nu;
    if (nu < 0) reserved.solver.tolerance = 1e-9;  // the force form's directions stop near 1e-8 of the motion
    reserved.contacts.verifyOverlap = 1e-7;
    StepSettings whole = reserved;
    whole.contacts.programReach = whole.contacts.absoluteReach;
    SphereDynamics a(whole), b(reserved);
    int withReserve = 0, reSolved = 0;
    for (int step = 0; step < 6; ++step) {
      const SphereStepResult ra = a.step(scene);
      const SphereStepResult rb = b.step(scene);
      ASSERT_TRUE(ra.solved()) << nu << " " << step;
      ASSERT_TRUE(rb.solved()) << nu << " " << step;
      EXPECT_EQ(rb.potentialContacts, ra.potentialContacts) << step;
      withReserve += rb.reserveContacts > ra.potentialContacts / 2;
      reSolved += rb.reserveAdded > 0;
      for (size_t k = rb.contacts.size() - rb.reserveContacts; k < rb.contacts.size(); ++k) {
        EXPECT_EQ(rb.contacts[k].p, 0.0);
        EXPECT_EQ(rb.contacts[k].state, ContactState::Open);
      }
      EXPECT_LT(rb.penetration, 1e-6) << nu << " " << step;
      double dx = 0.0;
      for (size_t i = 0; i < scene.spheres.size(); ++i)
        dx = std::max(dx, (ra.spheres[i].pos - rb.spheres[i].pos).norm());
      if (nu < 0) {
        EXPECT_LT(dx, 1e-3 * rb.lengthScale) << step;
        const SphereKktReport k = checkSphereKkt(scene, reserved, rb);
        EXPECT_LT(k.penetration, 1e-6) << step;
        EXPECT_LT(k.equilibrium, 1e-5) << step;
      }
      SphereDynamics::apply(ra, scene);
    }
    EXPECT_GE(withReserve, 3) << nu;
    EXPECT_GE(reSolved, 1) << nu;
  }
}

}  // namespace
}  // namespace gcd::test
