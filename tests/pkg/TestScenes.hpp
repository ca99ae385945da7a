// Helpers shared by the core tests: small scenes and an independent check of a step's optimality
// conditions (equilibrium of every free DOF, friction cone, non-penetration, complementarity), computed from
// the scene and the reported contact forces only, not from the solver's internals.
#pragma once

#include "ContactDynamics.hpp"
#include "assembly/StepAssembler.hpp"
#include "StepCheck.hpp"
#include "util/Packing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace gcd::test {

constexpr double kPi = 3.14159265358979323846;

inline Disc makeDisc(int id, Vec2 pos, double radius, double density = 1.0, double frictionAngle = 0.5) {
  Disc d;
  d.id = id;
  d.pos = pos;
  d.radius = radius;
  d.mass = density * kPi * radius * radius;
  d.inertia = 0.5 * d.mass * radius * radius;
  d.frictionAngle = frictionAngle;
  return d;
}

inline Wall makeWall(int id, Vec2 point, Vec2 normal, double frictionAngle = 0.5) {
  Wall w;
  w.id = id;
  w.point = point;
  w.normal = normal;
  w.frictionAngle = frictionAngle;
  return w;
}

/// A settled deposit of n discs in a box, with a random velocity field of amplitude `speed` (so that some
/// contacts open, some slide) and optional spins.
inline Scene randomPacking(int n, std::uint64_t seed, double speed, double frictionAngle = 0.5) {
  DepositionSpec spec;
  spec.count = n;
  spec.rMin = 0.5;
  spec.rMax = 1.15;
  spec.width = std::sqrt(2.6 * n);
  spec.frictionAngle = frictionAngle;
  spec.seed = seed;
  Scene scene = depositedBox(spec);
  UniformRandom rnd(seed * 7919 + 3);
  for (Disc& d : scene.discs) {
    d.vel = speed * Vec2(2 * rnd.next() - 1, 2 * rnd.next() - 1);
    d.angVel = speed * (2 * rnd.next() - 1) / d.radius;
  }
  return scene;
}

/// A frictionless dynamic step of `dt` whose gap criterion keeps no pair at all and whose a posteriori check
/// is off (verifyRounds = 0), solved to 1e-10: the tests of that check turn it on.
inline StepSettings blindStep(double dt) {
  StepSettings s;
  s.dt = dt;
  s.model = ContactModel::Frictionless;
  s.contacts.reachFactor = s.contacts.absoluteReach = s.contacts.minGap = 0.0;
  s.solver.tolerance = 1e-10;
  s.contacts.verifyRounds = 0;
  return s;
}

/// The dynamic step of the random packings (dt = 0.08 s, gravity), with dilation nu (negative: associated).
inline StepSettings packingStep(double nu = -1.0) {
  StepSettings s;
  s.dt = 0.08;
  s.gravity = Vec3(0, -9.81, 0.0);
  s.dilation = nu;
  s.tangentialCompliance = 0.0;  // the rigid rule (the default's tangential spring is tested on its own)
  return s;
}

/// The program of one step of `scene`: potential contacts (regular triangulation), then the assembly into
/// `conic` or `lcp` (the returned StepAssembly's forceForm says which).
inline StepAssembly assembleProgram(const Scene& scene, const StepSettings& s, ConicProblem& conic, LcpProblem& lcp,
                                    AssemblyForm form = AssemblyForm::Auto) {
  PotentialContactFinder finder;
  std::vector<PotentialContact> contacts;
  finder.find(scene, stepReach(scene, s), TriangulationKind::Regular, contacts);
  StepAssembly as;
  assembleStep(scene, s, contacts, as, conic, lcp, form);
  return as;
}


/// Primal objective of eq. (33) and dual objective of eq. (34) (forces only) for a step whose prescribed
/// motion is zero (fixed walls, no blocked DOFs).
inline std::pair<double, double> primalDualObjectives(const Scene& scene, const StepSettings& s,
                                                      const StepResult& r) {
  const std::vector<std::array<double, 3>> contact = contactForces(scene, r);
  double gp = 0.0;
  for (const ContactResult& c : r.contacts) gp += c.gap * c.p;
  double primal = 0.0, dual = -gp;
  for (int i = 0; i < static_cast<int>(scene.discs.size()); ++i) {
    const DofTerms t = dofTerms(scene, s, r, i);
    for (int k = 0; k < 3; ++k) {
      primal += 0.5 * t.h[k] * t.dx[k] * t.dx[k] - t.fbar[k] * t.dx[k];
      const double rk = t.fbar[k] - contact[i][k];  // dynamic force r (eq. 34)
      dual -= 0.5 * rk * rk / t.h[k];
    }
  }
  return {primal, dual};
}

/// Work of the loads f-bar (external plus inertial M-bar v0 dt, eqs. 5, 27) over the length L: the energy
/// scale of a dynamic step.
inline double loadWork(const Scene& scene, const StepSettings& s, double L) {
  const double hf = 1.0 / (s.theta * s.dt * s.dt);
  double work = 0.0;
  for (const Disc& d : scene.discs) {
    const Vec2 f = d.force + d.mass * s.gravity.head<2>() + d.mass * hf * d.vel * s.dt;
    work += (std::abs(f.x()) + std::abs(f.y())) * L + std::abs(d.torque + d.inertia * hf * d.angVel * s.dt);
  }
  return work;
}

}  // namespace gcd::test
