// Non-associated sliding (paper 4, nu < mu): the LCP in the force form, solved by the same interior-point
// loop with an unsymmetric factorisation (KLU). nu = 0 is Coulomb friction without dilation.
#include "TestScenes.hpp"

#include "FlowRuleCheck.hpp"
#include "InputError.hpp"
#include "assembly/StepAssembler.hpp"
#include "solver/InteriorPointSolver.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace gcd::test {
namespace {

// nu = mu through the force form (Psi = Phi, LU, the other complementarity pairs) is the associated QP.
TEST(NonAssociated, ForceFormWithNuEqualMuReproducesTheQp) {
  const Scene scene = randomPacking(300, 4, 1.0);
  StepSettings s = packingStep(-1.0);
  ConicProblem qp, unusedConic;
  LcpProblem lcp, unusedLcp;
  const StepAssembly asQp = assembleProgram(scene, s, qp, unusedLcp);
  const StepAssembly asLcp = assembleProgram(scene, s, unusedConic, lcp, AssemblyForm::Force);
  ASSERT_FALSE(asQp.forceForm);
  ASSERT_TRUE(asLcp.forceForm);
  SolverSettings tight;
  tight.tolerance = 1e-9;
  InteriorPointSolver a(tight), b(tight);
  ConicSolution x;
  LcpSolution z;
  ASSERT_EQ(a.solve(qp, x).status, SolverStatus::Solved);
  const SolveInfo info = b.solve(lcp, z);
  ASSERT_EQ(info.status, SolverStatus::Solved) << info.residual;
  // The same optimum: z.y is feasible for the QP's rows and has its objective, both to the tolerance (the
  // contact forces of this hyperstatic packing are not unique, the motion is).
  Eigen::VectorXd ay;
  qp.multiply(z.y, ay);
  EXPECT_LT((ay - qp.g).maxCoeff(), 10 * tight.tolerance);
  // Objective to the duality gap the tolerance allows: s'lambda <= tol (sum lambda + m |f|), see the solver.
  const double fx = qp.objective(x.y), fz = qp.objective(z.y);
  const double gapBound = tight.tolerance * (x.z.sum() + qp.rows() * qp.f.lpNorm<Eigen::Infinity>());
  EXPECT_NEAR(fz, fx, 10 * gapBound);
  EXPECT_LT((x.y - z.y).lpNorm<Eigen::Infinity>(), 1e-4);  // in mean radii
  // The generalised contact forces agree: A' lambda = B' sigma (= f - H y).
  Eigen::VectorXd fq = Eigen::VectorXd::Zero(qp.n), fl = Eigen::VectorXd::Zero(qp.n);
  qp.multiplyTransposeAdd(x.z, fq);
  lcp.kinematicsTransposeAdd(z.sigma, fl);
  EXPECT_LT((fq - fl).lpNorm<Eigen::Infinity>(), 1e-4 * std::max(1.0, fq.lpNorm<Eigen::Infinity>()));
  // And through the step: nu just below mu takes the LCP path and lands on the QP's motion.
  s.solver.tolerance = 1e-9;
  ContactDynamics qpStep(s);
  StepSettings sl = s;
  sl.dilation = std::tan(0.5) * (1.0 - 1e-12);
  ContactDynamics lcpStep(sl);
  const StepResult rq = qpStep.step(scene), rl = lcpStep.step(scene);
  ASSERT_TRUE(rq.solved() && rl.solved());
  for (size_t i = 0; i < scene.discs.size(); ++i)
    EXPECT_LT((rq.discs[i].pos - rl.discs[i].pos).norm(), 1e-4 * rq.lengthScale) << "disc " << i;
}

// Paper 3.2 / 4: imposed tangential increments in the static limit. The associated rule lifts the disc by
// mu du on the first increment; nu lifts it by nu du; nu = 0 not at all. The force stays on the mu-cone.
class QuasiStaticSliding : public ::testing::TestWithParam<double> {};

TEST_P(QuasiStaticSliding, LiftsByNuDuNotMuDu) {
  const double mu = 0.4, nu = GetParam(), du = 0.01;
  Scene scene;
  scene.discs.push_back(makeDisc(0, Vec2(0.0, 1.0), 1.0, 1.0, std::atan(mu)));
  scene.discs[0].blocked = kDofX;
  scene.discs[0].vel = Vec2(du, 0.0);
  scene.walls.push_back(makeWall(1, Vec2(0, 0), Vec2(0, 1), std::atan(mu)));
  StepSettings s;
  s.dt = 1.0;
  s.mode = StepMode::Static;
  s.model = ContactModel::RotationsLocked;
  s.gravity = Vec3(0, -9.81, 0.0);
  s.dilation = nu;
  s.solver.tolerance = 1e-10;
  ContactDynamics dyn(s);
  const double weight = scene.discs[0].mass * 9.81;
  for (int inc = 1; inc <= 3; ++inc) {
    const StepResult r = dyn.step(scene);
    ASSERT_TRUE(r.solved()) << toString(r.solve.status);
    const double lift = r.discs[0].pos.y() - scene.discs[0].pos.y();
    EXPECT_NEAR(lift, inc == 1 ? nu * du : 0.0, 1e-8) << "increment " << inc;
    const ContactResult& c = r.contacts[0];
    EXPECT_NEAR(c.p, weight, 1e-5 * weight);
    EXPECT_NEAR(std::abs(c.q), mu * c.p, 1e-6 * c.p);  // on the cone
    EXPECT_GT(c.q * c.slip, 0.0);                      // conjugate to the slip
    EXPECT_EQ(c.state, ContactState::Sliding);
    ContactDynamics::apply(r, scene);
  }
}

INSTANTIATE_TEST_SUITE_P(Dilation, QuasiStaticSliding, ::testing::Values(0.0, 0.01, 0.2));

// A block (rotations locked) of radius 0.25 resting on a floor tilted by beta (gravity rotated), mu = 0.4.
struct TiltedBlock {
  static constexpr double mu = 0.4, g = 9.81;
  Scene scene;
  StepSettings settings;
  explicit TiltedBlock(double beta) {
    scene.discs.push_back(makeDisc(0, Vec2(0.0, 0.25), 0.25, 3.0, std::atan(mu)));
    scene.walls.push_back(makeWall(1, Vec2(0, 0), Vec2(0, 1), std::atan(mu)));
    settings.dt = 0.02;
    settings.model = ContactModel::RotationsLocked;
    settings.gravity = Vec3(g * std::sin(beta), -g * std::cos(beta), 0.0);
    settings.solver.tolerance = 1e-10;
    settings.tangentialCompliance = 0.0;  // the rigid rule
  }
};

// A block (rotations locked) on an incline with Coulomb friction and no dilation: at rest below the
// friction angle; above it a = g (sin beta - mu cos beta) along the slope, with no lift-off.
struct InclineCase {
  double betaDegrees;
  bool slides;
};
class ZeroDilationIncline : public ::testing::TestWithParam<InclineCase> {};

TEST_P(ZeroDilationIncline, RestsBelowAndSlidesAboveTheFrictionAngle) {
  const double mu = TiltedBlock::mu, g = TiltedBlock::g, beta = GetParam().betaDegrees * kPi / 180.0;
  TiltedBlock block(beta);  // friction angle 21.8 degrees
  Scene& scene = block.scene;
  StepSettings& s = block.settings;
  s.dilation = 0.0;
  ContactDynamics dyn(s);
  const double a = GetParam().slides ? g * (std::sin(beta) - mu * std::cos(beta)) : 0.0;
  const Disc& d = scene.discs[0];
  for (int step = 1; step <= 10; ++step) {
    const StepResult r = dyn.step(scene);
    ASSERT_TRUE(r.solved()) << toString(r.solve.status);
    const double t = step * s.dt;
    const ContactResult& c = r.contacts[0];
    EXPECT_NEAR(r.discs[0].vel.x(), a * t, 1e-6 * g * t) << "step " << step;
    EXPECT_NEAR(r.discs[0].vel.y(), 0.0, 1e-8);
    EXPECT_NEAR(r.discs[0].pos.y(), 0.25, 1e-9);  // no lift-off
    EXPECT_NEAR(c.p, d.mass * g * std::cos(beta), 1e-6 * d.mass * g);
    if (GetParam().slides) {
      EXPECT_EQ(c.state, ContactState::Sliding);
      EXPECT_NEAR(std::abs(c.q), mu * c.p, 1e-6 * c.p);
    } else {
      EXPECT_EQ(c.state, ContactState::Sticking);
      EXPECT_NEAR(std::abs(c.q), d.mass * g * std::sin(beta), 1e-6 * d.mass * g);
      EXPECT_NEAR(c.slip, 0.0, 1e-8);
    }
    ContactDynamics::apply(r, scene);
  }
}

// The same block with a soft-DEM step (dt = 1e-5 s: m r / dt^2 is 2.5e8 times its weight) at the default
// tolerance and length unit (the rigid rule, as above), well below and well above the friction angle: the
// contact carries m g cos(beta) to about tolerance x loadLengthFactor = 1e-4 of the weight (measured up to
// 3.5e-4 when it slides, asserted 1e-3) and the block does not leave the floor. Its tangential force is pinned by its slip, which
// complementarity bounds by about tolerance p / (mu p - |q|) length units: a sticking block's q is resolved to
// about 1e-3 of the weight times mu cos(beta) / (mu cos(beta) - sin(beta)) (3 at 15 degrees; measured 1.6e-4),
// and a sliding one's, at slip v dt, to about tolerance kappa g / v dt of p (docs/formulation.md, "Scaling";
// near the friction angle, at 21 and 23 degrees, 1-2 % of the weight over the first steps). With gaps in mean
// radii (loadLengthFactor = 0) the normal force came out hundreds of weights off.
class ZeroDilationInclineShortStep : public ::testing::TestWithParam<InclineCase> {};

TEST_P(ZeroDilationInclineShortStep, CarriesTheWeightAtTheDefaultTolerance) {
  const double mu = TiltedBlock::mu, g = TiltedBlock::g, beta = GetParam().betaDegrees * kPi / 180.0;
  TiltedBlock block(beta);
  Scene& scene = block.scene;
  StepSettings& s = block.settings;
  s.dilation = 0.0;
  s.dt = 1e-5;
  s.solver.tolerance = StepSettings{}.solver.tolerance;
  ContactDynamics dyn(s);
  const bool slides = GetParam().slides;
  const double a = slides ? g * (std::sin(beta) - mu * std::cos(beta)) : 0.0;
  const double weight = scene.discs[0].mass * g;
  const double q = slides ? 0.0 : 1e-3 * mu * std::cos(beta) / (mu * std::cos(beta) - std::sin(beta));
  const double resolution = slides ? 1e-3 : q;  // of the weight
  for (int step = 1; step <= 20; ++step) {
    const StepResult r = dyn.step(scene);
    ASSERT_EQ(r.solve.status, SolverStatus::Solved) << "step " << step;
    const double t = step * s.dt;
    const ContactResult& c = r.contacts[0];
    EXPECT_NEAR(c.p, weight * std::cos(beta), 1e-3 * weight) << "step " << step;
    EXPECT_NEAR(std::abs(c.q), slides ? mu * c.p : weight * std::sin(beta), resolution * weight) << "step " << step;
    EXPECT_NEAR(r.discs[0].vel.x(), a * t, resolution * g * t) << "step " << step;
    EXPECT_NEAR(r.discs[0].vel.y(), 0.0, 1e-3 * g * s.dt) << "no lift-off";
    ContactDynamics::apply(r, scene);
  }
}

INSTANTIATE_TEST_SUITE_P(Slope, ZeroDilationInclineShortStep,
                         ::testing::Values(InclineCase{15.0, false}, InclineCase{40.0, true}));

INSTANTIATE_TEST_SUITE_P(Slope, ZeroDilationIncline,
                         ::testing::Values(InclineCase{15.0, false}, InclineCase{21.0, false},
                                           InclineCase{23.0, true}, InclineCase{40.0, true}));

// The associated rule kicks the same block off the slope: on the first step the closing is -mu |slip|.
TEST(NonAssociated, AssociatedInclineLiftsOffWhereZeroDilationDoesNot) {
  const double mu = TiltedBlock::mu;
  TiltedBlock block(40.0 * kPi / 180.0);
  const Scene& scene = block.scene;
  StepSettings& s = block.settings;
  const StepResult assoc = ContactDynamics(s).step(scene);
  s.dilation = 0.0;
  const StepResult coulomb = ContactDynamics(s).step(scene);
  ASSERT_TRUE(assoc.solved() && coulomb.solved());
  EXPECT_NEAR(assoc.contacts[0].closing, -mu * std::abs(assoc.contacts[0].slip), 1e-9);
  EXPECT_GT(assoc.discs[0].pos.y() - 0.25, 0.5 * mu * std::abs(assoc.contacts[0].slip));
  EXPECT_NEAR(coulomb.contacts[0].closing, 0.0, 1e-10);
  EXPECT_NEAR(coulomb.discs[0].pos.y(), 0.25, 1e-10);
}

// The per-contact check (FlowRuleCheck.hpp) measures the rule it is given: the associated answer is exact
// for nu = mu and, read as Coulomb's nu = 0, misses by exactly the mu |slip| its sliding contact dilates.
TEST(NonAssociated, FlowRuleCheckMeasuresTheDilationOfTheRuleNotSolved) {
  const double mu = TiltedBlock::mu;
  TiltedBlock block(40.0 * kPi / 180.0);
  StepResult assoc = ContactDynamics(block.settings).step(block.scene);
  ASSERT_TRUE(assoc.solved());
  const ContactResult& c = assoc.contacts[0];
  ASSERT_EQ(c.state, ContactState::Sliding);
  EXPECT_LT(assoc.flowRuleResidual, 1e-6);
  EXPECT_LT(assoc.penetration, 1e-6);
  assoc.flowRuleResidual = assoc.penetration = assoc.coneResidual = 0.0;
  checkFlowRule(0.0, assoc);
  EXPECT_NEAR(assoc.flowRuleResidual, mu * std::abs(c.slip) / assoc.lengthScale, 1e-6);
  EXPECT_GT(assoc.flowRuleResidual, 1e-3);
  EXPECT_LT(assoc.penetration, 1e-9);  // lifted off: admissible for nu = 0, just not its flow
  // Closing 1 % of a mean radius more than the gap and the dilation allow is a penetration of 0.01.
  assoc.contacts[0].closing = c.gap - mu * std::abs(c.slip) + 0.01 * assoc.lengthScale;
  assoc.flowRuleResidual = assoc.penetration = 0.0;
  checkFlowRule(-1.0, assoc);
  EXPECT_NEAR(assoc.penetration, 0.01, 1e-12);
  EXPECT_NEAR(assoc.flowRuleResidual, 0.01, 1e-9);  // + the cone margin times the slip
  // A friction force turned against the slip (q slip < 0) adds |q slip| / p_max = mu |slip| in mean radii.
  assoc.contacts[0].closing = c.gap - mu * std::abs(c.slip);
  assoc.contacts[0].q = -assoc.contacts[0].q;
  assoc.flowRuleResidual = assoc.penetration = 0.0;
  checkFlowRule(-1.0, assoc);
  EXPECT_NEAR(assoc.flowRuleResidual, mu * std::abs(c.slip) / assoc.lengthScale, 1e-9);
}

// The tangential spring of StepSettings::tangentialCompliance: R_t = eps dt^2 / m for a disc with locked
// rotation on a floor (its tangential Delassus term). Pushed from rest along the floor by F < mu m g, with
// theta = 1: m delta / dt^2 = F - q and delta = R_t q, so q = F / (1 + eps) and the disc moves by
// delta = eps F dt^2 / (m (1 + eps)); then it comes to rest carrying F with the spring stretched by
// eps F dt^2 / m, and stays there (the spring remembers its force: no creep). Rigid: no motion. Above the
// cone it slides with q = mu p whatever eps. The normal stays rigid.
TEST(NonAssociated, TangentialSpringStretchesByEpsFDt2OverMAndHolds) {
  const double g = TiltedBlock::g, mu = TiltedBlock::mu;
  for (const double eps : {0.0, 0.01, 0.1}) {
    TiltedBlock block(0.0);
    StepSettings& s = block.settings;
    s.dilation = 0.0;
    s.tangentialCompliance = eps;
    Scene scene = block.scene;
    const double m = scene.discs[0].mass, dt = s.dt, F = 0.5 * mu * m * g;
    const double ref = F * dt * dt / m;  // the displacement scale (the rigid solve slips ~2e-8 ref a step)
    scene.discs[0].force = Vec2(F, 0.0);
    ContactDynamics dyn(s);
    StepResult r = dyn.step(scene);
    ASSERT_EQ(r.solve.status, SolverStatus::Solved) << eps;
    EXPECT_NEAR(std::abs(r.contacts[0].q), F / (1.0 + eps), 1e-8 * m * g) << eps;
    EXPECT_NEAR(r.discs[0].pos.x(), eps * ref / (1.0 + eps), 1e-6 * ref) << eps;
    EXPECT_NEAR(r.contacts[0].closing, 0.0, 1e-12) << eps;
    // All of it elastic (sticking): no plastic slip, so the rule holds.
    EXPECT_NEAR(r.contacts[0].elasticSlip, r.contacts[0].slip, 1e-6 * ref) << eps;
    EXPECT_LT(r.flowRuleResidual, 1e-8) << eps;
    for (int k = 0; k < 80; ++k) {
      ContactDynamics::apply(r, scene);
      r = dyn.step(scene);
      ASSERT_EQ(r.solve.status, SolverStatus::Solved) << eps << " step " << k;
    }
    const double x80 = r.discs[0].pos.x();
    EXPECT_NEAR(std::abs(r.contacts[0].q), F, 1e-6 * m * g) << eps;
    EXPECT_NEAR(x80, eps * ref, 1e-4 * ref) << eps;
    for (int k = 0; k < 40; ++k) {
      ContactDynamics::apply(r, scene);
      r = dyn.step(scene);
    }
    EXPECT_NEAR(r.discs[0].pos.x(), x80, 1e-5 * ref) << eps;  // held: a creep would be 40 eps ref
    EXPECT_NEAR(r.discs[0].pos.y(), 0.25, 1e-12) << eps;
  }
  // Above the cone: sliding at the Coulomb force, the spring does not change it.
  TiltedBlock block(0.0);
  block.settings.dilation = 0.0;
  block.settings.tangentialCompliance = 0.1;
  Scene scene = block.scene;
  const double m = scene.discs[0].mass;
  scene.discs[0].force = Vec2(2.0 * mu * m * g, 0.0);
  const StepResult r = ContactDynamics(block.settings).step(scene);
  ASSERT_TRUE(r.solved());
  EXPECT_NEAR(std::abs(r.contacts[0].q), mu * r.contacts[0].p, 1e-8 * m * g);
  EXPECT_NEAR(r.discs[0].vel.x(), (2.0 * mu * m * g - mu * m * g) / m * block.settings.dt, 1e-8);
  StepSettings bad;
  bad.dt = 0.01;
  bad.tangentialCompliance = -1e-3;
  EXPECT_THROW(ContactDynamics{bad}, InputError);
}

// The spring's compliance counts only the unknowns with inertia: a massless force-controlled platen (H = 0)
// on a disc that a sideways load shears adds no term (0/0 was NaN), so the step solves, with the platen's
// force carried and the shear held by friction. Bodies sharing an id are rejected (the spring keys contacts
// by ids); the rigid rule does not need distinct ids.
TEST(NonAssociated, TangentialSpringWithMasslessPlatenAndDuplicateIds) {
  const double g = 9.81, mu = 0.4;
  Scene scene;
  scene.discs.push_back(makeDisc(0, Vec2(0.0, 0.25), 0.25, 3.0, std::atan(mu)));
  scene.walls.push_back(makeWall(1, Vec2(0, 0), Vec2(0, 1), std::atan(mu)));
  Wall platen = makeWall(2, Vec2(0, 0.5), Vec2(0, -1), std::atan(mu));
  platen.forceControlled = true;
  platen.force = 10.0;  // massless (mass 0)
  scene.walls.push_back(platen);
  const double m = scene.discs[0].mass;
  scene.discs[0].force = Vec2(0.3 * mu * (m * g + 10.0), 0.0);
  StepSettings s;
  s.dt = 0.01;
  s.gravity = Vec3(0, -g, 0);
  s.dilation = 0.0;
  s.model = ContactModel::RotationsLocked;
  ASSERT_GT(s.tangentialCompliance, 0.0);  // the default spring
  const StepResult r = ContactDynamics(s).step(scene);
  ASSERT_EQ(r.solve.status, SolverStatus::Solved) << toString(r.solve.status) << " " << r.solve.residual;
  double pFloor = 0.0, pPlaten = 0.0;
  for (const ContactResult& c : r.contacts) (c.b == 1 ? pFloor : pPlaten) = c.p;
  EXPECT_NEAR(pPlaten, 10.0, 1e-6 * 10.0);
  EXPECT_NEAR(pFloor, 10.0 + m * g, 1e-6 * (10.0 + m * g));
  EXPECT_LT(std::abs(r.discs[0].pos.x()), 1e-3 * 0.25);  // held: only the spring's stretch

  Scene twins = scene;
  twins.walls[1].id = 1;  // floor and platen share id 1
  try {
    ContactDynamics(s).step(twins);
    ADD_FAILURE() << "no error for two walls with id 1";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("share the wall id"), std::string::npos) << e.what();
  }
  s.tangentialCompliance = 0.0;
  EXPECT_TRUE(ContactDynamics(s).step(twins).solved());
}

