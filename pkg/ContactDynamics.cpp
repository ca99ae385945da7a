#include "ContactDynamics.hpp"

#include "solver/JamRelease.hpp"

#include "assembly/StepAssembler.hpp"
#include "scene/Validation.hpp"
#include "InputError.hpp"
#include "StepDriver.hpp"
#include "contact/MissedContacts.hpp"
#include "FlowRuleCheck.hpp"
#include "solver/ProblemIO.hpp"
#include "util/Clock.hpp"

#include <algorithm>
#include <utility>
#include <stdexcept>

namespace gcd {

const char* toString(ContactState state) {
  switch (state) {
    case ContactState::Open: return "open";
    case ContactState::Sticking: return "sticking";
    case ContactState::Sliding: return "sliding";
  }
  return "unknown";
}

ContactDynamics::ContactDynamics(const StepSettings& settings) { setSettings(settings); }

void ContactDynamics::setSettings(const StepSettings& settings) {
  validateSettings(settings);
  if (settings.gravity.z() != 0.0)
    throw InputError("step settings: gravity[2] = " + std::to_string(settings.gravity.z()) +
                     " is outside its allowed range {0} for a 2D step (discs move in the xy plane)");
  if (!solver_ || !(solver_->settings() == settings.solver))
    solver_ = std::make_unique<InteriorPointSolver>(settings.solver);
  settings_ = settings;
}

// After solve round `round` (while round < verifyRounds): the reserve's pairs whose constraint the answer
// violates, then the pairs overlapping in the scene moved by the answer by more than the verification threshold
// that are not potential contacts, are appended to contacts_ (with their initial geometry). Records the largest
// overlap of the new configuration in result.maxOverlap.
int ContactDynamics::addMissedContacts(const Scene& scene, const StepAssembly& as, StepResult& result, int round) {
  const StepSettings& s = settings_;
  const bool add = round < s.contacts.verifyRounds;
  const double L = as.lengthScale;  // the settings' unit: the program's length (mean radii unless the step is short)
  // The reserve first: a pair overlapping by more than verifyOverlap violates its linearised gap by more.
  int added = 0;
  if (!reserve_.empty()) {
    const Eigen::VectorXd& y = solvedUnknowns(as);
    const auto violation = [&](const PotentialContact& pc) { return zeroForceViolation(scene, s, pc, as, y); };
    // The last round that may add takes the whole reserve if any of it is still violated.
    const int moved = appendViolatedReserve(contacts_, reserve_, s.contacts.verifyOverlap * L, kReserveMargin * L, add,
                                            round + 1 == s.contacts.verifyRounds, violation);
    result.reserveAdded += moved;
    added += moved;
  }
  moved_ = scene;
  // The pairs that can have met during the step: initial gap within the actual relative displacement.
  ReachInput swept;
  swept.discReach.resize(scene.discs.size());
  swept.wallReach.resize(scene.walls.size());
  swept.reachFactor = 1.0;
  swept.absoluteReach = swept.minGap = 0.0;
  swept.maxPairsPerGrain = s.contacts.maxPairsPerGrain;
  swept.search = s.contacts.pairSearch;
  for (size_t i = 0; i < scene.discs.size(); ++i) {
    const std::array<double, 3> dx = discDisplacement(as, static_cast<int>(i), solvedUnknowns(as));
    swept.discReach[i] = Vec2(dx[0], dx[1]);
    moved_.discs[i].pos += swept.discReach[i];
  }
  for (size_t w = 0; w < scene.walls.size(); ++w) {
    swept.wallReach[w] = wallDisplacement(scene, as, static_cast<int>(w), solvedUnknowns(as));
    moved_.walls[w].point += swept.wallReach[w];
  }
  ReachInput touching;
  touching.discReach.assign(scene.discs.size(), Vec2::Zero());
  touching.wallReach.assign(scene.walls.size(), Vec2::Zero());
  touching.reachFactor = touching.absoluteReach = touching.minGap = 0.0;
  touching.maxPairsPerGrain = s.contacts.maxPairsPerGrain;
  touching.search = s.contacts.pairSearch;
  checker_.find(moved_, touching, s.contacts.triangulation, overlaps_);
  if (mayMeetOutsideProgram(swept.discReach, s.contacts.minGap * L)) {
    checker_.find(scene, swept, s.contacts.triangulation, candidates_);
    appendSweptOverlaps(candidates_, scene.discs, swept.discReach, overlaps_);
  }
  double maxOverlap = 0.0;
  added += appendMissedContacts(contacts_, overlaps_, scene.discs, scene.walls, s.contacts.verifyOverlap * L, add,
                                keys_, maxOverlap);
  result.maxOverlap = maxOverlap / as.meanRadius;  // reported in mean radii
  return added;
}

void ContactDynamics::setExport(const std::string& directory, const std::string& stem) { export_.set(directory, stem); }

StepResult ContactDynamics::step(const Scene& scene) {
  return takeStep(
      scene, settings_, export_, splitMemory_, [this](const Scene& s, bool last) { return stepOnce(s, last); },
      &ContactDynamics::apply);
}

StepResult ContactDynamics::stepOnce(const Scene& scene, bool last) {
  const auto t0 = Clock::now();
  const StepSettings& s = settings_;
  validateScene(scene);
  if (s.dilation >= 0 && s.tangentialCompliance > 0 && s.mode == StepMode::Dynamic) validateUniqueIds(scene);
  StepResult result;

  const auto tc = Clock::now();
  const ReachInput reach = stepReach(scene, s);
  finder_.find(scene, reach, s.contacts.triangulation, contacts_);
  validateOverlaps(scene, contacts_);
  reserve_.clear();
  if (s.mode == StepMode::Dynamic && s.contacts.verifyRounds > 0 && s.contacts.programReach < s.contacts.absoluteReach)
    splitReserve(contacts_, reserve_, reach, reach.discReach, reach.wallReach, s.contacts.programReach,
                 meanRadius(scene));
  result.contactSeconds = secondsSince(tc);
  result.nonEdgePairs = finder_.nonEdgePairs();

  StepAssembly as;
  bool conicAnswer = false;  // the last solve of this (sub)step was a conic one: a conic re-solve starts from it
  solveWithContactCheck(
      s, result,
      [&] {
        assembleStep(scene, s, contacts_, as, conic_, lcp_);
        result.lengthScale = as.lengthScale;
        result.forceScale = as.forceScale;
        result.forceResolution = std::max(result.forceResolution, forceResolution(s.solver.tolerance, conic_.loadLevel));
      },
      [&] {
        if (export_.active())
          as.forceForm ? writeProblem(export_.nextPath(), lcp_, s.solver) : writeProblem(export_.nextPath(), conic_, s.solver);
        const bool warm = std::exchange(conicAnswer, !as.forceForm);
        if (as.forceForm) return solveReleasingJams(*solver_, lcp_, as.springOffset, lcpSolution_, s.releaseJams, last);
        // A re-solve with pairs appended starts from the last answer (cold again if that fails).
        return warm ? solver_->resolve(conic_, conicSolution_) : solver_->solve(conic_, conicSolution_);
      },
      [&]() -> const Eigen::VectorXd& { return solvedUnknowns(as); },
      [&](int round) { return addMissedContacts(scene, as, result, round); });
  const bool solved = result.solved();
  const Eigen::VectorXd& y = solvedUnknowns(as);
  result.addedContacts -= result.reserveAdded;  // counted apart: not missed by the criterion
  // The reserve is listed with the program's pairs, open: the answer keeps its constraints with no force.
  const size_t programPairs = contacts_.size();
  result.reserveContacts = static_cast<int>(reserve_.size());
  contacts_.insert(contacts_.end(), reserve_.begin(), reserve_.end());
  const auto blockOf = [&](size_t c) { return c < programPairs ? as.block[c] : -1; };

  // Contacts (scaled): displacement form p = lambda+ + lambda-, q = mu (lambda+ - lambda-) (docs/formulation.md);
  // force form p, q (, m) = sigma. Kinematics of eq. (33).
  const auto scaledForce = [&](size_t c, double& p, double& q, double* m = nullptr) {
    const int b = blockOf(c);
    if (as.forceForm) {
      const int k0 = lcp_.kinStart[b], k = lcp_.kinStart[b + 1] - k0;
      p = lcpSolution_.sigma[k0];
      q = k >= 2 ? lcpSolution_.sigma[k0 + 1] : 0.0;
      if (m) *m = k == 3 ? lcpSolution_.sigma[k0 + 2] : 0.0;
      return;
    }
    if (m) *m = 0.0;
    const Eigen::VectorXd& lambda = conicSolution_.z;
    const int r = conic_.rowStart[b];
    const bool two = conic_.rowStart[b + 1] - r == 2;
    p = lambda[r] + (two ? lambda[r + 1] : 0.0);
    q = two ? as.mu[c] * (lambda[r] - lambda[r + 1]) : 0.0;
  };
  double pMax = 0.0;
  for (size_t c = 0; c < contacts_.size(); ++c) {
    const int b = blockOf(c);
    if (b < 0) continue;
    double p, q;
    scaledForce(c, p, q);
    pMax = std::max(pMax, p);
  }
  const double activeBelow = 100.0 * s.solver.tolerance * std::max(1.0, pMax);  // scaled
  result.contacts.resize(contacts_.size());
  result.wallForces.assign(scene.walls.size(), Vec2::Zero());
  result.potentialContacts = static_cast<int>(contacts_.size());
  for (size_t c = 0; c < contacts_.size(); ++c) {
    const PotentialContact& pc = contacts_[c];
    ContactResult& out = result.contacts[c];
    out.indexA = pc.i;
    out.a = scene.discs[pc.i].id;
    out.wall = pc.wall >= 0;
    out.indexB = out.wall ? pc.wall : pc.j;
    out.b = out.wall ? scene.walls[pc.wall].id : scene.discs[pc.j].id;
    out.normal = pc.normal;
    out.gap = pc.gap;
    const bool reserve = c >= programPairs;
    out.mu = reserve ? contactFriction(scene, pc, s.model) : as.mu[c];
    const int b = blockOf(c);
    if (!solved || (b < 0 && !reserve)) continue;
    double pScaled = 0.0, qScaled = 0.0, mScaled = 0.0;
    if (!reserve) {
      scaledForce(c, pScaled, qScaled, &mScaled);
      out.p = as.forceScale * pScaled;
      out.q = as.forceScale * qScaled;
      out.m = as.forceScale * as.meanRadius * mScaled;  // moments in F R (StepAssembler.hpp)
      out.rollingLimit = as.rollingLimit[c];
    } else {
      out.rollingLimit = contactRollingLimit(scene, pc, s.model);
    }
    const ContactJacobian J = contactJacobian(scene, pc, as);
    const std::array<double, 6> d = contactDisplacements(pc, as, y);
    out.closing = J.cN;
    out.slip = J.cT;
    for (int k = 0; k < J.ndofs; ++k) {
      out.closing += J.BN[k] * d[k];
      out.slip += J.BT[k] * d[k];
      out.rolling += J.BR[k] * d[k];
    }
    if (reserve) continue;  // open
    if (!as.previousTangential.empty() && lcp_.kinStart[b + 1] - lcp_.kinStart[b] >= 2)  // R_t (q - q_prev)
      out.elasticSlip = lcp_.compliance[lcp_.kinStart[b] + 1] * (out.q - as.previousTangential[c]) /
                        as.forceScale * as.lengthScale;
    if (out.wall) {  // force on the wall: minus the force on the disc, p n - q t
      const Vec2 t(-pc.normal.y(), pc.normal.x());
      result.wallForces[pc.wall] -= out.p * pc.normal - out.q * t;
    }
    if (pScaled <= activeBelow) {
      out.state = ContactState::Open;
    } else {
      ++result.activeContacts;
      // strictly inside the cone: mu p - |q| > 2e-4 mu p (lambda+- > 1e-4 p in the displacement form)
      const bool inside = out.mu > 0 && out.mu * pScaled - std::abs(qScaled) > 2e-4 * out.mu * pScaled;
      out.state = inside ? ContactState::Sticking : ContactState::Sliding;
    }
  }

  if (solved) {
    checkFlowRule(s.dilation, result);
    std::vector<char> touched(scene.discs.size(), 0);
    for (const ContactResult& c : result.contacts)
      if (c.state != ContactState::Open) {
        touched[c.indexA] = 1;
        if (!c.wall) touched[c.indexB] = 1;
      }
    result.looseDiscs = static_cast<int>(std::count(touched.begin(), touched.end(), 0));

    // New state, eq. (4): v = (dx/dt - (1 - theta) v0) / theta for unknown DOFs (static: v = dx/dt);
    // blocked DOFs keep their velocity; rotations locked by the model end with zero spin.
    const int nd = static_cast<int>(scene.discs.size());
    result.discs.resize(nd);
    const bool dynamic = s.mode == StepMode::Dynamic;
    for (int i = 0; i < nd; ++i) {
      const Disc& d = scene.discs[i];
      const std::array<double, 3> dx = discDisplacement(as, i, y);
      DiscState& o = result.discs[i];
      o.pos = d.pos + Vec2(dx[0], dx[1]);
      o.angle = d.angle + dx[2];
      for (int k = 0; k < 3; ++k) {
        const double v0 = k < 2 ? d.vel[k] : d.angVel;
        double v = v0;
        const bool freeRotation = k == 2 && (d.blocked & kDofRot) == 0;
        if (freeRotation && s.model == ContactModel::RotationsLocked)
          v = 0.0;
        else if (as.unknown[i][k] >= 0 || freeRotation)  // unknown, or a ballistic frictionless rotation
          v = dynamic ? (dx[k] / s.dt - (1.0 - s.theta) * v0) / s.theta : dx[k] / s.dt;
        if (k < 2)
          o.vel[k] = v;
        else
          o.angVel = v;
      }
    }
  }
  result.wallPoints.resize(scene.walls.size());
  result.wallVelocities.resize(scene.walls.size());
  for (int w = 0; w < static_cast<int>(scene.walls.size()); ++w) {
    const Wall& wall = scene.walls[w];
    result.wallPoints[w] = wall.point;
    result.wallVelocities[w] = wall.vel;
    if (!solved) continue;
    const Vec2 dc = wallDisplacement(scene, as, w, y);
    result.wallPoints[w] += dc;
    if (as.wallUnknown[w] >= 0) {  // normal velocity as for an unknown DOF, eq. (4)
      const Vec2 n = wall.normal.normalized();
      const double v0 = n.dot(wall.vel), dn = n.dot(dc);
      const double v = s.mode == StepMode::Dynamic ? (dn / s.dt - (1.0 - s.theta) * v0) / s.theta : dn / s.dt;
      result.wallVelocities[w] = wall.vel + n * (v - v0);
    }
  }
  result.stepSeconds = secondsSince(t0);
  return result;
}

const Eigen::VectorXd& ContactDynamics::solvedUnknowns(const StepAssembly& as) const {
  return as.forceForm ? lcpSolution_.y : conicSolution_.y;
}

void ContactDynamics::apply(const StepResult& result, Scene& scene) {
  if (!result.solved()) throw std::logic_error("ContactDynamics::apply: the step is not solved");
  if (result.discs.size() != scene.discs.size() || result.wallPoints.size() != scene.walls.size() ||
      result.wallVelocities.size() != scene.walls.size())
    throw std::logic_error("ContactDynamics::apply: result does not match the scene");
  for (size_t i = 0; i < scene.discs.size(); ++i) {
    Disc& d = scene.discs[i];
    const DiscState& o = result.discs[i];
    d.pos = o.pos;
    d.angle = o.angle;
    d.vel = o.vel;
    d.angVel = o.angVel;
  }
  for (size_t w = 0; w < scene.walls.size(); ++w) {
    scene.walls[w].point = result.wallPoints[w];
    scene.walls[w].vel = result.wallVelocities[w];
  }
  rememberTangentialForces(result, scene);
}

void rememberTangentialForces(const StepResult& result, Scene& scene) {
  scene.tangentialForces.clear();
  for (const ContactResult& c : result.contacts)
    if (c.state != ContactState::Open && c.q != 0.0) scene.tangentialForces[pairKey(c.a, c.b, c.wall)] = c.q;
}

}  // namespace gcd
