// Non-associated sliding of spheres (nu < mu, down to Coulomb's nu = 0): the force form with second-order
// cones (LcpProblem::coneSizes), solved by the interior-point loop through LcpKkt.
#include "SphereTestScenes.hpp"

#include "FlowRuleCheck.hpp"
#include "InputError.hpp"
#include "assembly/SphereAssembler.hpp"
#include "solver/InteriorPointSolver.hpp"
#include "solver/ProblemIO.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace gcd::test {
namespace {

SphereAssembly assembleSpheres(const SphereScene& scene, const StepSettings& s, ConicProblem& conic, LcpProblem& lcp,
                               bool force) {
  SphereContactFinder finder;
  std::vector<SphereContact> contacts;
  finder.find(scene, sphereStepReach(scene, s), TriangulationKind::Regular, contacts);
  SphereAssembly as;
  assembleSphereStep(scene, s, contacts, as, conic, lcp, force);
  return as;
}

// A sphere of radius 0.25 (rotations locked) resting on a floor tilted by beta towards `down` (gravity
// rotated), mu = 0.4, rigid rule.
struct TiltedSphere {
  static constexpr double mu = 0.4, g = 9.81;
  SphereScene scene;
  StepSettings settings;
  TiltedSphere(double beta, const Vec3& down) {
    scene.spheres.push_back(makeSphere(0, Vec3(0.0, 0.0, 0.25), 0.25, 3.0, std::atan(mu)));
    scene.walls.push_back(makePlane(1, Vec3::Zero(), Vec3(0, 0, 1), std::atan(mu)));
    settings.dt = 0.02;
    settings.model = ContactModel::RotationsLocked;
    settings.gravity = g * std::sin(beta) * down - g * std::cos(beta) * Vec3::UnitZ();
    settings.solver.tolerance = 1e-10;
    settings.tangentialCompliance = 0.0;  // the rigid rule
  }
};

// nu = mu through the force form (Psi = Phi: the cone's kappa, UMFPACK) is the associated SOCP.
TEST(SphereNonAssociated, ForceFormWithNuEqualMuReproducesTheSocp) {
  const SphereScene scene = randomSpherePacking(200, 5, 1.0);
  StepSettings s = sphereStep();
  ConicProblem socp, unusedConic;
  LcpProblem lcp, unusedLcp;
  const SphereAssembly asSocp = assembleSpheres(scene, s, socp, unusedLcp, false);
  const SphereAssembly asLcp = assembleSpheres(scene, s, unusedConic, lcp, true);
  ASSERT_FALSE(asSocp.forceForm);
  ASSERT_TRUE(asLcp.forceForm);
  ASSERT_TRUE(lcp.hasCones());
  SolverSettings tight;
  tight.tolerance = 1e-9;
  InteriorPointSolver a(tight), b(tight);
  ConicSolution x;
  LcpSolution z;
  ASSERT_EQ(a.solve(socp, x).status, SolverStatus::Solved);
  const SolveInfo info = b.solve(lcp, z);
  ASSERT_EQ(info.status, SolverStatus::Solved) << info.residual << " after " << info.iterations;
  EXPECT_LT(info.iterations, 40);
  EXPECT_LT((x.y - z.y).lpNorm<Eigen::Infinity>(), 1e-5);  // in mean radii
  EXPECT_NEAR(socp.objective(z.y), socp.objective(x.y), 1e-7 * std::max(1.0, std::abs(socp.objective(x.y))));
  // The generalised contact forces agree: A' z = B' sigma (= f - H y).
  Eigen::VectorXd fq = Eigen::VectorXd::Zero(socp.n), fl = Eigen::VectorXd::Zero(socp.n);
  socp.multiplyTransposeAdd(x.z, fq);
  lcp.kinematicsTransposeAdd(z.sigma, fl);
  EXPECT_LT((fq - fl).lpNorm<Eigen::Infinity>(), 1e-5 * std::max(1.0, fq.lpNorm<Eigen::Infinity>()));
  // And through the step: nu just below mu takes the force form and lands on the SOCP's motion.
  s.solver.tolerance = 1e-9;
  s.tangentialCompliance = 0.0;
  StepSettings sl = s;
  sl.dilation = std::tan(0.5) * (1.0 - 1e-12);
  const SphereStepResult rq = SphereDynamics(s).step(scene), rl = SphereDynamics(sl).step(scene);
  ASSERT_TRUE(rq.solved() && rl.solved());
  for (size_t i = 0; i < scene.spheres.size(); ++i)
    EXPECT_LT((rq.spheres[i].pos - rl.spheres[i].pos).norm(), 1e-5 * rq.lengthScale) << "sphere " << i;
}

// Paper 3.2 / 4 in 3D: imposed tangential increments in an oblique direction in the static limit. The
// sphere lifts by nu du on the first increment (nu = 0: not at all); the force stays on the mu-cone,
// along the slip.
class SphereQuasiStaticSliding : public ::testing::TestWithParam<double> {};

TEST_P(SphereQuasiStaticSliding, LiftsByNuDuAlongTheSlip) {
  const double mu = 0.4, nu = GetParam(), du = 0.01;
  const Vec3 dir = Vec3(1.0, 2.0, 0.0).normalized();
  SphereScene scene;
  scene.spheres.push_back(makeSphere(0, Vec3(0.0, 0.0, 1.0), 1.0, 1.0, std::atan(mu)));
  scene.spheres[0].blocked = kSphereDofX | kSphereDofY;
  scene.spheres[0].vel = du * dir;
  scene.walls.push_back(makePlane(1, Vec3::Zero(), Vec3(0, 0, 1), std::atan(mu)));
  StepSettings s;
  s.dt = 1.0;
  s.mode = StepMode::Static;
  s.model = ContactModel::RotationsLocked;
  s.gravity = Vec3(0, 0, -9.81);
  s.dilation = nu;
  s.solver.tolerance = 1e-10;
  SphereDynamics dyn(s);
  const double weight = scene.spheres[0].mass * 9.81;
  for (int inc = 1; inc <= 3; ++inc) {
    const SphereStepResult r = dyn.step(scene);
    ASSERT_TRUE(r.solved()) << toString(r.solve.status);
    const double lift = r.spheres[0].pos.z() - scene.spheres[0].pos.z();
    EXPECT_NEAR(lift, inc == 1 ? nu * du : 0.0, 1e-8) << "increment " << inc;
    const SphereContactResult& c = r.contacts[0];
    EXPECT_NEAR(c.p, weight, 1e-5 * weight);
    EXPECT_NEAR(c.q.norm(), mu * c.p, 1e-6 * c.p);      // on the cone
    EXPECT_NEAR(c.q.normalized().dot(dir), 1.0, 1e-7);  // along the slip (the slip of a over the floor)
    EXPECT_NEAR(c.slip.dot(dir), du, 1e-9);
    EXPECT_EQ(c.state, ContactState::Sliding);
    SphereDynamics::apply(r, scene);
  }
}

INSTANTIATE_TEST_SUITE_P(Dilation, SphereQuasiStaticSliding, ::testing::Values(0.0, 0.01, 0.2));

// A sphere with rotations locked on a floor tilted by beta about an axis oblique to x and y (gravity rotated):
// Coulomb friction without dilation holds it below the friction angle (21.8 degrees) and lets it slide above
// with a = g (sin beta - mu cos beta) straight down the slope, without lift-off.
struct SphereInclineCase {
  double betaDegrees;
  bool slides;
};
class SphereZeroDilationIncline : public ::testing::TestWithParam<SphereInclineCase> {};

TEST_P(SphereZeroDilationIncline, RestsBelowAndSlidesAboveTheFrictionAngle) {
  const double mu = TiltedSphere::mu, g = TiltedSphere::g, beta = GetParam().betaDegrees * kPi3 / 180.0;
  const Vec3 down = Vec3(std::cos(0.6), std::sin(0.6), 0.0);  // downhill in the floor's plane
  TiltedSphere tilted(beta, down);
  SphereScene& scene = tilted.scene;
  StepSettings& s = tilted.settings;
  s.dilation = 0.0;
  SphereDynamics dyn(s);
  const double a = GetParam().slides ? g * (std::sin(beta) - mu * std::cos(beta)) : 0.0;
  const double m = scene.spheres[0].mass;
  for (int step = 1; step <= 10; ++step) {
    const SphereStepResult r = dyn.step(scene);
    ASSERT_TRUE(r.solved()) << toString(r.solve.status);
    const double t = step * s.dt;
    const SphereContactResult& c = r.contacts[0];
    const Vec3 v = r.spheres[0].vel;
    EXPECT_NEAR(v.dot(down), a * t, 1e-6 * g * t) << "step " << step;
    EXPECT_NEAR((v - v.dot(down) * down).norm(), 0.0, 1e-7 * g * t);  // no sideways drift, no lift-off speed
    EXPECT_NEAR(r.spheres[0].pos.z(), 0.25, 1e-9);
    EXPECT_NEAR(c.p, m * g * std::cos(beta), 1e-6 * m * g);
    if (GetParam().slides) {
      EXPECT_EQ(c.state, ContactState::Sliding);
      EXPECT_NEAR(c.q.norm(), mu * c.p, 1e-6 * c.p);
    } else {
      EXPECT_EQ(c.state, ContactState::Sticking);
      EXPECT_NEAR(c.q.norm(), m * g * std::sin(beta), 1e-6 * m * g);
      EXPECT_NEAR(c.slip.norm(), 0.0, 1e-8);
    }
    SphereDynamics::apply(r, scene);
  }
}

INSTANTIATE_TEST_SUITE_P(Slope, SphereZeroDilationIncline,
                         ::testing::Values(SphereInclineCase{15.0, false}, SphereInclineCase{21.0, false},
                                           SphereInclineCase{23.0, true}, SphereInclineCase{40.0, true}));

// The associated rule kicks the same sphere off a 40-degree slope (closing -mu |slip|); nu = 0 does not.
TEST(SphereNonAssociated, AssociatedInclineLiftsOffWhereZeroDilationDoesNot) {
  const double mu = TiltedSphere::mu;
  TiltedSphere tilted(40.0 * kPi3 / 180.0, Vec3::UnitY());
  const SphereScene& scene = tilted.scene;
  StepSettings& s = tilted.settings;
  const SphereStepResult assoc = SphereDynamics(s).step(scene);
  s.dilation = 0.0;
  const SphereStepResult coulomb = SphereDynamics(s).step(scene);
  ASSERT_TRUE(assoc.solved() && coulomb.solved());
  EXPECT_NEAR(assoc.contacts[0].closing, -mu * assoc.contacts[0].slip.norm(), 1e-9);
  EXPECT_GT(assoc.spheres[0].pos.z() - 0.25, 0.5 * mu * assoc.contacts[0].slip.norm());
  EXPECT_NEAR(coulomb.contacts[0].closing, 0.0, 1e-10);
  EXPECT_NEAR(coulomb.spheres[0].pos.z(), 0.25, 1e-10);
}

// The per-contact check in 3D (FlowRuleCheck.hpp) sees a friction force that is not along the slip: the
// sliding sphere's answer passes; with q turned in the tangent plane by an angle d (|q| and the dissipation
// q . slip barely changed, by 1 - cos d) it misses by |q x slip| / p_max = mu |slip| sin d in mean radii,
// linear in d.
TEST(SphereNonAssociated, FlowRuleCheckSeesAForceNotAlongTheSlip) {
  const double mu = TiltedSphere::mu;
  TiltedSphere tilted(40.0 * kPi3 / 180.0, Vec3(1.0, 2.0, 0.0).normalized());
  tilted.settings.dilation = 0.0;
  SphereStepResult r = SphereDynamics(tilted.settings).step(tilted.scene);
  ASSERT_TRUE(r.solved());
  const SphereContactResult c = r.contacts[0];
  ASSERT_EQ(c.state, ContactState::Sliding);
  EXPECT_LT(r.flowRuleResidual, 1e-8);
  for (const double d : {1e-3, 1e-2}) {
    r.contacts[0].q = Eigen::AngleAxisd(d, c.normal) * c.q;
    r.flowRuleResidual = r.penetration = r.coneResidual = 0.0;
    checkFlowRule(0.0, r);
    EXPECT_NEAR(r.flowRuleResidual, mu * c.slip.norm() * std::sin(d) / r.lengthScale,
                1e-3 * mu * c.slip.norm() * d / r.lengthScale);
  }
}

// Coulomb friction (nu = 0) with the tangential spring eps, rotations locked, dt = 0.01 s, gravity -z.
StepSettings springStep(double eps) {
  StepSettings s;
  s.dt = 0.01;
  s.model = ContactModel::RotationsLocked;
  s.gravity = Vec3(0, 0, -9.81);
  s.dilation = 0.0;
  s.tangentialCompliance = eps;
  s.solver.tolerance = 1e-11;
  return s;
}

// The tangential spring (StepSettings::tangentialCompliance) in 3D: a sphere at rest pushed along an oblique
// horizontal direction by F below the cone sticks elastically on the first step, q = F / (1 + eps) along F and
// an elastic slip eps F theta dt^2 / (m (1 + eps)); the pair remembers q, and later steps converge to q = F
// with the slip held (no creep).
TEST(SphereNonAssociated, TangentialSpringStretchesAndHolds) {
  const double mu = 0.5, g = 9.81, eps = 0.1;
  SphereScene scene;
  scene.spheres.push_back(makeSphere(3, Vec3(0.0, 0.0, 0.5), 0.5, 2.0, std::atan(mu)));
  scene.walls.push_back(makePlane(8, Vec3::Zero(), Vec3(0, 0, 1), std::atan(mu)));
  const double m = scene.spheres[0].mass;
  const Vec3 dir = Vec3(-1.0, 3.0, 0.0).normalized();
  const double F = 0.3 * mu * m * g;
  scene.spheres[0].force = F * dir;
  const StepSettings s = springStep(eps);
  SphereDynamics dyn(s);
  const SphereStepResult r = dyn.step(scene);
  ASSERT_TRUE(r.solved()) << toString(r.solve.status);
  const SphereContactResult& c = r.contacts[0];
  // The force on the sphere is -q (a wall contact: +p n - q): q along the push.
  EXPECT_NEAR((c.q - F / (1.0 + eps) * dir).norm(), 0.0, 1e-7 * F);
  const double delta = eps * F * s.theta * s.dt * s.dt / (m * (1.0 + eps));
  EXPECT_NEAR((c.slip - delta * dir).norm(), 0.0, 1e-8 * delta);
  EXPECT_NEAR((c.elasticSlip - c.slip).norm(), 0.0, 1e-8 * delta);  // all of it elastic: no plastic flow
  SphereDynamics::apply(r, scene);
  ASSERT_EQ(scene.tangentialForces.size(), 1u);
  EXPECT_NEAR((scene.tangentialForces.begin()->second - c.q).norm(), 0.0, 1e-12 * F);
  const Vec3 start = scene.spheres[0].pos;
  SphereStepResult last;
  for (int step = 0; step < 40; ++step) {
    last = dyn.step(scene);
    ASSERT_TRUE(last.solved());
    SphereDynamics::apply(last, scene);
  }
  EXPECT_NEAR((last.contacts[0].q - F * dir).norm(), 0.0, 1e-3 * F);
  // Total stretch eps F theta dt^2 / m at most: held, not creeping by 40 eps F dt^2 / m.
  const double held = eps * F * s.theta * s.dt * s.dt / m;
  EXPECT_LT((scene.spheres[0].pos - start).norm() + delta, 1.5 * held);
}

// The remembered force is turned into the step's tangent plane, its size kept, before it enters the
// offsets: a stored (3, 0, 4) N on a floor contact (normal z) becomes (5, 0, 0), the offsets of the slip rows
// moving by R_t q_prev . t_k / F.
TEST(SphereNonAssociated, RememberedForceIsTurnedIntoTheTangentPlane) {
  SphereScene scene;
  scene.spheres.push_back(makeSphere(3, Vec3(0.0, 0.0, 0.5), 0.5, 2.0, std::atan(0.5)));
  scene.walls.push_back(makePlane(8, Vec3::Zero(), Vec3(0, 0, 1), std::atan(0.5)));
  const StepSettings s = springStep(0.1);
  ConicProblem unused;
  LcpProblem relaxed, remembered;
  const SphereAssembly a = assembleSpheres(scene, s, unused, relaxed, false);
  scene.tangentialForces[pairKey(3, 8, true)] = Vec3(3.0, 0.0, 4.0);
  const SphereAssembly b = assembleSpheres(scene, s, unused, remembered, false);
  ASSERT_EQ(b.previousTangential.size(), 1u);
  EXPECT_LT((b.previousTangential[0] - Vec3(5.0, 0.0, 0.0)).norm(), 1e-12);
  const int k0 = remembered.kinStart[b.block[0]];
  const double R = remembered.compliance[k0 + 1];
  ASSERT_GT(R, 0.0);
  EXPECT_EQ(remembered.compliance[k0 + 2], R);  // isotropic
  for (int k = 0; k < 2; ++k) {
    const double along = Vec3(5.0, 0.0, 0.0).dot(b.tangent[0][k]);
    EXPECT_NEAR(remembered.c[k0 + 1 + k], relaxed.c[k0 + 1 + k] - R * along / b.forceScale, 1e-12) << k;
  }
  EXPECT_EQ(remembered.c[k0], relaxed.c[k0]);  // the normal row is untouched
  EXPECT_TRUE(a.previousTangential[0].isZero());
}

// The same hold on a sphere-sphere contact whose first sphere (by index) has the larger id: the remembered
// force is stored with the smaller id first, i.e. reversed here, and read back reversed (a sign lost on either
// side would pull the spring the wrong way: the sphere would slip by about two stretches every step).
TEST(SphereNonAssociated, TangentialSpringHoldsWhateverTheOrderOfTheIds) {
  const double mu = 0.5, g = 9.81, eps = 0.1;
  SphereScene scene;
  scene.spheres.push_back(makeSphere(9, Vec3(0.0, 0.0, 0.5), 0.5, 2.0, std::atan(mu)));
  scene.spheres[0].blocked = kSphereDofAll;  // a fixed support
  scene.spheres.push_back(makeSphere(2, Vec3(0.0, 0.0, 1.5), 0.5, 2.0, std::atan(mu)));
  const double m = scene.spheres[1].mass;
  const Vec3 dir = Vec3(2.0, 1.0, 0.0).normalized();
  const double F = 0.3 * mu * m * g;
  scene.spheres[1].force = F * dir;
  const StepSettings s = springStep(eps);
  SphereDynamics dyn(s);
  const Vec3 start = scene.spheres[1].pos;
  for (int step = 0; step < 40; ++step) {
    const SphereStepResult r = dyn.step(scene);
    ASSERT_TRUE(r.solved());
    ASSERT_EQ(r.contacts.size(), 1u);
    ASSERT_EQ(r.contacts[0].a, 9);  // the pair as listed: the larger id first
    EXPECT_EQ(r.contacts[0].state, ContactState::Sticking) << "step " << step;
    SphereDynamics::apply(r, scene);
    ASSERT_EQ(scene.tangentialForces.size(), 1u);
    EXPECT_NEAR((scene.tangentialForces.begin()->second + r.contacts[0].q).norm(), 0.0, 1e-12 * F);
  }
  const double held = eps * F * s.theta * s.dt * s.dt / m;
  const Vec3 moved = scene.spheres[1].pos - start;
  EXPECT_NEAR(moved.dot(dir), held, 1e-3 * held);
  EXPECT_LT((moved - moved.dot(dir) * dir).norm(), 1e-4 * held);  // no drift, no sinking
}

// A moving packing with Coulomb friction (and with a little dilation): equilibrium, the mu-cone and the nu
// flow rule with its complementarity, contact by contact; rigid (no spring) and with the default spring.
struct PackingCase {
  double dilation;
  double compliance;
  double tolerance = 1e-8;
  int seed = 9;
};
class SpherePackingFlowRule : public ::testing::TestWithParam<PackingCase> {};

TEST_P(SpherePackingFlowRule, SatisfiesEquilibriumConeAndTheFlowRule) {
  const SphereScene scene = randomSpherePacking(200, GetParam().seed, 1.0);
  StepSettings s = sphereStep();
  s.dilation = GetParam().dilation;
  s.tangentialCompliance = GetParam().compliance;
  s.solver.tolerance = GetParam().tolerance;
  SphereDynamics dyn(s);
  const SphereStepResult r = dyn.step(scene);
  ASSERT_EQ(r.solve.status, SolverStatus::Solved) << r.solve.residual << " after " << r.solve.iterations;
  EXPECT_EQ(r.substeps, 1);
  const SphereKktReport k = checkSphereKkt(scene, s, r);
  EXPECT_LT(k.equilibrium, 1e-5) << k.worst;
  double pMax = 0.0;
  for (const SphereContactResult& c : r.contacts) pMax = std::max(pMax, c.p);
  const double L = r.lengthScale;
  int sliding = 0;
  for (const SphereContactResult& c : r.contacts) {
    EXPECT_LT(c.q.norm() - c.mu * c.p, 1e-8 * pMax);
    EXPECT_LT(std::abs(c.q.dot(c.normal)), 1e-12 * pMax);
    const Vec3 plastic = c.slip - c.elasticSlip;
    const double nu = std::min(s.dilation, c.mu);
    const double open = c.gap - c.closing - nu * plastic.norm();
    EXPECT_GT(open, -1e-5 * L);
    EXPECT_LT(c.p / pMax * open / L, 1e-6);
    EXPECT_LT((c.mu * c.p - c.q.norm()) / pMax * plastic.norm() / L, 1e-6);
    if (c.p > 1e-3 * pMax && plastic.norm() > 1e-4 * L) {
      EXPECT_GT(c.q.dot(plastic), 0.99 * c.q.norm() * plastic.norm());  // along the slip: friction dissipates
      ++sliding;
    }
  }
  EXPECT_GE(sliding, 3);  // not vacuous
  EXPECT_LT(r.flowRuleResidual, 1e-6);
  EXPECT_LT(r.penetration, 1e-5);
  EXPECT_LT(r.coneResidual, 1e-8);
}

INSTANTIATE_TEST_SUITE_P(Rules, SpherePackingFlowRule,
                         ::testing::Values(PackingCase{0.0, 0.1}, PackingCase{0.05, 0.1}, PackingCase{0.0, 0.1, 1e-8, 30}));

// The problem file keeps the cones (docs/problem-format.md, "cones"): a 3D Coulomb step written and read
// back replays its solve bit for bit.
TEST(SphereNonAssociated, ProblemFileRoundTripKeepsTheCones) {
  const SphereScene scene = randomSpherePacking(60, 3, 1.0);
  StepSettings s = sphereStep();
  s.dilation = 0.0;
  ConicProblem unused;
  LcpProblem lcp;
  assembleSpheres(scene, s, unused, lcp, false);
  ASSERT_TRUE(lcp.hasCones());
  const std::string path = ::testing::TempDir() + "gcd_sphere_coulomb.json";
  writeProblem(path, lcp, s.solver);
  const StoredProblem back = readProblem(path);
  ASSERT_TRUE(back.forceForm);
  EXPECT_EQ(back.lcp.coneSizes, lcp.coneSizes);
  EXPECT_EQ(back.lcp.coneStart, lcp.coneStart);
  LcpSolution direct;
  InteriorPointSolver solver(s.solver);
  const SolveInfo a = solver.solve(lcp, direct);
  const StoredSolve replay = solveStored(back);
  EXPECT_EQ(replay.info.status, a.status);
  EXPECT_EQ(replay.info.iterations, a.iterations);
  EXPECT_EQ(replay.info.residual, a.residual);
  EXPECT_EQ((replay.lcp.sigma - direct.sigma).lpNorm<Eigen::Infinity>(), 0.0);
  std::remove(path.c_str());
}

// One solver object taking problems with and without cones in turn switches its LU (UMFPACK with cones, KLU
// without, LcpKkt::bind) and redoes the symbolic analysis: each solve is the one a fresh solver gives.
TEST(SphereNonAssociated, SolverSwitchesItsLuBetweenProblemsWithAndWithoutCones) {
  const SphereScene scene = randomSpherePacking(80, 7, 1.0);
  StepSettings s = sphereStep();
  s.dilation = 0.0;
  ConicProblem unused;
  LcpProblem cones, orthant;
  assembleSpheres(scene, s, unused, cones, false);
  StepSettings frictionless = s;
  frictionless.model = ContactModel::Frictionless;
  assembleSpheres(scene, frictionless, unused, orthant, true);
  ASSERT_TRUE(cones.hasCones());
  ASSERT_FALSE(orthant.hasCones());
  ASSERT_GT(orthant.blocks(), 0);
  InteriorPointSolver shared(s.solver), freshCones(s.solver), freshOrthant(s.solver);
  LcpSolution x;
  const SolveInfo a = shared.solve(cones, x);
  const SolveInfo b = shared.solve(orthant, x);
  const SolveInfo c = shared.solve(cones, x);
  const SolveInfo refCones = freshCones.solve(cones, x), refOrthant = freshOrthant.solve(orthant, x);
  ASSERT_EQ(refCones.status, SolverStatus::Solved);
  ASSERT_EQ(refOrthant.status, SolverStatus::Solved);
  for (const SolveInfo* info : {&a, &c}) {
    EXPECT_EQ(info->iterations, refCones.iterations);
    EXPECT_EQ(info->residual, refCones.residual);
  }
  EXPECT_EQ(b.iterations, refOrthant.iterations);
  EXPECT_EQ(b.residual, refOrthant.residual);
  EXPECT_FALSE(c.symbolicReused);  // analysed again after the switch back
}

// The spring keys contacts by ids: two spheres sharing one are named.
TEST(SphereNonAssociated, TangentialSpringNeedsDistinctIds) {
  SphereScene scene;
  scene.spheres.push_back(makeSphere(4, Vec3(0, 0, 0.5), 0.5));
  scene.spheres.push_back(makeSphere(4, Vec3(2, 0, 0.5), 0.5));
  scene.walls.push_back(makePlane(1, Vec3::Zero(), Vec3(0, 0, 1)));
  StepSettings s = sphereStep();
  s.dilation = 0.0;
  try {
    SphereDynamics(s).step(scene);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("share the sphere id"), std::string::npos) << what;
  }
  s.tangentialCompliance = 0.0;
  EXPECT_TRUE(SphereDynamics(s).step(scene).solved());
}

}  // namespace
}  // namespace gcd::test
