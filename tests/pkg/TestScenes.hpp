// Helpers shared by the core tests: small scenes and an independent check of a step's optimality
// conditions (equilibrium of every free DOF, friction cone, non-penetration, complementarity), computed from
// the scene and the reported contact forces only, not from the solver's internals.
#pragma once

#include "ContactDynamics.hpp"
#include "assembly/StepAssembler.hpp"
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

struct KktReport {
  double equilibrium = 0.0;   ///< max |H dx - fbar + contact forces| over free DOFs / force scale
  double penetration = 0.0;   ///< max (closing + mu |slip| - g0) / mean radius, > 0 only if violated
  double cone = 0.0;          ///< max (|q| - mu p, -p) / force scale
  double complementarity = 0.0;  ///< max p (g0 - closing - mu |slip|) / (force scale * mean radius)
  std::string worst;          ///< where the equilibrium residual is largest
};

/// Generalised contact force B'lambda on every disc DOF (x, y, phi) from the reported p, q and m: the term
/// the contacts add to the equilibrium H dx - fbar + B'lambda = 0 (eqs. 29-30).
inline std::vector<std::array<double, 3>> contactForces(const Scene& scene, const StepResult& r) {
  std::vector<std::array<double, 3>> out(scene.discs.size(), {0.0, 0.0, 0.0});
  for (const ContactResult& c : r.contacts) {
    const Vec2 t(-c.normal.y(), c.normal.x());
    if (c.wall) {
      for (int k = 0; k < 2; ++k) out[c.indexA][k] += -c.p * c.normal[k] + c.q * t[k];
      out[c.indexA][2] += -c.q * scene.discs[c.indexA].radius + c.m;
    } else {
      for (int k = 0; k < 2; ++k) {
        out[c.indexA][k] += c.p * c.normal[k] + c.q * t[k];
        out[c.indexB][k] -= c.p * c.normal[k] + c.q * t[k];
      }
      out[c.indexA][2] += c.q * scene.discs[c.indexA].radius + c.m;  // the rolling moment: -m on a, +m on b
      out[c.indexB][2] += c.q * scene.discs[c.indexB].radius - c.m;
    }
  }
  return out;
}

/// Per DOF of disc i: displacement dx over the step, inertia h (M-bar, J-bar; in the static limit the
/// regularising epsilon, scaled F per mean radius, which is part of the problem) and load fbar (eqs. 5, 27).
struct DofTerms {
  double dx[3], h[3], fbar[3];
};

inline DofTerms dofTerms(const Scene& scene, const StepSettings& s, const StepResult& r, int i) {
  DofTerms t{};
  const Disc& d = scene.discs[i];
  const DiscState& o = r.discs[i];
  const bool dynamic = s.mode == StepMode::Dynamic;
  const double hf = 1.0 / (s.theta * s.dt * s.dt);
  const Vec2 fext = d.force + d.mass * s.gravity.head<2>();
  const double dx[3] = {o.pos.x() - d.pos.x(), o.pos.y() - d.pos.y(), o.angle - d.angle};
  for (int k = 0; k < 3; ++k) {
    t.dx[k] = dx[k];
    t.h[k] = dynamic ? (k < 2 ? d.mass : d.inertia) * hf
                     : s.staticRegularization * r.forceScale / (k < 2 ? r.lengthScale : 1.0 / r.lengthScale);
    const double v0 = k < 2 ? d.vel[k] : d.angVel;
    t.fbar[k] = (k < 2 ? fext[k] : d.torque) + (dynamic ? t.h[k] * v0 * s.dt : 0.0);
  }
  return t;
}

/// Checks eqs. (29)-(32) for a solved dynamic or static step.
inline KktReport checkKkt(const Scene& scene, const StepSettings& s, const StepResult& r) {
  KktReport rep;
  const int n = static_cast<int>(scene.discs.size());
  const bool dynamic = s.mode == StepMode::Dynamic;
  const double hf = dynamic ? 1.0 / (s.theta * s.dt * s.dt) : 0.0;
  std::vector<std::array<double, 3>> residual = contactForces(scene, r);
  for (int i = 0; i < n; ++i) {
    const DofTerms t = dofTerms(scene, s, r, i);
    for (int k = 0; k < 3; ++k) residual[i][k] += t.h[k] * t.dx[k] - t.fbar[k];
  }
  const double L = r.lengthScale, F = r.forceScale;
  for (const ContactResult& c : r.contacts) {
    const double viol = c.closing + c.mu * std::abs(c.slip) - c.gap;
    rep.penetration = std::max(rep.penetration, viol / L);
    rep.cone = std::max({rep.cone, (std::abs(c.q) - c.mu * c.p) / F, -c.p / F});
    rep.complementarity = std::max(rep.complementarity, c.p * std::max(0.0, -viol) / (F * L));
  }
  // Force-controlled walls: their force balanced by their contacts' normal forces.
  for (int w = 0; w < static_cast<int>(scene.walls.size()); ++w) {
    const Wall& wall = scene.walls[w];
    if (!wall.forceControlled) continue;
    double carried = 0.0;
    for (const ContactResult& c : r.contacts)
      if (c.wall && c.indexB == w) carried += c.p;
    const double moved = wall.normal.normalized().dot(r.wallPoints[w] - wall.point);
    const double inertia = dynamic ? wall.mass * hf * (moved - s.dt * wall.normal.normalized().dot(wall.vel)) : 0.0;
    const double e = std::abs(carried + inertia - wall.force) / F;
    if (e > rep.equilibrium) {
      rep.equilibrium = e;
      rep.worst = "wall " + std::to_string(wall.id);
    }
  }
  for (int i = 0; i < n; ++i) {
    const Disc& d = scene.discs[i];
    const bool rotLocked = s.model == ContactModel::RotationsLocked;
    for (int k = 0; k < 3; ++k) {
      const bool blocked = (d.blocked & (1 << k)) != 0 || (k == 2 && (rotLocked || s.model == ContactModel::Frictionless));
      if (blocked) continue;
      const double scale = k < 2 ? F : F * L;
      const double e = std::abs(residual[i][k]) / scale;
      if (e > rep.equilibrium) {
        rep.equilibrium = e;
        rep.worst = "disc " + std::to_string(d.id) + " dof " + std::to_string(k);
      }
    }
  }
  return rep;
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
