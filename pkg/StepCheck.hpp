// An independent check of a solved step's optimality conditions (eqs. 29-32) computed from the scene and
// the reported contact forces only, not from the solver's internals: equilibrium of every free DOF, the
// friction cone, non-penetration with the associated rule's dilation mu |slip|, and complementarity. Used by
// the tests and by gcd-bench on every case it times. (Non-associated steps: FlowRuleCheck.hpp.)
#pragma once

#include "SphereStepResult.hpp"
#include "StepResult.hpp"
#include "StepSettings.hpp"
#include "contact/SphereContacts.hpp"
#include "scene/Scene.hpp"
#include "scene/SphereScene.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace gcd {

struct KktReport {
  double equilibrium = 0.0;   ///< max |H dx - fbar + contact forces| over free DOFs / force scale (torques: F R)
  double penetration = 0.0;   ///< max (closing + mu |slip| - g0) / L (the program's length unit), > 0 only if violated
  double cone = 0.0;          ///< max (|q| - mu p, -p) / force scale
  double complementarity = 0.0;  ///< max p (g0 - closing - mu |slip|) / (force scale * L)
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
  const double L = r.lengthScale, F = r.forceScale, R = meanRadius(scene);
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
      const double scale = k < 2 ? F : F * R;  // torques in F R, the program's unit of moments
      const double e = std::abs(residual[i][k]) / scale;
      if (e > rep.equilibrium) {
        rep.equilibrium = e;
        rep.worst = "disc " + std::to_string(d.id) + " dof " + std::to_string(k);
      }
    }
  }
  return rep;
}

struct SphereKktReport {
  double equilibrium = 0.0;      ///< max |M-bar dx - f-bar - contact forces| over free DOFs / force scale
  double penetration = 0.0;      ///< max (closing + mu |slip| - g0) / mean radius, > 0 only if violated
  double cone = 0.0;             ///< max (|q| - mu p, -p, |q . n|) / force scale, and the rolling moment's
                                 ///< (|m| - rollingLimit p, |m . n|) / (force scale * mean radius)
  double complementarity = 0.0;  ///< max p (g0 - closing - mu |slip|) / (force scale * mean radius)
  std::string worst;             ///< where the equilibrium residual is largest
};

/// Checks a dynamic (or static) step of `scene` from its result alone: equilibrium of every free DOF with
/// the reported forces (torques r n x q and the rolling moments m), the friction and rolling cones, the associated-rule constraint, complementarity.
inline SphereKktReport checkSphereKkt(const SphereScene& scene, const StepSettings& s, const SphereStepResult& r) {
  SphereKktReport k;
  const int n = static_cast<int>(scene.spheres.size());
  std::vector<Vec3> force(n, Vec3::Zero()), torque(n, Vec3::Zero());
  double fScale = 0.0, pMax = 0.0;
  for (const SphereContactResult& c : r.contacts) pMax = std::max(pMax, c.p);
  for (const Sphere& sp : scene.spheres) fScale = std::max(fScale, sp.mass * s.gravity.norm() + sp.force.norm());
  fScale = std::max({fScale, pMax, 1e-12});
  const double L = meanRadius(scene);
  for (const SphereContactResult& c : r.contacts) {
    const Vec3& nn = c.normal;
    if (c.wall) {
      force[c.indexA] += c.p * nn - c.q;
      torque[c.indexA] += scene.spheres[c.indexA].radius * nn.cross(c.q) - c.m;
    } else {
      force[c.indexA] += -c.p * nn - c.q;
      force[c.indexB] += c.p * nn + c.q;
      torque[c.indexA] += -scene.spheres[c.indexA].radius * nn.cross(c.q) - c.m;
      torque[c.indexB] += -scene.spheres[c.indexB].radius * nn.cross(c.q) + c.m;
    }
    k.cone = std::max({k.cone, (c.q.norm() - c.mu * c.p) / fScale, -c.p / fScale, std::abs(c.q.dot(nn)) / fScale,
                       (c.m.norm() - c.rollingLimit * c.p) / (fScale * L), std::abs(c.m.dot(nn)) / (fScale * L)});
    const double room = c.gap - c.closing - c.mu * c.slip.norm();
    k.penetration = std::max(k.penetration, -room / L);
    k.complementarity = std::max(k.complementarity, std::abs(c.p * room) / (fScale * L));
  }
  const bool dynamic = s.mode == StepMode::Dynamic;
  const double hf = dynamic ? 1.0 / (s.theta * s.dt * s.dt) : 0.0;
  for (int i = 0; i < n; ++i) {
    const Sphere& sp = scene.spheres[i];
    const SphereState& o = r.spheres[i];
    for (int a = 0; a < 6; ++a) {
      const bool rot = a >= 3;
      const int axis = a % 3;
      if (sp.blocked & (1 << a)) continue;
      if (rot && s.model != ContactModel::Rolling) continue;
      const double v0 = rot ? sp.angVel[axis] : sp.vel[axis];
      const double v1 = rot ? o.angVel[axis] : o.vel[axis];
      const double dx = dynamic ? s.dt * (s.theta * v1 + (1 - s.theta) * v0) : (rot ? 0.0 : o.pos[axis] - sp.pos[axis]);
      if (!dynamic && rot) continue;  // the static limit's rotations: checked through the forces alone
      const double m = rot ? sp.inertia : sp.mass;
      const double fext = rot ? sp.torque[axis] : sp.force[axis] + sp.mass * s.gravity[axis];
      const double contact = rot ? torque[i][axis] : force[i][axis];
      const double e = std::abs(m * hf * dx - (fext + m * hf * v0 * s.dt) - contact) / fScale;
      if (e > k.equilibrium) {
        k.equilibrium = e;
        k.worst = "sphere " + std::to_string(sp.id) + " dof " + std::to_string(a);
      }
    }
  }
  return k;
}

}  // namespace gcd
