// Helpers shared by the core tests: small scenes and an independent check of a step's optimality
// conditions (equilibrium of every free DOF, friction cone, non-penetration, complementarity), computed from
// the scene and the reported contact forces only, not from the solver's internals.
#pragma once

#include "ContactDynamics.hpp"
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

struct KktReport {
  double equilibrium = 0.0;   ///< max |H dx - fbar + contact forces| over free DOFs / force scale
  double penetration = 0.0;   ///< max (closing + mu |slip| - g0) / mean radius, > 0 only if violated
  double cone = 0.0;          ///< max (|q| - mu p, -p) / force scale
  double complementarity = 0.0;  ///< max p (g0 - closing - mu |slip|) / (force scale * mean radius)
  std::string worst;          ///< where the equilibrium residual is largest
};

/// Checks eqs. (29)-(32) for a solved dynamic or static step.
inline KktReport checkKkt(const Scene& scene, const StepSettings& s, const StepResult& r) {
  KktReport rep;
  const int n = static_cast<int>(scene.discs.size());
  std::vector<std::array<double, 3>> residual(n, {0.0, 0.0, 0.0});
  const bool dynamic = s.mode == StepMode::Dynamic;
  const double hf = dynamic ? 1.0 / (s.theta * s.dt * s.dt) : 0.0;
  for (int i = 0; i < n; ++i) {
    const Disc& d = scene.discs[i];
    const Vec2 fext = d.force + d.mass * s.gravity;
    const DiscState& o = r.discs[i];
    const double dx[3] = {o.pos.x() - d.pos.x(), o.pos.y() - d.pos.y(), o.angle - d.angle};
    for (int k = 0; k < 3; ++k) {
      // The static limit's regularising inertia epsilon (scaled: F per mean radius) is part of the problem.
      const double h = dynamic ? (k < 2 ? d.mass : d.inertia) * hf
                               : s.staticRegularization * r.forceScale / (k < 2 ? r.lengthScale : 1.0 / r.lengthScale);
      const double v0 = k < 2 ? d.vel[k] : d.angVel;
      const double f = (k < 2 ? fext[k] : d.torque) + h * v0 * (dynamic ? s.dt : 0.0);
      residual[i][k] = h * dx[k] - f;
    }
  }
  const double L = r.lengthScale, F = r.forceScale;
  for (const ContactResult& c : r.contacts) {
    const Vec2 t(-c.normal.y(), c.normal.x());
    const Disc& a = scene.discs[c.indexA];
    if (c.wall) {
      residual[c.indexA][0] += -c.p * c.normal.x() + c.q * t.x();
      residual[c.indexA][1] += -c.p * c.normal.y() + c.q * t.y();
      residual[c.indexA][2] += -c.q * a.radius;
    } else {
      const Disc& b = scene.discs[c.indexB];
      for (int k = 0; k < 2; ++k) {
        residual[c.indexA][k] += c.p * c.normal[k] + c.q * t[k];
        residual[c.indexB][k] -= c.p * c.normal[k] + c.q * t[k];
      }
      residual[c.indexA][2] += c.q * a.radius;
      residual[c.indexB][2] += c.q * b.radius;
    }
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
  const double hf = 1.0 / (s.theta * s.dt * s.dt);
  const int n = static_cast<int>(scene.discs.size());
  std::vector<std::array<double, 3>> contact(n, {0.0, 0.0, 0.0});  // generalised contact force B'p
  double gp = 0.0;
  for (const ContactResult& c : r.contacts) {
    const Vec2 t(-c.normal.y(), c.normal.x());
    gp += c.gap * c.p;
    if (c.wall) {
      for (int k = 0; k < 2; ++k) contact[c.indexA][k] += -c.p * c.normal[k] + c.q * t[k];
      contact[c.indexA][2] += -c.q * scene.discs[c.indexA].radius;
    } else {
      for (int k = 0; k < 2; ++k) {
        contact[c.indexA][k] += c.p * c.normal[k] + c.q * t[k];
        contact[c.indexB][k] -= c.p * c.normal[k] + c.q * t[k];
      }
      contact[c.indexA][2] += c.q * scene.discs[c.indexA].radius;
      contact[c.indexB][2] += c.q * scene.discs[c.indexB].radius;
    }
  }
  double primal = 0.0, dual = -gp;
  for (int i = 0; i < n; ++i) {
    const Disc& d = scene.discs[i];
    const Vec2 fext = d.force + d.mass * s.gravity;
    const DiscState& o = r.discs[i];
    const double dx[3] = {o.pos.x() - d.pos.x(), o.pos.y() - d.pos.y(), o.angle - d.angle};
    for (int k = 0; k < 3; ++k) {
      const double h = (k < 2 ? d.mass : d.inertia) * hf;
      const double v0 = k < 2 ? d.vel[k] : d.angVel;
      const double fbar = (k < 2 ? fext[k] : d.torque) + h * v0 * s.dt;
      primal += 0.5 * h * dx[k] * dx[k] - fbar * dx[k];
      const double rk = fbar - contact[i][k];  // dynamic force r (eq. 34)
      dual -= 0.5 * rk * rk / h;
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
    const Vec2 f = d.force + d.mass * s.gravity + d.mass * hf * d.vel * s.dt;
    work += (std::abs(f.x()) + std::abs(f.y())) * L + std::abs(d.torque + d.inertia * hf * d.angVel * s.dt);
  }
  return work;
}

}  // namespace gcd::test
