#include "SphereDynamics.hpp"

#include "solver/JamRelease.hpp"

#include "InputError.hpp"
#include "StepDriver.hpp"
#include "contact/MissedContacts.hpp"
#include "scene/Validation.hpp"
#include "FlowRuleCheck.hpp"
#include "solver/ProblemIO.hpp"

#include <algorithm>
#include <utility>
#include <cmath>
#include <stdexcept>

namespace gcd {

SphereDynamics::SphereDynamics(const StepSettings& settings) { setSettings(settings); }

void SphereDynamics::setSettings(const StepSettings& settings) {
  validateSettings(settings);
  if (!solver_ || !(solver_->settings() == settings.solver))
    solver_ = std::make_unique<InteriorPointSolver>(settings.solver);
  settings_ = settings;
}

void SphereDynamics::setExport(const std::string& directory, const std::string& stem) { export_.set(directory, stem); }

// After solve round `round` (while round < verifyRounds): the reserve's pairs whose constraint the answer
// violates, then the pairs overlapping in the scene moved by the answer by more than the verification threshold
// that are not potential contacts, are appended to contacts_ (with their initial geometry). Records the largest
// overlap of the new configuration in result.maxOverlap.
int SphereDynamics::addMissedContacts(const SphereScene& scene, const SphereAssembly& as, SphereStepResult& result,
                                      int round) {
  const StepSettings& s = settings_;
  const bool add = round < s.contacts.verifyRounds;
  const double L = as.lengthScale;  // the settings' unit: the program's length (mean radii unless the step is short)
  // The reserve first: a pair overlapping by more than verifyOverlap violates its linearised gap by more.
  int added = 0;
  if (!reserve_.empty()) {
    const Eigen::VectorXd& y = unknowns(as);
    const auto violation = [&](const SphereContact& pc) { return sphereZeroForceViolation(scene, s, pc, as, y); };
    // The last round that may add takes the whole reserve if any of it is still violated.
    const int moved = appendViolatedReserve(contacts_, reserve_, s.contacts.verifyOverlap * L, kReserveMargin * L, add,
                                            round + 1 == s.contacts.verifyRounds, violation);
    result.reserveAdded += moved;
    added += moved;
  }
  moved_ = scene;
  // The pairs that can have met during the step: initial gap within the actual relative displacement.
  SphereReach swept;
  swept.sphereReach.resize(scene.spheres.size());
  swept.wallReach.resize(scene.walls.size());
  swept.reachFactor = 1.0;
  swept.absoluteReach = swept.minGap = 0.0;
  swept.maxPairsPerGrain = s.contacts.maxPairsPerGrain;
  swept.search = s.contacts.pairSearch;
  for (size_t i = 0; i < scene.spheres.size(); ++i) {
    const std::array<double, 6> d = sphereDisplacement(as, static_cast<int>(i), unknowns(as));
    swept.sphereReach[i] = Vec3(d[0], d[1], d[2]);
    moved_.spheres[i].pos += swept.sphereReach[i];
  }
  for (size_t w = 0; w < scene.walls.size(); ++w) {
    swept.wallReach[w] = planeDisplacement(scene, as, static_cast<int>(w), unknowns(as));
    moved_.walls[w].point += swept.wallReach[w];
  }
  SphereReach touching;
  touching.sphereReach.assign(scene.spheres.size(), Vec3::Zero());
  touching.wallReach.assign(scene.walls.size(), Vec3::Zero());
  touching.reachFactor = touching.absoluteReach = touching.minGap = 0.0;
  touching.maxPairsPerGrain = s.contacts.maxPairsPerGrain;
  touching.search = s.contacts.pairSearch;
  checker_.find(moved_, touching, s.contacts.triangulation, overlaps_);
  if (mayMeetOutsideProgram(swept.sphereReach, s.contacts.minGap * L)) {
    checker_.find(scene, swept, s.contacts.triangulation, candidates_);
    appendSweptOverlaps(candidates_, scene.spheres, swept.sphereReach, overlaps_);
  }
  double maxOverlap = 0.0;
  added += appendMissedContacts(contacts_, overlaps_, scene.spheres, scene.walls, s.contacts.verifyOverlap * L, add,
                                keys_, maxOverlap);
  result.maxOverlap = maxOverlap / as.meanRadius;  // reported in mean radii
  return added;
}

SphereStepResult SphereDynamics::step(const SphereScene& scene) {
  return takeStep(
      scene, settings_, export_, splitMemory_, [this](const SphereScene& s, bool last) { return stepOnce(s, last); },
      &SphereDynamics::apply);
}

SphereStepResult SphereDynamics::stepOnce(const SphereScene& scene, bool last) {
  const auto t0 = Clock::now();
  const StepSettings& s = settings_;
  validateScene(scene);
  if (s.dilation >= 0 && s.tangentialCompliance > 0 && s.mode == StepMode::Dynamic) validateUniqueIds(scene);
  SphereStepResult result;

  const auto tc = Clock::now();
  const SphereReach reach = sphereStepReach(scene, s);
  finder_.find(scene, reach, s.contacts.triangulation, contacts_);
  validateOverlaps(scene, contacts_);
  reserve_.clear();
  if (s.mode == StepMode::Dynamic && s.contacts.verifyRounds > 0 && s.contacts.programReach < s.contacts.absoluteReach)
    splitReserve(contacts_, reserve_, reach, reach.sphereReach, reach.wallReach, s.contacts.programReach,
                 meanRadius(scene));
  result.contactSeconds = secondsSince(tc);
  result.nonEdgePairs = finder_.nonEdgePairs();

  SphereAssembly as;
  bool conicAnswer = false;  // the last solve of this (sub)step was a conic one: a conic re-solve starts from it
  solveWithContactCheck(
      s, result,
      [&] {
        assembleSphereStep(scene, s, contacts_, as, problem_, lcp_);
        result.lengthScale = as.lengthScale;
        result.forceScale = as.forceScale;
        result.forceResolution = std::max(result.forceResolution, forceResolution(s.solver.tolerance, problem_.loadLevel));
      },
      [&] {
        if (export_.active())
          as.forceForm ? writeProblem(export_.nextPath(), lcp_, s.solver)
                       : writeProblem(export_.nextPath(), problem_, s.solver);
        const bool warm = std::exchange(conicAnswer, !as.forceForm);
        if (as.forceForm) return solveReleasingJams(*solver_, lcp_, as.springOffset, lcpSolution_, s.releaseJams, last);
        // A re-solve with pairs appended starts from the last answer (cold again if that fails).
        return warm ? solver_->resolve(problem_, solution_) : solver_->solve(problem_, solution_);
      },
      [&]() -> const Eigen::VectorXd& { return unknowns(as); },
      [&](int round) { return addMissedContacts(scene, as, result, round); });
  const bool solved = result.solved();
  const Eigen::VectorXd& y = unknowns(as);
  const Eigen::VectorXd& z = solution_.z;
  result.addedContacts -= result.reserveAdded;  // counted apart: not missed by the criterion
  // The reserve is listed with the program's pairs, open: the answer keeps its constraints with no force.
  const size_t programPairs = contacts_.size();
  result.reserveContacts = static_cast<int>(reserve_.size());
  contacts_.insert(contacts_.end(), reserve_.begin(), reserve_.end());
  const auto blockOf = [&](size_t c) { return c < programPairs ? as.block[c] : -1; };

  // Forces (scaled): p = z_0, q = -mu (z_1, z_2) in (t1, t2) (SphereAssembler.hpp); frictionless: p = z.
  // The force form: sigma = (p, q1, q2).
  struct Force {
    double p = 0.0, q1 = 0.0, q2 = 0.0, m1 = 0.0, m2 = 0.0;
  };
  const auto scaledForce = [&](size_t c) {
    Force f;
    if (as.forceForm) {
      const int k0 = lcp_.kinStart[as.block[c]], k = lcp_.kinStart[as.block[c] + 1] - k0;
      f.p = lcpSolution_.sigma[k0];
      if (k >= 3) {
        f.q1 = lcpSolution_.sigma[k0 + 1];
        f.q2 = lcpSolution_.sigma[k0 + 2];
      }
      if (k == 5) {
        f.m1 = lcpSolution_.sigma[k0 + 3];
        f.m2 = lcpSolution_.sigma[k0 + 4];
      }
      return f;
    }
    const int r = problem_.rowStart[as.block[c]];
    f.p = z[r];
    if (problem_.cone[as.block[c]] == ConeKind::SecondOrderCone) {
      f.q1 = -as.mu[c] * z[r + 1];
      f.q2 = -as.mu[c] * z[r + 2];
    }
    return f;
  };
  double pMax = 0.0;
  for (size_t c = 0; c < contacts_.size(); ++c)
    if (solved && blockOf(c) >= 0) pMax = std::max(pMax, scaledForce(c).p);
  const double activeBelow = 100.0 * s.solver.tolerance * std::max(1.0, pMax);  // scaled
  result.contacts.resize(contacts_.size());
  result.wallForces.assign(scene.walls.size(), Vec3::Zero());
  result.potentialContacts = static_cast<int>(contacts_.size());
  for (size_t c = 0; c < contacts_.size(); ++c) {
    const SphereContact& pc = contacts_[c];
    SphereContactResult& out = result.contacts[c];
    out.indexA = pc.i;
    out.a = scene.spheres[pc.i].id;
    out.wall = pc.wall >= 0;
    out.indexB = out.wall ? pc.wall : pc.j;
    out.b = out.wall ? scene.walls[pc.wall].id : scene.spheres[pc.j].id;
    out.normal = pc.normal;
    out.gap = pc.gap;
    const bool reserve = c >= programPairs;
    out.mu = reserve ? sphereContactFriction(scene, pc, s.model) : as.mu[c];
    if (!solved || (blockOf(c) < 0 && !reserve)) continue;
    Vec3 t1, t2;
    Force f;
    if (!reserve) {
      f = scaledForce(c);
      t1 = as.tangent[c][0];
      t2 = as.tangent[c][1];
      out.p = as.forceScale * f.p;
      out.q = as.forceScale * (f.q1 * t1 + f.q2 * t2);
      out.rollingLimit = as.rollingLimit[c];
      out.m = as.forceScale * as.meanRadius * (f.m1 * t1 + f.m2 * t2);  // moments in F R
    } else {
      tangentBasis(pc.normal, t1, t2);
      out.rollingLimit = sphereContactRollingLimit(scene, pc, s.model);
    }
    const SphereJacobian J = sphereJacobian(scene, pc, as, t1, t2);
    const std::array<double, 12> d = sphereContactDisplacements(pc, as, y);
    double closing = J.cN, s1 = J.cT1, s2 = J.cT2, roll1 = 0.0, roll2 = 0.0;
    for (int k = 0; k < J.ndofs; ++k) {
      closing += J.BN[k] * d[k];
      s1 += J.BT1[k] * d[k];
      s2 += J.BT2[k] * d[k];
      roll1 += J.BR1[k] * d[k];
      roll2 += J.BR2[k] * d[k];
    }
    out.closing = closing;
    out.slip = s1 * t1 + s2 * t2;
    out.rolling = roll1 * t1 + roll2 * t2;
    if (reserve) continue;  // open
    if (!as.previousTangential.empty()) {  // R_t (q - q_prev)
      const int k0 = lcp_.kinStart[as.block[c]];
      if (lcp_.kinStart[as.block[c] + 1] - k0 >= 3)
        out.elasticSlip = lcp_.compliance[k0 + 1] * (out.q - as.previousTangential[c]) / as.forceScale *
                          as.lengthScale;
    }
    if (out.wall) result.wallForces[pc.wall] -= out.p * pc.normal - out.q;  // minus the force on the sphere
    if (f.p <= activeBelow) {
      out.state = ContactState::Open;
    } else {
      ++result.activeContacts;
      // Sliding: the force on the cone (as in 2D), or a plastic slip beyond what the tolerance leaves a
      // sticking contact (an iterate keeps z slightly inside a second-order cone even when the contact slides;
      // the tangential spring's elastic slip is a sticking contact's).
      const double qNorm = std::hypot(f.q1, f.q2);
      const bool onCone = out.mu * f.p - qNorm <= 2e-4 * out.mu * f.p;
      const bool slips = (out.slip - out.elasticSlip).norm() > 100.0 * s.solver.tolerance * as.lengthScale;
      out.state = out.mu > 0 && !onCone && !slips ? ContactState::Sticking : ContactState::Sliding;
    }
  }

  if (solved) {
    checkFlowRule(s.dilation, result);
    std::vector<char> touched(scene.spheres.size(), 0);
    for (const SphereContactResult& c : result.contacts)
      if (c.state != ContactState::Open) {
        touched[c.indexA] = 1;
        if (!c.wall) touched[c.indexB] = 1;
      }
    result.looseSpheres = static_cast<int>(std::count(touched.begin(), touched.end(), 0));

    // New state, eq. (4) per DOF: v = (dx/dt - (1 - theta) v0) / theta for unknown DOFs (static: v = dx/dt);
    // blocked DOFs keep their velocity; rotations locked by the model end with zero spin. The orientation
    // turns by the rotation increment dphi (global frame).
    const int ns = static_cast<int>(scene.spheres.size());
    result.spheres.resize(ns);
    const bool dynamic = s.mode == StepMode::Dynamic;
    for (int i = 0; i < ns; ++i) {
      const Sphere& sp = scene.spheres[i];
      const std::array<double, 6> dx = sphereDisplacement(as, i, y);
      SphereState& o = result.spheres[i];
      o.pos = sp.pos + Vec3(dx[0], dx[1], dx[2]);
      const Vec3 dphi(dx[3], dx[4], dx[5]);
      const double angle = dphi.norm();
      o.ori = angle > 0 ? Quat(Eigen::AngleAxisd(angle, dphi / angle) * sp.ori).normalized() : sp.ori;
      for (int k = 0; k < 6; ++k) {
        const double v0 = k < 3 ? sp.vel[k] : sp.angVel[k - 3];
        double v = v0;
        const bool freeRotation = k >= 3 && (sp.blocked & (kSphereDofRotX << (k - 3))) == 0;
        if (freeRotation && s.model == ContactModel::RotationsLocked)
          v = 0.0;
        else if (as.unknown[i][k] >= 0 || freeRotation)  // unknown, or a ballistic frictionless rotation
          v = dynamic ? (dx[k] / s.dt - (1.0 - s.theta) * v0) / s.theta : dx[k] / s.dt;
        if (k < 3)
          o.vel[k] = v;
        else
          o.angVel[k - 3] = v;
      }
    }
  }
  result.wallPoints.resize(scene.walls.size());
  result.wallVelocities.resize(scene.walls.size());
  for (int w = 0; w < static_cast<int>(scene.walls.size()); ++w) {
    const Plane& wall = scene.walls[w];
    result.wallPoints[w] = wall.point;
    result.wallVelocities[w] = wall.vel;
    if (!solved) continue;
    const Vec3 dc = planeDisplacement(scene, as, w, y);
    result.wallPoints[w] += dc;
    if (as.wallUnknown[w] >= 0) {
      const Vec3 n = wall.normal.normalized();
      const double v0 = n.dot(wall.vel), dn = n.dot(dc);
      const double v = s.mode == StepMode::Dynamic ? (dn / s.dt - (1.0 - s.theta) * v0) / s.theta : dn / s.dt;
      result.wallVelocities[w] = wall.vel + n * (v - v0);
    }
  }
  result.stepSeconds = secondsSince(t0);
  return result;
}

void SphereDynamics::apply(const SphereStepResult& result, SphereScene& scene) {
  if (!result.solved()) throw std::logic_error("SphereDynamics::apply: the step is not solved");
  if (result.spheres.size() != scene.spheres.size() || result.wallPoints.size() != scene.walls.size() ||
      result.wallVelocities.size() != scene.walls.size())
    throw std::logic_error("SphereDynamics::apply: result does not match the scene");
  for (size_t i = 0; i < scene.spheres.size(); ++i) {
    Sphere& sp = scene.spheres[i];
    const SphereState& o = result.spheres[i];
    sp.pos = o.pos;
    sp.ori = o.ori;
    sp.vel = o.vel;
    sp.angVel = o.angVel;
  }
  for (size_t w = 0; w < scene.walls.size(); ++w) {
    scene.walls[w].point = result.wallPoints[w];
    scene.walls[w].vel = result.wallVelocities[w];
  }
  rememberTangentialForces(result, scene);
}

void rememberTangentialForces(const SphereStepResult& result, SphereScene& scene) {
  scene.tangentialForces.clear();
  for (const SphereContactResult& c : result.contacts) {
    if (c.state == ContactState::Open || c.q.squaredNorm() == 0.0) continue;
    const bool smallerFirst = c.wall || c.a <= c.b;
    scene.tangentialForces[pairKey(c.a, c.b, c.wall)] = smallerFirst ? c.q : Vec3(-c.q);
  }
}

}  // namespace gcd