// Rolling free, Coulomb: on a 40 degree slope with mu = 0.2 the disc slides and spins (tan beta > 3 mu).
TEST(NonAssociated, InclineAboveThresholdSlidesOnTheConeWithSmallDilation) {
  const double mu = 0.2, nu = 0.01, beta = 40.0 * kPi / 180.0, g = 9.81;
  Scene scene;
  scene.discs.push_back(makeDisc(0, Vec2(0.0, 0.25), 0.25, 3.0, std::atan(mu)));
  scene.walls.push_back(makeWall(1, Vec2(0, 0), Vec2(0, 1), std::atan(mu)));
  StepSettings s;
  s.dt = 0.02;
  s.gravity = Vec3(g * std::sin(beta), -g * std::cos(beta), 0.0);
  s.dilation = nu;
  s.solver.tolerance = 1e-10;
  s.tangentialCompliance = 0.0;  // the rigid rule
  ContactDynamics dyn(s);
  const StepResult r = dyn.step(scene);
  ASSERT_TRUE(r.solved());
  const ContactResult& c = r.contacts[0];
  const Disc& d = scene.discs[0];
  EXPECT_EQ(c.state, ContactState::Sliding);
  EXPECT_NEAR(std::abs(c.q), mu * c.p, 1e-6 * c.p);
  EXPECT_NEAR(c.closing, -nu * std::abs(c.slip), 1e-9);  // eq. (39)
  EXPECT_NEAR(d.mass * r.discs[0].vel.x() / s.dt, d.mass * g * std::sin(beta) - std::abs(c.q), 1e-6 * d.mass * g);
  EXPECT_NEAR(d.inertia * r.discs[0].angVel / s.dt, -std::abs(c.q) * d.radius, 1e-6 * d.mass * g * d.radius);
  const double weight = d.mass * g * std::cos(beta);
  EXPECT_LT(std::abs(c.p - weight), 0.05 * weight);  // associated: a kick of order mu
}

