// Whole steps on random dense packings: optimality conditions checked independently of the solver, zero
// duality gap between the displacement problem (33) and the force problem (34), determinism, and failure
// handling.
#include "TestScenes.hpp"

#include "InputError.hpp"
#include "StepDriver.hpp"
#include "contact/MissedContacts.hpp"
#include "solver/InteriorPointSolver.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace gcd::test {
namespace {

class RandomPacking : public ::testing::TestWithParam<int> {};

TEST_P(RandomPacking, SatisfiesKktConeAndNonPenetrationWithZeroDualityGap) {
  const int n = GetParam();
  for (std::uint64_t seed : {1u, 2u}) {
    const Scene scene = randomPacking(n, seed, 1.0);
    const StepSettings s = packingStep();
    ContactDynamics dyn(s);
    const StepResult r = dyn.step(scene);
    ASSERT_EQ(r.solve.status, SolverStatus::Solved) << n << " discs, residual " << r.solve.residual;
    EXPECT_LE(r.solve.residual, s.solver.tolerance);
    EXPECT_GT(r.activeContacts, n / 2);  // a loaded packing, not a gas
    const KktReport k = checkKkt(scene, s, r);
    EXPECT_LT(k.equilibrium, 1e-5) << k.worst;
    EXPECT_LT(k.penetration, 1e-5);
    EXPECT_LT(k.cone, 1e-9);
    EXPECT_LT(k.complementarity, 1e-4);
    // Zero duality gap, relative to the work of all forces (loads f-bar and contact forces) over a mean
    // radius.
    const auto [primal, dual] = primalDualObjectives(scene, s, r);
    double contactForces = 0.0;
    for (const ContactResult& c : r.contacts) contactForces += c.p;
    const double work = loadWork(scene, s, r.lengthScale) + contactForces * r.lengthScale;
    EXPECT_NEAR(primal, dual, 10 * s.solver.tolerance * work) << "primal " << primal << " dual " << dual;
    // The state actually reached does not interpenetrate beyond the tolerance either.
    for (const ContactResult& c : r.contacts) {
      if (c.wall) continue;
      const double gapAfter = (r.discs[c.indexB].pos - r.discs[c.indexA].pos).norm() -
                              scene.discs[c.indexA].radius - scene.discs[c.indexB].radius;
      EXPECT_GT(gapAfter, -2e-3 * r.lengthScale) << "discs " << c.a << ", " << c.b;  // linearisation (eq. 7)
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, RandomPacking, ::testing::Values(100, 500, 2000));

TEST(ContactDynamics, RotationsLockedAndFrictionlessAlsoSatisfyKkt) {
  const Scene scene = randomPacking(300, 5, 1.0);
  for (ContactModel model : {ContactModel::RotationsLocked, ContactModel::Frictionless}) {
    StepSettings s = packingStep();
    s.model = model;
    ContactDynamics dyn(s);
    const StepResult r = dyn.step(scene);
    ASSERT_TRUE(r.solved());
    const KktReport k = checkKkt(scene, s, r);
    EXPECT_LT(k.equilibrium, 1e-5) << k.worst;
    EXPECT_LT(k.penetration, 1e-5);
    EXPECT_LT(k.cone, 1e-9);
    for (size_t i = 0; i < scene.discs.size(); ++i) {
      if (model == ContactModel::RotationsLocked) {
        EXPECT_EQ(r.discs[i].angVel, 0.0);
      } else {
        EXPECT_DOUBLE_EQ(r.discs[i].angVel, scene.discs[i].angVel);  // ballistic, to round-off
      }
    }
  }
}

TEST(ContactDynamics, DenseAndSparseFactorisationsAgree) {
  const Scene scene = randomPacking(120, 4, 1.0);
  StepSettings s = packingStep();
  s.solver.tolerance = 1e-9;
  StepSettings sd = s;
  sd.solver.dense = true;
  ContactDynamics sparse(s), dense(sd);
  const StepResult a = sparse.step(scene);
  const StepResult b = dense.step(scene);
  ASSERT_TRUE(a.solved());
  ASSERT_TRUE(b.solved());
  for (size_t i = 0; i < scene.discs.size(); ++i) EXPECT_LT((a.discs[i].pos - b.discs[i].pos).norm(), 1e-7);
  double pMax = 0.0;
  for (const ContactResult& c : a.contacts) pMax = std::max(pMax, c.p);
  for (size_t c = 0; c < a.contacts.size(); ++c) EXPECT_NEAR(a.contacts[c].p, b.contacts[c].p, 1e-5 * pMax);
}

bool bitIdentical(const StepResult& a, const StepResult& b) {
  if (a.discs.size() != b.discs.size() || a.contacts.size() != b.contacts.size()) return false;
  for (size_t i = 0; i < a.discs.size(); ++i) {
    const DiscState &x = a.discs[i], &y = b.discs[i];
    if (std::memcmp(x.pos.data(), y.pos.data(), sizeof(double) * 2) != 0 || x.angle != y.angle ||
        std::memcmp(x.vel.data(), y.vel.data(), sizeof(double) * 2) != 0 || x.angVel != y.angVel)
      return false;
  }
  for (size_t c = 0; c < a.contacts.size(); ++c)
    if (a.contacts[c].p != b.contacts[c].p || a.contacts[c].q != b.contacts[c].q) return false;
  return a.solve.iterations == b.solve.iterations;
}

TEST(ContactDynamics, SameInputGivesBitIdenticalOutput) {
  Scene scene = randomPacking(400, 9, 1.0);
  const StepSettings s = packingStep();
  ContactDynamics first(s), second(s);
  Scene other = scene;
  for (int step = 0; step < 3; ++step) {
    const StepResult a = first.step(scene);
    const StepResult again = first.step(scene);  // same object, reused symbolic factorisation
    const StepResult b = second.step(other);
    ASSERT_TRUE(a.solved());
    EXPECT_TRUE(bitIdentical(a, again)) << "step " << step;
    EXPECT_TRUE(bitIdentical(a, b)) << "step " << step;
    EXPECT_TRUE(again.solve.symbolicReused);
    ContactDynamics::apply(a, scene);
    ContactDynamics::apply(b, other);
  }
}

// A scripted (sub)step for the splitting driver's tests: its solve statistics and the time it ends at.
struct ScriptedStep {
  SolveInfo solve;
  int substeps = 1;
  SolverStatus splitFrom = SolverStatus::Solved;
  double stepSeconds = 0.0;
  double t = 0.0;  // the time this (sub)step ends at
  bool solved() const { return solve.status == SolverStatus::Solved || solve.status == SolverStatus::AlmostSolved; }
};
struct Clocked {  // the scripted scene: only its time
  double t = 0.0;
};
using Result = ScriptedStep;

// The splitting driver on a scripted step (StepDriver.hpp): the whole step stalls at 1e-3, its first half
// stalls at 5e-3 and is taken in quarters (solved at 1e-7 and 3e-7), the second half is solved at 2e-7. The
// answer is made of the three applied substeps: residual the worst of them (3e-7, not the 5e-3 of the
// attempt that was replaced), status Solved, three substeps, every attempt's iterations counted.
TEST(StepDriver, SplitStepReportsTheAppliedSubstepsAndCountsEveryAttempt) {
  const auto attempt = [](double t0, double h) {
    Result r;
    r.solve.iterations = 10;
    r.t = t0 + h;
    if (h == 1.0) {
      r.solve.status = SolverStatus::Stalled;
      r.solve.residual = 1e-3;
    } else if (h == 0.5 && t0 == 0.0) {
      r.solve.status = SolverStatus::Stalled;
      r.solve.residual = 5e-3;
    } else {
      r.solve.status = SolverStatus::Solved;
      r.solve.residual = h == 0.25 ? (t0 == 0.0 ? 1e-7 : 3e-7) : 2e-7;
    }
    return r;
  };
  const Clocked scene;
  const Result whole = attempt(0.0, 1.0);
  const Result r = splitStep(
      scene, 1.0, 2, 0, whole, true, [&](const Clocked& s, double h, bool) { return attempt(s.t, h); },
      [](const Result& res, Clocked& s) { s.t = res.t; }, Clock::now());
  EXPECT_EQ(r.solve.status, SolverStatus::Solved);
  EXPECT_DOUBLE_EQ(r.solve.residual, 3e-7);
  EXPECT_EQ(r.substeps, 3);
  EXPECT_EQ(r.splitFrom, SolverStatus::Stalled);
  EXPECT_EQ(r.solve.iterations, 5 * 10);  // whole, first half, two quarters, second half
  EXPECT_DOUBLE_EQ(r.t, 1.0);
}

// The contact check's re-solve (StepDriver.hpp's solveWithContactCheck) replaces the earlier answer: a first
// solve ended almost solved (residual 5e-5, 20 iterations), the check added a pair, the re-solve is solved
// (1e-7, 15 iterations). The step reports the re-solve's status and residual, and the cost of both; the pair
// is counted. (Before, the step kept the first solve's status, and a re-solved step could be split for it.)
TEST(StepDriver, AContactCheckResolveReportsItsOwnStatusAndTheCostOfBoth) {
  StepSettings settings;
  StepResult result;
  int round = -1;
  solveWithContactCheck(
      settings, result, [] {},
      [&] {
        ++round;
        SolveInfo info;
        info.status = round == 0 ? SolverStatus::AlmostSolved : SolverStatus::Solved;
        info.residual = round == 0 ? 5e-5 : 1e-7;
        info.iterations = round == 0 ? 20 : 15;
        return info;
      },
      [&]() -> const Eigen::VectorXd& {
        static const Eigen::VectorXd y = Eigen::VectorXd::Zero(3);
        return y;
      },
      [&](int r) { return r == 0 ? 1 : 0; });
  EXPECT_EQ(round, 1);
  EXPECT_EQ(result.solve.status, SolverStatus::Solved);
  EXPECT_DOUBLE_EQ(result.solve.residual, 1e-7);
  EXPECT_EQ(result.solve.iterations, 35);
  EXPECT_EQ(result.addedContacts, 1);
}

// A whole step solved only to the acceptable tolerance (AlmostSolved) is taken again in halves
// (StepSettings::splitAlmostSolved, StepDriver.hpp's takeStep), on a scripted step: the halves replace it when
// every one is solved and their worst residual is lower; otherwise the whole step stands, with the attempt's
// cost added; splitAlmostSolved = 0, and the static limit (where halves would change the dilation), accept it
// as it is.
TEST(StepDriver, AlmostSolvedStepIsTakenInHalvesAndKeptUnlessTheHalvesDoBetter) {
  std::vector<bool> lasts;
  const auto run = [&](double firstHalfResidual, int splitAlmostSolved, StepMode mode = StepMode::Dynamic) {
    StepSettings settings;
    settings.mode = mode;
    settings.dt = 1.0;
    settings.maxSplits = 2;
    settings.splitAlmostSolved = splitAlmostSolved;
    ProblemExport exporter;
    SplitMemory memory;
    lasts.clear();
    const auto stepOnce = [&](const Clocked& s, bool last) {
      lasts.push_back(last);  // the driver says which attempts are accepted as they are if AlmostSolved
      Result r;
      r.solve.iterations = 10;
      r.t = s.t + settings.dt;
      const double residual = settings.dt == 1.0 ? 5e-5 : s.t == 0.0 ? firstHalfResidual : 2e-7;
      r.solve.residual = residual;
      r.solve.status = residual <= 1e-6 ? SolverStatus::Solved : SolverStatus::AlmostSolved;
      return r;
    };
    return takeStep(Clocked{}, settings, exporter, memory, stepOnce,
                    [](const Result& res, Clocked& s) { s.t = res.t; });
  };
  const Result better = run(4e-7, 1);
  EXPECT_EQ(better.solve.status, SolverStatus::Solved);
  EXPECT_DOUBLE_EQ(better.solve.residual, 4e-7);
  EXPECT_EQ(better.substeps, 2);
  EXPECT_EQ(better.splitFrom, SolverStatus::AlmostSolved);
  EXPECT_EQ(better.solve.iterations, 3 * 10);
  EXPECT_DOUBLE_EQ(better.t, 1.0);

  EXPECT_EQ(lasts, (std::vector<bool>{false, true, true}));  // the halves are the last level
  const Result worse = run(8e-5, 1);  // the first half is AlmostSolved too, at the last level it may split
  EXPECT_EQ(worse.solve.status, SolverStatus::AlmostSolved);
  EXPECT_DOUBLE_EQ(worse.solve.residual, 5e-5);
  EXPECT_EQ(worse.substeps, 1);
  EXPECT_EQ(worse.solve.iterations, 3 * 10);  // the whole step and the two halves tried
  EXPECT_DOUBLE_EQ(worse.t, 1.0);

  const Result deeper = run(8e-5, 2);  // that half is split again: quarters at 2e-7 (t > 0) and 8e-5
  EXPECT_EQ(deeper.solve.status, SolverStatus::AlmostSolved);
  EXPECT_EQ(deeper.solve.iterations, 5 * 10);  // whole, first half, its two quarters, second half
  EXPECT_EQ(lasts, (std::vector<bool>{false, false, true, true, false}));  // the quarters are the last level

  const Result asIs = run(4e-7, 0);
  EXPECT_EQ(asIs.solve.status, SolverStatus::AlmostSolved);
  EXPECT_EQ(asIs.solve.iterations, 10);
  EXPECT_EQ(lasts, std::vector<bool>{true});  // accepted as it is: the whole step is the last level
  // The first half of a failed step is AlmostSolved, its quarters stall: the half stands (no failure).
  {
    StepSettings settings;
    settings.dt = 1.0;
    settings.maxSplits = 2;
    settings.splitAlmostSolved = 2;
    ProblemExport exporter;
    SplitMemory memory;
    const auto stepOnce = [&](const Clocked& s, bool) {
      Result r;
      r.solve.iterations = 10;
      r.t = s.t + settings.dt;
      const bool quarter = settings.dt == 0.25;
      r.solve.residual = settings.dt == 1.0 ? 1e-3 : quarter ? 1e-3 : s.t == 0.0 ? 3e-5 : 2e-7;
      r.solve.status = r.solve.residual <= 1e-6   ? SolverStatus::Solved
                       : r.solve.residual <= 1e-4 ? SolverStatus::AlmostSolved
                                                  : SolverStatus::Stalled;
      return r;
    };
    const Result r =
        takeStep(Clocked{}, settings, exporter, memory, stepOnce, [](const Result& res, Clocked& s) { s.t = res.t; });
    EXPECT_EQ(r.solve.status, SolverStatus::AlmostSolved);
    EXPECT_DOUBLE_EQ(r.solve.residual, 3e-5);
    EXPECT_EQ(r.substeps, 2);
    EXPECT_EQ(r.solve.iterations, 4 * 10);  // whole, first half, its first quarter (stalled), second half
    EXPECT_DOUBLE_EQ(r.t, 1.0);
  }
  const Result increment = run(4e-7, 1, StepMode::Static);
  EXPECT_EQ(increment.solve.status, SolverStatus::AlmostSolved);
  EXPECT_EQ(increment.solve.iterations, 10);
}

// StepSettings::halvesAfterSplit on a scripted run of steps of dt = 1 (StepDriver.hpp, SplitMemory): a
// whole step that stalls (step 0) is taken in halves and the next two steps start in halves without a whole
// attempt (splitFrom Unsolved); a half that stalls (the first of steps 2 and 3) is taken in quarters and
// renews the count, and a quarter that stalls (step 3's first) in eighths - the level below maxSplits = 2 a
// step started in halves still has; from step 6 whole steps again. With 0 (the default), and in the static
// limit, every step is tried whole: steps 0 and 5 (whose whole step stalls) split, the others not.
TEST(StepDriver, HalvesAfterSplitStartsTheNextStepsInHalves) {
  const auto run = [](int halvesAfterSplit, StepMode mode) {
    StepSettings settings;
    settings.mode = mode;
    settings.dt = 1.0;
    settings.maxSplits = 2;
    settings.splitAlmostSolved = 0;
    settings.halvesAfterSplit = halvesAfterSplit;
    ProblemExport exporter;
    SplitMemory memory;
    int step = 0;
    const auto stepOnce = [&](const Clocked& s, bool) {
      Result r;
      r.solve.iterations = settings.dt == 1.0 ? 30 : 10;
      r.t = s.t + settings.dt;
      const bool first = s.t == step;
      const bool stalls = (settings.dt == 1.0 && (step == 0 || step == 5)) ||
                          (settings.dt == 0.5 && (step == 2 || step == 3) && first) ||
                          (settings.dt == 0.25 && step == 3 && first);
      r.solve.status = stalls ? SolverStatus::Stalled : SolverStatus::Solved;
      r.solve.residual = stalls ? 1e-3 : 1e-7;
      return r;
    };
    std::vector<Result> out;
    Clocked scene;
    for (step = 0; step < 8; ++step) {
      scene.t = step;
      out.push_back(takeStep(scene, settings, exporter, memory, stepOnce,
                             [](const Result& res, Clocked& s) { s.t = res.t; }));
      EXPECT_EQ(out.back().solve.status, SolverStatus::Solved) << "step " << step;
      EXPECT_DOUBLE_EQ(out.back().t, step + 1.0) << "step " << step;
    }
    return out;
  };
  const std::vector<Result> on = run(2, StepMode::Dynamic);
  const int substeps[8] = {2, 2, 3, 4, 2, 2, 1, 1};
  const int iterations[8] = {50, 20, 40, 60, 20, 20, 30, 30};
  const SolverStatus from[8] = {SolverStatus::Stalled,  SolverStatus::Unsolved, SolverStatus::Unsolved,
                                SolverStatus::Unsolved, SolverStatus::Unsolved, SolverStatus::Unsolved,
                                SolverStatus::Solved,   SolverStatus::Solved};
  for (int k = 0; k < 8; ++k) {
    EXPECT_EQ(on[k].substeps, substeps[k]) << "step " << k;
    EXPECT_EQ(on[k].solve.iterations, iterations[k]) << "step " << k;
    EXPECT_EQ(on[k].splitFrom, from[k]) << "step " << k;
  }
  for (StepMode mode : {StepMode::Dynamic, StepMode::Static}) {
    const std::vector<Result> off = run(mode == StepMode::Dynamic ? 0 : 2, mode);
    for (int k = 0; k < 8; ++k) {
      const bool split = k == 0 || k == 5;
      EXPECT_EQ(off[k].substeps, split ? 2 : 1) << "step " << k;
      EXPECT_EQ(off[k].solve.iterations, split ? 50 : 30) << "step " << k;
    }
  }
}

TEST(ContactDynamics, UnconvergedSolveReportsStatusAndChangesNothing) {
  const Scene scene = randomPacking(200, 6, 1.0);
  StepSettings s = packingStep();
  s.solver.maxIterations = 2;
  ContactDynamics dyn(s);
  Scene copy = scene;
  const StepResult r = dyn.step(copy);
  EXPECT_EQ(r.solve.status, SolverStatus::MaxIterations);
  EXPECT_FALSE(r.solved());
  EXPECT_TRUE(r.discs.empty());
  EXPECT_GT(r.solve.residual, s.solver.tolerance);
  EXPECT_THROW(ContactDynamics::apply(r, copy), std::logic_error);
  for (size_t i = 0; i < scene.discs.size(); ++i) {
    EXPECT_EQ(copy.discs[i].pos, scene.discs[i].pos);
    EXPECT_EQ(copy.discs[i].vel, scene.discs[i].vel);
  }
}

TEST(ContactDynamics, InfeasibleSqueezeIsReportedNotSolved) {
  // A disc between two fixed walls closer than its diameter after the step: no admissible motion.
  Scene scene;
  scene.discs.push_back(makeDisc(0, Vec2(0.0, 0.0), 1.0));
  scene.walls.push_back(makeWall(1, Vec2(-1.0, 0), Vec2(1, 0)));
  scene.walls.push_back(makeWall(2, Vec2(1.0, 0), Vec2(-1, 0)));
  scene.walls[1].vel = Vec2(-0.5, 0.0);  // closes the gap by 0.05 in one step
  StepSettings s;
  s.dt = 0.1;
  ContactDynamics dyn(s);
  const StepResult r = dyn.step(scene);
  EXPECT_FALSE(r.solved());
  EXPECT_EQ(r.solve.status, SolverStatus::Infeasible) << toString(r.solve.status);
  EXPECT_TRUE(r.discs.empty());
}

TEST(ContactDynamics, DiagnosticsAreFilled) {
  const Scene scene = randomPacking(300, 8, 0.2);
  ContactDynamics dyn(packingStep());
  const StepResult r = dyn.step(scene);
  ASSERT_TRUE(r.solved());
  EXPECT_EQ(r.solve.factorizations, r.solve.iterations + 1);
  EXPECT_EQ(static_cast<int>(r.solve.residualHistory.size()), r.solve.iterations + 1);
  EXPECT_EQ(static_cast<int>(r.solve.stepLengths.size()), r.solve.iterations);
  EXPECT_GT(r.solve.factorNnz, 0);
  EXPECT_GT(r.solve.factorizationSeconds, 0.0);
  EXPECT_EQ(r.potentialContacts, static_cast<int>(r.contacts.size()));
  EXPECT_LE(r.solve.iterations, 30);
  int counted = 0;
  std::vector<int> touched(scene.discs.size(), 0);
  for (const ContactResult& c : r.contacts) {
    counted += c.state != ContactState::Open;
    if (c.state == ContactState::Open) continue;
    touched[c.indexA] = 1;
    if (!c.wall) touched[c.indexB] = 1;
  }
  EXPECT_EQ(counted, r.activeContacts);
  EXPECT_EQ(r.looseDiscs, static_cast<int>(std::count(touched.begin(), touched.end(), 0)));
  EXPECT_LT(r.looseDiscs, static_cast<int>(scene.discs.size()) / 2);
}

// The a posteriori check (ContactSettings::verifyRounds): with a criterion that keeps no pair at all, a disc
// flying at a resting one and another falling onto the floor would pass through them; the check finds the
// overlaps of the moved scene, adds the pairs and solves again, so the step ends without penetration and
// the collision conserves momentum.
TEST(ContactDynamics, MissedPairsAreFoundAfterTheSolveAndAdded) {
  Scene scene;
  scene.discs.push_back(makeDisc(0, Vec2(0.0, 5.0), 0.5, 1.0));
  scene.discs.push_back(makeDisc(1, Vec2(1.05, 5.0), 0.5, 1.0));
  scene.discs.push_back(makeDisc(2, Vec2(5.0, 0.6), 0.5, 1.0));
  scene.discs[0].vel = Vec2(2.0, 0.0);
  scene.discs[2].vel = Vec2(0.0, -2.0);
  scene.walls.push_back(makeWall(10, Vec2(0, 0), Vec2(0, 1)));
  StepSettings s = blindStep(0.1);
  const StepResult blind = ContactDynamics(s).step(scene);
  ASSERT_TRUE(blind.solved());
  EXPECT_EQ(blind.addedContacts, 0);
  EXPECT_GT(blind.maxOverlap, 0.2);  // both pass through
  s.contacts.verifyRounds = 3;
  const StepResult r = ContactDynamics(s).step(scene);
  ASSERT_TRUE(r.solved());
  EXPECT_EQ(r.addedContacts, 2);
  EXPECT_LT(r.maxOverlap, 1e-6);
  const double m = scene.discs[0].mass;
  EXPECT_NEAR(m * (r.discs[0].vel.x() + r.discs[1].vel.x()), m * 2.0, 1e-8);  // momentum of the pair
  EXPECT_GT(r.discs[1].vel.x(), 0.5);                                           // the struck disc moves
  EXPECT_GT(r.discs[2].pos.y(), 0.5 - 1e-8);                                    // stopped by the floor
}

// The check also sees pairs that pass through each other within the step and end apart (the grains move
// along straight lines over a step): a disc flying at a resting one fast enough to come out on the other side
// is stopped against it once the pair is added: the head-on collision (theta = 1, perfectly inelastic) ends
// with the pair touching, displacements (3.0 +- 0.05) / 2 (the gap 0.05 closes), momentum conserved. Without
// the re-solve the pass is reported as an overlap of the way (2 mean radii: the centres met).
TEST(ContactDynamics, PairsThatPassThroughEachOtherWithinTheStepAreAdded) {
  Scene scene;
  scene.discs.push_back(makeDisc(0, Vec2(0.0, 5.0), 0.5, 1.0));
  scene.discs.push_back(makeDisc(1, Vec2(1.05, 5.0), 0.5, 1.0));
  scene.discs[0].vel = Vec2(30.0, 0.0);  // 3.0 over the step: ends 1.95 beyond the centre of disc 1
  StepSettings s = blindStep(0.1);
  const StepResult blind = ContactDynamics(s).step(scene);
  ASSERT_TRUE(blind.solved());
  EXPECT_NEAR(blind.discs[0].pos.x(), 3.0, 1e-8);  // through disc 1, and apart at the end
  EXPECT_NEAR(blind.maxOverlap, 2.0, 1e-8);
  s.contacts.verifyRounds = 3;
  const StepResult r = ContactDynamics(s).step(scene);
  ASSERT_TRUE(r.solved());
  EXPECT_EQ(r.addedContacts, 1);
  EXPECT_LT(r.maxOverlap, 1e-6);
  EXPECT_NEAR(r.discs[1].pos.x() - r.discs[0].pos.x(), 1.0, 1e-6);  // touching, disc 0 still behind
  EXPECT_NEAR(r.discs[0].vel.x(), 15.25, 1e-6);
  EXPECT_NEAR(r.discs[1].vel.x(), 14.75, 1e-6);
}

// A column of 400 settled discs (12 wide, about 40 high), its side wall at x = 12 removed: it collapses.
Scene openedColumn() {
  DepositionSpec spec;
  spec.count = 400;
  spec.width = 12.0;
  spec.seed = 5;
  Scene scene = depositedBox(spec);
  scene.walls.pop_back();  // the gate at x = width
  return scene;
}

// The reserve (ContactSettings::programReach): a collapsing column's long steps (most pairs of the potential
// set far apart) solved with only the pairs of the narrower criterion, the others entering a re-solve where the
// answer violates their constraint, give the answer of the whole set: the same positions and potential
// contacts, the reserve listed open with no force, and the full model's KKT conditions on every listed pair,
// the reserve's included (without the re-solves a reserve pair's constraint is violated by 0.004-0.44 L and the
// positions move by up to 0.48 L). The reserve threshold is near the solver's (verifyOverlap 1e-7 L); the
// positions agree as well as the whole set's own answer at 1e-9 agrees with it at 1e-12 (3e-5-1.5e-4 L, the
// top of the column the least resolved).
TEST(ContactDynamics, TheReserveGivesTheAnswerOfTheWholePotentialSet) {
  Scene scene = openedColumn();
  StepSettings whole = packingStep();
  whole.dt = 0.4;
  whole.solver.tolerance = 1e-9;
  whole.contacts.verifyOverlap = 1e-7;
  whole.contacts.programReach = whole.contacts.absoluteReach;
  StepSettings reserved = whole;
  reserved.contacts.programReach = 0.1;
  ContactDynamics a(whole), b(reserved);
  int withReserve = 0, reSolved = 0;
  for (int step = 0; step < 6; ++step) {
    const StepResult ra = a.step(scene);
    const StepResult rb = b.step(scene);
    ASSERT_EQ(ra.solve.status, SolverStatus::Solved) << step;
    ASSERT_EQ(rb.solve.status, SolverStatus::Solved) << step;
    EXPECT_EQ(ra.reserveContacts, 0);
    EXPECT_EQ(rb.potentialContacts, ra.potentialContacts) << step;
    withReserve += rb.reserveContacts > ra.potentialContacts / 2;
    reSolved += rb.reserveAdded > 0;
    double dx = 0.0;
    for (size_t i = 0; i < scene.discs.size(); ++i) dx = std::max(dx, (ra.discs[i].pos - rb.discs[i].pos).norm());
    EXPECT_LT(dx, 1e-3 * rb.lengthScale) << step;  // the whole set's own answer moves by 1.5e-4 L at 1e-12
    // The reserve is listed open with no force. (The forces themselves need not agree: a rigid packing's
    // contact forces are not unique, only their resultants, which the equilibrium below checks.)
    for (size_t k = rb.contacts.size() - rb.reserveContacts; k < rb.contacts.size(); ++k) {
      EXPECT_EQ(rb.contacts[k].p, 0.0);
      EXPECT_EQ(rb.contacts[k].state, ContactState::Open);
    }
    const KktReport k = checkKkt(scene, reserved, rb);
    EXPECT_LT(k.penetration, 1e-6) << step;
    EXPECT_LT(k.equilibrium, 1e-5) << step;
    ContactDynamics::apply(ra, scene);
  }
  EXPECT_GE(withReserve, 3);
  EXPECT_GE(reSolved, 1);
}

// The same column with non-associated sliding (nu = 0.2 < mu = 0.55, the force form, with the default
// tangential spring): every step solved, and the flow rule checked pair by pair on the answer
// (StepResult::penetration, the largest nu |slip| - gap' of every listed pair, the reserve's included) holds on
// the whole potential set. Without the re-solves it is violated by 0.10 and 0.17 mean radii on the two steps
// that add reserve pairs: pairs that slide past each other apart, which the overlap check does not see.
TEST(ContactDynamics, TheReserveKeepsTheNonAssociatedRuleOnEveryPotentialContact) {
  Scene scene = openedColumn();
  StepSettings s = packingStep(0.2);
  s.dt = 0.4;
  s.tangentialCompliance = StepSettings{}.tangentialCompliance;
  s.contacts.verifyOverlap = 1e-7;
  ContactDynamics dyn(s);
  int withReserve = 0, reSolved = 0;
  for (int step = 0; step < 6; ++step) {
    const StepResult r = dyn.step(scene);
    ASSERT_TRUE(r.solved()) << step;
    withReserve += r.reserveContacts > r.potentialContacts / 2;
    reSolved += r.reserveAdded > 0;
    EXPECT_LT(r.penetration, 1e-6) << step;
    ContactDynamics::apply(r, scene);
  }
  EXPECT_GE(withReserve, 3);
  EXPECT_GE(reSolved, 1);
}

// A re-solve warm-started from the answer of the same program without its last blocks
// (InteriorPointSolver::resolve), as a step's contact check re-solves with the reserve's violated pairs
// appended: the opened column's fourth step at dt 0.4 s (three taken with the whole set), the reserve's pairs
// within 0.1 L of violation by the first answer appended to the program. The warm re-solve reaches the cold
// re-solve's answer (the QP is strictly convex; to 9e-5 L, as close as this column's answers at 1e-9 come) in
// far fewer iterations: 5 against 12 (on the first four steps 9 / 9 / 7 / 5 against 11 / 12 / 12 / 12; with
// the appended rows' multipliers as in the cold start, z = -s, 11 / 11 / 10 / 12).
TEST(ContactDynamics, AWarmStartedResolveReachesTheColdAnswerInFewerIterations) {
  Scene scene = openedColumn();
  StepSettings s = packingStep();
  s.dt = 0.4;
  s.solver.tolerance = 1e-9;
  {
    StepSettings whole = s;
    whole.contacts.programReach = whole.contacts.absoluteReach;
    ContactDynamics dyn(whole);
    for (int k = 0; k < 3; ++k) ContactDynamics::apply(dyn.step(scene), scene);
  }
  PotentialContactFinder finder;
  const ReachInput reach = stepReach(scene, s);
  std::vector<PotentialContact> program, reserve;
  finder.find(scene, reach, TriangulationKind::Regular, program);
  splitReserve(program, reserve, reach, reach.discReach, reach.wallReach, s.contacts.programReach, meanRadius(scene));
  ASSERT_FALSE(reserve.empty());
  ConicProblem first, second;
  LcpProblem lcp;
  StepAssembly as;
  assembleStep(scene, s, program, as, first, lcp);
  ASSERT_FALSE(as.forceForm);
  InteriorPointSolver solver(s.solver);
  ConicSolution a, cold, warm;
  ASSERT_EQ(solver.solve(first, a).status, SolverStatus::Solved);
  const auto violation = [&](const PotentialContact& pc) { return zeroForceViolation(scene, s, pc, as, a.y); };
  const double L = as.lengthScale;
  const int added = appendViolatedReserve(program, reserve, 1e-7 * L, kReserveMargin * L, true, false, violation);
  ASSERT_GT(added, 0);
  assembleStep(scene, s, program, as, second, lcp);
  const SolveInfo c = solver.solve(second, cold);
  warm = a;
  const SolveInfo w = solver.resolve(second, warm);
  ASSERT_EQ(c.status, SolverStatus::Solved);
  ASSERT_EQ(w.status, SolverStatus::Solved);
  EXPECT_LT((warm.y - cold.y).lpNorm<Eigen::Infinity>(), 1e-3);
  EXPECT_GT((a.y - cold.y).lpNorm<Eigen::Infinity>(), 3e-3);  // the appended blocks matter (4.2e-3)
  EXPECT_LE(w.iterations + 4, c.iterations);
}

}  // namespace
}  // namespace gcd::test
