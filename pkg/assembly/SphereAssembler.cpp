#include "assembly/SphereAssembler.hpp"

#include "assembly/StepAssembler.hpp"
#include "contact/GrainGeometry.hpp"

#include <algorithm>
#include <cmath>

namespace gcd {
namespace {

bool rotationPrescribed(const Sphere& s, int axis, ContactModel model) {
  return (s.blocked & (kSphereDofRotX << axis)) != 0 || model != ContactModel::Rolling;
}

// Prescribed rotation about one axis over the step: a blocked one spins at angVel, a locked one not at all,
// a frictionless one ballistically under its external torque (no contact torque; none in the static limit).
double prescribedRotation(const Sphere& s, int axis, const StepSettings& st) {
  if (s.blocked & (kSphereDofRotX << axis)) return st.dt * s.angVel[axis];
  if (st.model != ContactModel::Frictionless || st.mode == StepMode::Static) return 0.0;
  return st.dt * s.angVel[axis] + st.theta * st.dt * st.dt * s.torque[axis] / s.inertia;
}

}  // namespace

void tangentBasis(const Vec3& n, Vec3& t1, Vec3& t2) {
  const Vec3 axis = std::abs(n.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX();
  t1 = axis.cross(n).normalized();
  t2 = n.cross(t1);
}

double sphereContactFriction(const SphereScene& scene, const SphereContact& c, ContactModel model) {
  return pairFriction(scene.spheres, scene.walls, c, model);
}

double sphereContactRollingLimit(const SphereScene& scene, const SphereContact& c, ContactModel model) {
  return pairRollingLimit(scene.spheres, scene.walls, c, model);
}

// The rotation terms: t_k.(dphi x n) = dphi.(n x t_k), with n x t1 = t2 and n x t2 = -t1.
SphereJacobian sphereJacobian(const SphereScene& scene, const SphereContact& c, const SphereAssembly& as,
                              const Vec3& t1, const Vec3& t2) {
  SphereJacobian J;
  const Vec3& n = c.normal;
  const Sphere& a = scene.spheres[c.i];
  const auto put = [](std::array<double, 12>& row, int at, const Vec3& v) {
    for (int k = 0; k < 3; ++k) row[at + k] = v[k];
  };
  if (c.wall >= 0) {
    // Closing -n.(dx_i - dc) (+ delta for a force-controlled wall), slip P_t (dx_i - dc - r_i dphi_i x n).
    const Vec3& dc = as.wallDisplacement[c.wall];
    const bool controlled = as.wallUnknown[c.wall] >= 0;
    J.ndofs = controlled ? 7 : 6;
    put(J.BN, 0, -n);
    put(J.BT1, 0, t1);
    put(J.BT1, 3, -a.radius * t2);
    put(J.BT2, 0, t2);
    put(J.BT2, 3, a.radius * t1);
    put(J.BR1, 3, t1);
    put(J.BR2, 3, t2);
    if (controlled) J.BN[6] = 1.0;
    J.cN = n.dot(dc);
    J.cT1 = -t1.dot(dc);
    J.cT2 = -t2.dot(dc);
    return J;
  }
  // Closing n.(dx_i - dx_j), slip P_t (dx_i - dx_j + r_i dphi_i x n + r_j dphi_j x n).
  const Sphere& b = scene.spheres[c.j];
  J.ndofs = 12;
  put(J.BN, 0, n);
  put(J.BN, 6, -n);
  put(J.BT1, 0, t1);
  put(J.BT1, 3, a.radius * t2);
  put(J.BT1, 6, -t1);
  put(J.BT1, 9, b.radius * t2);
  put(J.BT2, 0, t2);
  put(J.BT2, 3, -a.radius * t1);
  put(J.BT2, 6, -t2);
  put(J.BT2, 9, -b.radius * t1);
  put(J.BR1, 3, t1);
  put(J.BR1, 9, -t1);
  put(J.BR2, 3, t2);
  put(J.BR2, 9, -t2);
  return J;
}

StepUnits sphereStepUnits(const SphereScene& scene, const StepSettings& s) {
  // A platen's force spreads over about n^(2/3) contacts.
  const int ns = static_cast<int>(scene.spheres.size());
  double platenForce = 0.0;
  for (const Plane& w : scene.walls)
    if (w.forceControlled)
      platenForce = std::max(platenForce, std::abs(w.force) / std::cbrt(std::max(ns, 1)) / std::cbrt(std::max(ns, 1)));
  return stepUnitsOf(
      scene.spheres, [&](const Sphere& sp) { return (sp.force + sp.mass * s.gravity).norm(); }, platenForce,
      s.mode == StepMode::Dynamic, s.theta, s.dt, s.loadLengthFactor);
}

SphereReach sphereStepReach(const SphereScene& scene, const StepSettings& s) {
  SphereReach reach;
  reach.reachFactor = s.contacts.reachFactor;
  reach.absoluteReach = s.contacts.absoluteReach;
  const StepUnits units = sphereStepUnits(scene, s);
  reach.minGap = s.contacts.minGap * (units.length / units.meanRadius);  // the search multiplies by R
  reach.maxPairsPerGrain = s.contacts.maxPairsPerGrain;
  reach.search = s.contacts.pairSearch;
  reach.allEdges = s.contacts.edges == EdgePolicy::Always ||
                   (s.contacts.edges == EdgePolicy::Auto && s.mode == StepMode::Static);
  reach.sphereReach.resize(scene.spheres.size());
  for (size_t i = 0; i < scene.spheres.size(); ++i) {
    const Sphere& sp = scene.spheres[i];
    Vec3 u = s.dt * sp.vel;
    if (s.mode == StepMode::Dynamic) {
      const Vec3 acc = sp.force / sp.mass + s.gravity;
      for (int k = 0; k < 3; ++k)
        if ((sp.blocked & (1 << k)) == 0) u[k] += s.theta * s.dt * s.dt * acc[k];
    }
    reach.sphereReach[i] = u;
  }
  reach.wallReach.resize(scene.walls.size());
  for (size_t w = 0; w < scene.walls.size(); ++w) {
    const Plane& wall = scene.walls[w];
    Vec3 u = s.dt * wall.vel;
    if (wall.forceControlled && s.mode == StepMode::Dynamic && wall.mass > 0)
      u += s.theta * s.dt * s.dt * wall.force / wall.mass * wall.normal.normalized();
    reach.wallReach[w] = u;
  }
  return reach;
}

PairKey spherePairKey(const SphereScene& scene, const SphereContact& c, double& sign) {
  const int a = scene.spheres[c.i].id;
  if (c.wall >= 0) {
    sign = 1.0;
    return pairKey(a, scene.walls[c.wall].id, true);
  }
  const int b = scene.spheres[c.j].id;
  sign = a <= b ? 1.0 : -1.0;
  return pairKey(a, b, false);
}

void assembleSphereStep(const SphereScene& scene, const StepSettings& s, const std::vector<SphereContact>& contacts,
                        SphereAssembly& as, ConicProblem& conic, LcpProblem& lcp, bool forceForm) {
  const int ns = static_cast<int>(scene.spheres.size());
  const bool dynamic = s.mode == StepMode::Dynamic;
  const double hFactor = dynamic ? 1.0 / (s.theta * s.dt * s.dt) : 0.0;  // M-bar = M / (theta dt^2), eq. (5)

  // Scales, as in 2D: the length unit L (the mean radius R, or the loads' motion over a short step),
  // rotations in L / R radians, forces in F, rolling moments in F R.
  const StepUnits units = sphereStepUnits(scene, s);
  const double R = units.meanRadius, L = units.length, meanForce = units.meanForce;
  const double rotationUnit = L / R;  // 1 unless the step is short
  const double F = units.force;
  as.lengthScale = L;
  as.meanRadius = R;
  as.forceScale = F;

  // Unknowns and prescribed motion.
  as.unknown.assign(ns, {-1, -1, -1, -1, -1, -1});
  as.prescribed.assign(ns, {0.0, 0.0, 0.0, 0.0, 0.0, 0.0});
  as.dofScale.clear();
  for (int i = 0; i < ns; ++i) {
    const Sphere& sp = scene.spheres[i];
    for (int k = 0; k < 3; ++k) {
      if (sp.blocked & (1 << k)) {
        as.prescribed[i][k] = s.dt * sp.vel[k];
      } else {
        as.unknown[i][k] = static_cast<int>(as.dofScale.size());
        as.dofScale.push_back(L);
      }
    }
    for (int k = 0; k < 3; ++k) {
      if (rotationPrescribed(sp, k, s.model)) {
        as.prescribed[i][3 + k] = prescribedRotation(sp, k, s);
      } else {
        as.unknown[i][3 + k] = static_cast<int>(as.dofScale.size());
        as.dofScale.push_back(rotationUnit);
      }
    }
  }
  as.wallDisplacement.resize(scene.walls.size());
  as.wallUnknown.assign(scene.walls.size(), -1);
  for (size_t w = 0; w < scene.walls.size(); ++w) {
    const Plane& wall = scene.walls[w];
    Vec3 dc = s.dt * wall.vel;
    if (wall.forceControlled) {
      const Vec3 n = wall.normal.normalized();
      dc -= n * n.dot(dc);
      as.wallUnknown[w] = static_cast<int>(as.dofScale.size());
      as.dofScale.push_back(L);
    }
    as.wallDisplacement[w] = dc;
  }

  // Objective: eqs. (5, 27) for every DOF (J-bar omega0 dt); static limit: H = 0, f = f_ext (eq. 35) plus the
  // static regularisation on the spheres.
  const int n = static_cast<int>(as.dofScale.size());
  as.mu.resize(contacts.size());
  as.rollingLimit.resize(contacts.size());
  for (size_t c = 0; c < contacts.size(); ++c) {
    const double mu = as.mu[c] = sphereContactFriction(scene, contacts[c], s.model);
    as.rollingLimit[c] = sphereContactRollingLimit(scene, contacts[c], s.model);
    forceForm = forceForm || nonAssociated(s.dilation, mu) || as.rollingLimit[c] > 0;
  }
  as.forceForm = forceForm;
  conic.reset(forceForm ? 0 : n);
  lcp.reset(forceForm ? n : 0);
  conic.loadLevel = lcp.loadLevel = meanForce / F;  // as in StepAssembler.cpp
  Eigen::VectorXd& H = forceForm ? lcp.H : conic.H;
  Eigen::VectorXd& fbar = forceForm ? lcp.f : conic.f;
  const double FL = F * L;
  for (int i = 0; i < ns; ++i) {
    const Sphere& sp = scene.spheres[i];
    const Vec3 fext = sp.force + sp.mass * s.gravity;
    for (int k = 0; k < 6; ++k) {
      const int u = as.unknown[i][k];
      if (u < 0) continue;
      const double h = (k < 3 ? sp.mass : sp.inertia) * hFactor;
      const double v0 = k < 3 ? sp.vel[k] : sp.angVel[k - 3];
      const double f = (k < 3 ? fext[k] : sp.torque[k - 3]) + (dynamic ? h * v0 * s.dt : 0.0);
      const double sc = as.dofScale[u];
      H[u] = h * sc * sc / FL;
      fbar[u] = f * sc / FL;
      if (!dynamic) H[u] += s.staticRegularization;
    }
  }
  for (size_t w = 0; w < scene.walls.size(); ++w) {
    const int u = as.wallUnknown[w];
    if (u < 0) continue;
    const Plane& wall = scene.walls[w];
    const double h = wall.mass * hFactor;
    const double v0 = wall.normal.normalized().dot(wall.vel);
    H[u] = h * L * L / FL;
    fbar[u] = (wall.force + (dynamic ? h * v0 * s.dt : 0.0)) * L / FL;
  }

  // Constraints: per contact the cone (g0 - closing, mu slip) in K^3, or one orthant row when mu = 0 (the
  // force form: the header).
  as.block.assign(contacts.size(), -1);
  as.tangent.resize(contacts.size());
  int dofs[13];
  double bn[13], bt1[13], bt2[13], br1[13], br2[13];
  for (size_t c = 0; c < contacts.size(); ++c) {
    const SphereContact& pc = contacts[c];
    const double mu = as.mu[c];
    Vec3& t1 = as.tangent[c][0];
    Vec3& t2 = as.tangent[c][1];
    tangentBasis(pc.normal, t1, t2);
    const SphereJacobian J = sphereJacobian(scene, pc, as, t1, t2);
    const bool friction = mu > 0;
    const bool rolling = as.rollingLimit[c] > 0;
    double cN = J.cN, cT1 = J.cT1, cT2 = J.cT2;  // closing and slip of the prescribed motion
    double cR1 = 0.0, cR2 = 0.0;                 // and rolling
    bool freeRolling = false;                    // some unknown rotates the contact (else no moment can act)
    int nfree = 0;
    for (int k = 0; k < J.ndofs; ++k) {
      const bool wallDof = pc.wall >= 0 && k == 6;
      const int sphere = k < 6 ? pc.i : pc.j;
      const int u = wallDof ? as.wallUnknown[pc.wall] : as.unknown[sphere][k % 6];
      if (u < 0) {
        const double presc = as.prescribed[sphere][k % 6];
        cN += J.BN[k] * presc;
        cT1 += J.BT1[k] * presc;
        cT2 += J.BT2[k] * presc;
        cR1 += J.BR1[k] * presc;
        cR2 += J.BR2[k] * presc;
        continue;
      }
      if (J.BN[k] == 0.0 && (!friction || (J.BT1[k] == 0.0 && J.BT2[k] == 0.0)) &&
          (!rolling || (J.BR1[k] == 0.0 && J.BR2[k] == 0.0)))
        continue;
      const double sc = as.dofScale[u] / L;
      dofs[nfree] = u;
      bn[nfree] = J.BN[k] * sc;
      bt1[nfree] = friction ? J.BT1[k] * sc : 0.0;
      bt2[nfree] = friction ? J.BT2[k] * sc : 0.0;
      br1[nfree] = rolling ? J.BR1[k] * as.dofScale[u] / rotationUnit : 0.0;  // in L / R radians
      br2[nfree] = rolling ? J.BR2[k] * as.dofScale[u] / rotationUnit : 0.0;
      freeRolling = freeRolling || br1[nfree] != 0.0 || br2[nfree] != 0.0;
      ++nfree;
    }
    if (nfree == 0) continue;
    if (rolling && !freeRolling) as.rollingLimit[c] = 0.0;
    if (forceForm) {
      const double nu = s.dilation >= 0 ? std::min(s.dilation, mu) : mu;
      double rowsB[5 * 13];
      for (int k = 0; k < nfree; ++k) {
        rowsB[k] = bn[k];
        rowsB[nfree + k] = bt1[k];
        rowsB[2 * nfree + k] = bt2[k];
        rowsB[3 * nfree + k] = br1[k];
        rowsB[4 * nfree + k] = br2[k];
      }
      const double offsets[5] = {(pc.gap - cN) / L, -cT1 / L, -cT2 / L, -cR1 / rotationUnit, -cR2 / rotationUnit};
      if (friction && as.rollingLimit[c] > 0) {
        const double rho = as.rollingLimit[c] / R;  // the moment in F R
        // k x r row-major (p, q1, q2, m1, m2 rows); columns: the friction cone's three rows, the rolling
        // cone's three, then p >= 0. The rolling cone's flow has no p part: no dilation from rolling.
        const double phi[35] = {-mu, 0.0, 0.0, -rho, 0.0, 0.0, -1.0,  //
                                0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0,   //
                                0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0,   //
                                0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0,   //
                                0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0};
        double psi[35];
        std::copy(phi, phi + 35, psi);
        psi[0] = -nu;
        psi[3] = 0.0;
        as.block[c] = lcp.addBlock(dofs, nfree, rowsB, offsets, 5, phi, psi, 7, {3, 3});
      } else if (friction) {
        // k x r row-major (N, T1, T2 rows); columns: the cone's three rows, then p >= 0
        const double phi[12] = {-mu, 0.0, 0.0, -1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0};
        const double psi[12] = {-nu, 0.0, 0.0, -1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0};
        as.block[c] = lcp.addBlock(dofs, nfree, rowsB, offsets, 3, phi, psi, 4, {3});
      } else {
        const double one[1] = {-1.0};
        as.block[c] = lcp.addBlock(dofs, nfree, rowsB, offsets, 1, one, one, 1);
      }
      continue;
    }
    ConicProblem& pb = conic;
    if (!friction) {
      const double rhs = (pc.gap - cN) / L;
      as.block[c] = pb.addBlock(ConeKind::Orthant, dofs, nfree, bn, &rhs, 1);
      continue;
    }
    double rows[3 * 13];
    for (int k = 0; k < nfree; ++k) {
      rows[k] = bn[k];
      rows[nfree + k] = -mu * bt1[k];
      rows[2 * nfree + k] = -mu * bt2[k];
    }
    const double rhs[3] = {(pc.gap - cN) / L, mu * cT1 / L, mu * cT2 / L};
    as.block[c] = pb.addBlock(ConeKind::SecondOrderCone, dofs, nfree, rows, rhs, 3);
  }
  as.previousTangential.clear();
  as.springOffset.resize(0);
  if (forceForm && dynamic && s.tangentialCompliance > 0) {
    // The spring of 2D (StepAssembler.cpp) on both tangential components, only where nu < mu.
    lcp.compliance.setZero(lcp.forces());
    as.springOffset.setZero(lcp.forces());
    as.previousTangential.assign(contacts.size(), Vec3::Zero());
    for (size_t c = 0; c < contacts.size(); ++c) {
      const int b = as.block[c];
      if (b < 0 || lcp.kinStart[b + 1] - lcp.kinStart[b] < 3 || !nonAssociated(s.dilation, as.mu[c])) continue;
      const int k0 = lcp.kinStart[b];
      const double w = 0.5 * (lcp.delassusDiagonal(b, 1) + lcp.delassusDiagonal(b, 2));
      if (!(w > 0.0) || !std::isfinite(w)) continue;
      const double R = s.tangentialCompliance * w;
      lcp.compliance[k0 + 1] = lcp.compliance[k0 + 2] = R;
      double sign = 1.0;
      const auto it = scene.tangentialForces.find(spherePairKey(scene, contacts[c], sign));
      if (it == scene.tangentialForces.end()) continue;
      // Turned into this step's tangent plane (its size kept), as the contact's q.
      const Vec3& n = contacts[c].normal;
      const Vec3 stored = sign * it->second;
      Vec3 q = stored - n * n.dot(stored);
      if (q.norm() > 0) q *= stored.norm() / q.norm();
      as.previousTangential[c] = q;
      as.springOffset[k0 + 1] = R * q.dot(as.tangent[c][0]) / F;
      as.springOffset[k0 + 2] = R * q.dot(as.tangent[c][1]) / F;
      lcp.c[k0 + 1] -= as.springOffset[k0 + 1];
      lcp.c[k0 + 2] -= as.springOffset[k0 + 2];
    }
  }
}

Vec3 planeDisplacement(const SphereScene& scene, const SphereAssembly& as, int w, const Eigen::VectorXd& y) {
  Vec3 d = as.wallDisplacement[w];
  const int u = as.wallUnknown[w];
  if (u >= 0) d += scene.walls[w].normal.normalized() * (y[u] * as.dofScale[u]);
  return d;
}

std::array<double, 6> sphereDisplacement(const SphereAssembly& as, int i, const Eigen::VectorXd& y) {
  std::array<double, 6> d = as.prescribed[i];
  for (int k = 0; k < 6; ++k) {
    const int u = as.unknown[i][k];
    if (u >= 0) d[k] = y[u] * as.dofScale[u];
  }
  return d;
}

std::array<double, 12> sphereContactDisplacements(const SphereContact& c, const SphereAssembly& as,
                                                  const Eigen::VectorXd& y) {
  std::array<double, 12> d{};
  const std::array<double, 6> di = sphereDisplacement(as, c.i, y);
  for (int k = 0; k < 6; ++k) d[k] = di[k];
  if (c.wall >= 0) {
    const int u = as.wallUnknown[c.wall];
    if (u >= 0) d[6] = y[u] * as.dofScale[u];
  } else {
    const std::array<double, 6> dj = sphereDisplacement(as, c.j, y);
    for (int k = 0; k < 6; ++k) d[6 + k] = dj[k];
  }
  return d;
}

double sphereZeroForceViolation(const SphereScene& scene, const StepSettings& s, const SphereContact& pc,
                                const SphereAssembly& as, const Eigen::VectorXd& y) {
  const auto moves = [&](int sphere) {
    for (int k = 0; k < 6; ++k)
      if (as.unknown[sphere][k] >= 0) return true;
    return false;
  };
  if (!moves(pc.i) && (pc.wall >= 0 ? as.wallUnknown[pc.wall] < 0 : !moves(pc.j))) return -1.0;
  Vec3 t1, t2;
  tangentBasis(pc.normal, t1, t2);
  const SphereJacobian J = sphereJacobian(scene, pc, as, t1, t2);
  const std::array<double, 12> d = sphereContactDisplacements(pc, as, y);
  double closing = J.cN, s1 = J.cT1, s2 = J.cT2;
  for (int k = 0; k < J.ndofs; ++k) {
    closing += J.BN[k] * d[k];
    s1 += J.BT1[k] * d[k];
    s2 += J.BT2[k] * d[k];
  }
  const double mu = sphereContactFriction(scene, pc, s.model);
  const double nu = as.forceForm && s.dilation >= 0 ? std::min(s.dilation, mu) : mu;
  return nu * std::hypot(s1, s2) - (pc.gap - closing);
}

}  // namespace gcd