// A moving packing: equilibrium, the mu-cone, the nu flow rule (eq. 39) with its complementarity, and
// maximal dissipation's sign (q conjugate to the slip), for nu = 0 and nu > 0.
class PackingFlowRule : public ::testing::TestWithParam<double> {};

TEST_P(PackingFlowRule, SatisfiesEquilibriumConeAndTheFlowRule) {
  const Scene scene = randomPacking(300, 6, 1.0);
  StepSettings s = packingStep(GetParam());
  s.solver.tolerance = 1e-9;
  ContactDynamics dyn(s);
  const StepResult r = dyn.step(scene);
  ASSERT_EQ(r.solve.status, SolverStatus::Solved) << r.solve.residual;
  const KktReport k = checkKkt(scene, s, r);
  EXPECT_LT(k.equilibrium, 1e-5) << k.worst;
  EXPECT_LT(k.cone, 1e-9);
  double pMax = 0.0;
  for (const ContactResult& c : r.contacts) pMax = std::max(pMax, c.p);
  const double L = r.lengthScale;
  int sliding = 0;
  for (const ContactResult& c : r.contacts) {
    const double nu = std::min(s.dilation, c.mu);
    const double open = c.gap - c.closing - nu * std::abs(c.slip);  // >= 0, zero where loaded
    EXPECT_GT(open, -1e-5 * L);
    // Complementarity, relative to the largest force over a mean radius (the solver's measure): the gap
    // that opens under a force, and the slip inside the cone.
    EXPECT_LT(c.p / pMax * open / L, 1e-8);
    EXPECT_LT((c.mu * c.p - std::abs(c.q)) / pMax * std::abs(c.slip) / L, 1e-8);
    if (c.p > 1e-3 * pMax && std::abs(c.slip) > 1e-4 * L) {
      EXPECT_GT(c.q * c.slip, 0.0);  // friction dissipates
      if (std::abs(c.q) > 0.99 * c.mu * c.p) ++sliding;
    }
  }
  EXPECT_GE(sliding, 3);  // not vacuous: some loaded contacts slide
  // The step's own check of the rule (StepResult::flowRuleResidual, penetration, coneResidual) agrees.
  EXPECT_LT(r.flowRuleResidual, 2e-8);
  EXPECT_LT(r.penetration, 1e-5);
  EXPECT_LT(r.coneResidual, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Dilation, PackingFlowRule, ::testing::Values(0.0, 0.05));

// Paper 4.5: the LCP's residual stalls. Below an unreachable tolerance the loop stops on the stall rule
// and returns its best iterate: accepted (AlmostSolved) under the acceptable tolerance, else Stalled and
// the step leaves no state behind.
TEST(NonAssociated, StallRuleReturnsTheBestIterateWithItsStatus) {
  const Scene scene = randomPacking(300, 6, 1.0);
  StepSettings s = packingStep(0.0);
  s.solver.tolerance = 1e-15;
  s.solver.stallIterations = 4;
  s.splitAlmostSolved = 0;  // one solve's stall rule, not the driver's retries in halves
  const StepResult r = ContactDynamics(s).step(scene);
  EXPECT_EQ(r.solve.status, SolverStatus::AlmostSolved) << toString(r.solve.status);
  EXPECT_TRUE(r.solve.stalled);
  EXPECT_LT(r.solve.iterations, s.solver.maxIterations);
  const auto& h = r.solve.residualHistory;
  EXPECT_EQ(r.solve.residual, *std::min_element(h.begin(), h.end()));
  EXPECT_LT(r.solve.residual, 1e-6);
  ASSERT_TRUE(r.solved());
  EXPECT_EQ(r.discs.size(), scene.discs.size());

  s.solver.acceptableTolerance = 1e-15;
  const StepResult f = ContactDynamics(s).step(scene);
  EXPECT_EQ(f.solve.status, SolverStatus::Stalled) << toString(f.solve.status);
  EXPECT_FALSE(f.solved());
  EXPECT_TRUE(f.discs.empty());
}

// A step whose LCP stalls above the acceptable tolerance is taken in two halves (StepSettings::maxSplits):
// the result is exactly that of two half steps, with the statistics of all three solves.
TEST(NonAssociated, StalledStepIsTakenInHalves) {
  const Scene scene = randomPacking(300, 4, 3.0);
  StepSettings s = packingStep(0.01);
  s.maxSplits = 0;
  s.splitAlmostSolved = 0;  // the halves as they come (almost solved ones not split again): comparable below
  const StepResult whole = ContactDynamics(s).step(scene);
  ASSERT_EQ(whole.solve.status, SolverStatus::Stalled) << "the scene no longer stalls: pick another";
  EXPECT_FALSE(whole.solved());

  s.maxSplits = 2;
  const StepResult split = ContactDynamics(s).step(scene);
  ASSERT_TRUE(split.solved()) << toString(split.solve.status);
  EXPECT_EQ(split.substeps, 2);
  EXPECT_EQ(split.splitFrom, SolverStatus::Stalled);
  EXPECT_LE(split.solve.residual, s.solver.acceptableTolerance);
  // With the default tangential spring the same whole step is solved at once, to the tolerance.
  StepSettings spring = s;
  spring.maxSplits = 0;
  spring.tangentialCompliance = StepSettings{}.tangentialCompliance;
  ASSERT_GT(spring.tangentialCompliance, 0.0);
  const StepResult sprung = ContactDynamics(spring).step(scene);
  EXPECT_EQ(sprung.solve.status, SolverStatus::Solved) << sprung.solve.residual;
  EXPECT_EQ(sprung.penetration, 0.0);

  StepSettings h = s;
  h.dt = 0.5 * s.dt;
  h.maxSplits = 0;
  ContactDynamics halves(h);
  Scene work = scene;
  const StepResult first = halves.step(work);
  ASSERT_TRUE(first.solved());
  ContactDynamics::apply(first, work);
  const StepResult second = halves.step(work);
  ASSERT_TRUE(second.solved());
  for (size_t i = 0; i < scene.discs.size(); ++i) {
    EXPECT_EQ(split.discs[i].pos, second.discs[i].pos) << "disc " << i;
    EXPECT_EQ(split.discs[i].vel, second.discs[i].vel) << "disc " << i;
  }
  EXPECT_EQ(split.solve.iterations, whole.solve.iterations + first.solve.iterations + second.solve.iterations);
  EXPECT_EQ(split.solve.residual, std::max(first.solve.residual, second.solve.residual));
}

TEST(NonAssociated, NonFiniteDilationIsRejectedWithAReason) {
  StepSettings s;
  s.dt = 0.1;
  s.dilation = std::nan("");
  try {
    ContactDynamics dyn(s);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dilation"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gcd::test
