#include "assembly/StepAssembler.hpp"
#include "contact/GrainGeometry.hpp"

#include <algorithm>
#include <cmath>

namespace gcd {
namespace {

// Rotation is no unknown when blocked, locked by the model, or free of contact torques (frictionless).
bool rotationPrescribed(const Disc& d, ContactModel model) {
  return (d.blocked & kDofRot) != 0 || model != ContactModel::Rolling;
}

// Prescribed rotation over the step: a blocked one spins at angVel, a locked one not at all, and a
// frictionless one ballistically under its external torque (eq. 26 with q = 0; none in the static limit).
double prescribedRotation(const Disc& d, const StepSettings& s) {
  if (d.blocked & kDofRot) return s.dt * d.angVel;
  if (s.model != ContactModel::Frictionless || s.mode == StepMode::Static) return 0.0;
  return s.dt * d.angVel + s.theta * s.dt * s.dt * d.torque / d.inertia;
}

}  // namespace

double contactFriction(const Scene& scene, const PotentialContact& c, ContactModel model) {
  return pairFriction(scene.discs, scene.walls, c, model);
}

double contactRollingLimit(const Scene& scene, const PotentialContact& c, ContactModel model) {
  return pairRollingLimit(scene.discs, scene.walls, c, model);
}

ContactJacobian contactJacobian(const Scene& scene, const PotentialContact& c, const StepAssembly& assembly) {
  ContactJacobian J;
  const Vec2& n = c.normal;
  const Vec2 t(-n.y(), n.x());
  const Disc& a = scene.discs[c.i];
  if (c.wall >= 0) {
    // Closing -n.(dx_i - dc), slip t.(dx_i - dc) - r_i dphi_i (docs/formulation.md).
    const Vec2& dc = assembly.wallDisplacement[c.wall];
    // A force-controlled wall moves by delta along n on top of dc: closing gains + delta, slip nothing.
    const bool controlled = assembly.wallUnknown[c.wall] >= 0;
    J.ndofs = controlled ? 4 : 3;
    J.BN = {-n.x(), -n.y(), 0.0, controlled ? 1.0 : 0.0, 0, 0};
    J.BT = {t.x(), t.y(), -a.radius, 0, 0, 0};
    J.BR = {0, 0, 1.0, 0, 0, 0};
    J.cN = n.dot(dc);
    J.cT = -t.dot(dc);
    return J;
  }
  // Closing n.(dx_i - dx_j), slip t.(dx_i - dx_j) + r_i dphi_i + r_j dphi_j.
  const Disc& b = scene.discs[c.j];
  J.ndofs = 6;
  J.BN = {n.x(), n.y(), 0.0, -n.x(), -n.y(), 0.0};
  J.BT = {t.x(), t.y(), a.radius, -t.x(), -t.y(), b.radius};
  J.BR = {0, 0, 1.0, 0, 0, -1.0};
  return J;
}

StepUnits stepUnits(const Scene& scene, const StepSettings& s) {
  // A platen's force spreads over about sqrt(n) contacts.
  const int nd = static_cast<int>(scene.discs.size());
  double platenForce = 0.0;
  for (const Wall& w : scene.walls)
    if (w.forceControlled) platenForce = std::max(platenForce, std::abs(w.force) / std::sqrt(std::max(nd, 1)));
  return stepUnitsOf(
      scene.discs, [&](const Disc& d) { return (d.force + d.mass * s.gravity.head<2>()).norm(); }, platenForce,
      s.mode == StepMode::Dynamic, s.theta, s.dt, s.loadLengthFactor);
}

ReachInput stepReach(const Scene& scene, const StepSettings& s) {
  ReachInput reach;
  reach.reachFactor = s.contacts.reachFactor;
  reach.absoluteReach = s.contacts.absoluteReach;
  const StepUnits units = stepUnits(scene, s);
  reach.minGap = s.contacts.minGap * (units.length / units.meanRadius);  // the search multiplies by R
  reach.maxPairsPerGrain = s.contacts.maxPairsPerGrain;
  reach.search = s.contacts.pairSearch;
  reach.allEdges = s.contacts.edges == EdgePolicy::Always ||
                   (s.contacts.edges == EdgePolicy::Auto && s.mode == StepMode::Static);
  reach.discReach.resize(scene.discs.size());
  for (size_t i = 0; i < scene.discs.size(); ++i) {
    const Disc& d = scene.discs[i];
    Vec2 u = s.dt * d.vel;
    if (s.mode == StepMode::Dynamic) {
      const Vec2 a = d.force / d.mass + s.gravity.head<2>();
      for (int k = 0; k < 2; ++k)
        if ((d.blocked & (1 << k)) == 0) u[k] += s.theta * s.dt * s.dt * a[k];
    }
    reach.discReach[i] = u;
  }
  reach.wallReach.resize(scene.walls.size());
  for (size_t w = 0; w < scene.walls.size(); ++w) {
    const Wall& wall = scene.walls[w];
    Vec2 u = s.dt * wall.vel;
    // A force-controlled platen with mass also accelerates under its force; a massless or static one has
    // no free flight to bound its motion: minGap covers it (its increments are small by construction).
    if (wall.forceControlled && s.mode == StepMode::Dynamic && wall.mass > 0)
      u += s.theta * s.dt * s.dt * wall.force / wall.mass * wall.normal.normalized();
    reach.wallReach[w] = u;
  }
  return reach;
}

void assembleStep(const Scene& scene, const StepSettings& s, const std::vector<PotentialContact>& contacts,
                  StepAssembly& as, ConicProblem& conic, LcpProblem& lcp, AssemblyForm form) {
  const int nd = static_cast<int>(scene.discs.size());
  const bool dynamic = s.mode == StepMode::Dynamic;
  const double hFactor = dynamic ? 1.0 / (s.theta * s.dt * s.dt) : 0.0;  // M-bar = M / (theta dt^2), eq. (5)

  // Scales: the length unit L (the mean radius R, or the loads' motion over a short step), rotations in
  // L / R radians, forces in F.
  const StepUnits units = stepUnits(scene, s);
  const double R = units.meanRadius, L = units.length, meanForce = units.meanForce;
  const double rotationUnit = L / R;  // 1 unless the step is short
  const double F = units.force;
  as.lengthScale = L;
  as.meanRadius = R;
  as.forceScale = F;

  // Unknowns and prescribed motion.
  as.unknown.assign(nd, {-1, -1, -1});
  as.prescribed.assign(nd, {0.0, 0.0, 0.0});
  as.dofScale.clear();
  for (int i = 0; i < nd; ++i) {
    const Disc& d = scene.discs[i];
    for (int k = 0; k < 2; ++k) {
      if (d.blocked & (1 << k)) {
        as.prescribed[i][k] = s.dt * d.vel[k];
      } else {
        as.unknown[i][k] = static_cast<int>(as.dofScale.size());
        as.dofScale.push_back(L);
      }
    }
    if (rotationPrescribed(d, s.model)) {
      as.prescribed[i][2] = prescribedRotation(d, s);
    } else {
      as.unknown[i][2] = static_cast<int>(as.dofScale.size());
      as.dofScale.push_back(rotationUnit);
    }
  }
  as.wallDisplacement.resize(scene.walls.size());
  as.wallUnknown.assign(scene.walls.size(), -1);
  for (size_t w = 0; w < scene.walls.size(); ++w) {
    const Wall& wall = scene.walls[w];
    Vec2 dc = s.dt * wall.vel;
    if (wall.forceControlled) {
      const Vec2 n = wall.normal.normalized();
      dc -= n * n.dot(dc);
      as.wallUnknown[w] = static_cast<int>(as.dofScale.size());
      as.dofScale.push_back(L);
    }
    as.wallDisplacement[w] = dc;
  }

  // Objective: eqs. (5, 27) with J-bar omega0 dt (docs/formulation.md); static limit: H = 0, f = f_ext (eq. 35),
  // plus the static regularisation epsilon (StepSettings::staticRegularization).
  const int n = static_cast<int>(as.dofScale.size());
  as.mu.resize(contacts.size());
  as.rollingLimit.resize(contacts.size());
  as.block.assign(contacts.size(), -1);
  as.previousTangential.clear();
  as.springOffset.resize(0);
  bool force = form == AssemblyForm::Force;
  for (size_t c = 0; c < contacts.size(); ++c) {
    const double mu = as.mu[c] = contactFriction(scene, contacts[c], s.model);
    as.rollingLimit[c] = contactRollingLimit(scene, contacts[c], s.model);
    force = force || nonAssociated(s.dilation, mu) || as.rollingLimit[c] > 0;
  }
  as.forceForm = force;
  conic.reset(force ? 0 : n);
  lcp.reset(force ? n : 0);
  // The grains' own loads, scaled (ConicProblem::loadLevel): in a dynamic step F may be the inertial M-bar L,
  // far above the weights when dt is short; in a static increment F is meanForce itself (1), where f's
  // largest entry is a force-controlled platen's whole force.
  conic.loadLevel = lcp.loadLevel = meanForce / F;
  Eigen::VectorXd& H = force ? lcp.H : conic.H;
  Eigen::VectorXd& fbar = force ? lcp.f : conic.f;
  const double FL = F * L;
  for (int i = 0; i < nd; ++i) {
    const Disc& d = scene.discs[i];
    const Vec2 fext = d.force + d.mass * s.gravity.head<2>();
    for (int k = 0; k < 3; ++k) {
      const int u = as.unknown[i][k];
      if (u < 0) continue;
      const double h = (k < 2 ? d.mass : d.inertia) * hFactor;
      const double v0 = k < 2 ? d.vel[k] : d.angVel;
      const double f = (k < 2 ? fext[k] : d.torque) + (dynamic ? h * v0 * s.dt : 0.0);
      const double sc = as.dofScale[u];
      H[u] = h * sc * sc / FL;
      fbar[u] = f * sc / FL;
    }
  }
  for (size_t w = 0; w < scene.walls.size(); ++w) {
    const int u = as.wallUnknown[w];
    if (u < 0) continue;
    const Wall& wall = scene.walls[w];
    const double h = wall.mass * hFactor;
    const double v0 = wall.normal.normalized().dot(wall.vel);
    H[u] = h * L * L / FL;
    fbar[u] = (wall.force + (dynamic ? h * v0 * s.dt : 0.0)) * L / FL;
  }
  // Static regularisation on the discs only: a force-controlled platen keeps its exact force balance (and
  // a platen that touches nothing is a mechanism, as it should be).
  if (!dynamic)
    for (int u = 0; u < n; ++u)
      if (std::find(as.wallUnknown.begin(), as.wallUnknown.end(), u) == as.wallUnknown.end())
        H[u] += s.staticRegularization;

  // Constraints: eq. (33) as the two rows BN +- mu BT (one row, eq. 13, when mu = 0): the QP in the
  // displacement form. Non-associated sliding (paper 4, eqs. 39-46) is assembled in the force form of
  // LcpProblem.hpp instead: per contact the forces (p, q), the kinematic rows (BN, BT) and the rows
  //     q - mu p <= 0, -q - mu p <= 0 (flow (-nu, +-1): the normal gap opens by nu |slip|), -p <= 0,
  // the last one closing the problem at nu = 0 (paper 4.1) and harmless above (|q| <= mu p implies it).
  // With rolling resistance a third component, the moment m (scaled by F R = F L / rotationUnit) against the
  // relative rolling BR (in rotationUnit radians), and the rows m - rho p <= 0, -m - rho p <= 0 with flow
  // (0, 0, +-1): the moment does not open the contact (docs/formulation.md, "Rolling resistance").
  int dofs[6];
  double bn[6], bt[6], br[6];
  for (size_t c = 0; c < contacts.size(); ++c) {
    const PotentialContact& pc = contacts[c];
    const double mu = as.mu[c];
    const double nu = force && s.dilation >= 0 ? std::min(s.dilation, mu) : mu;
    const ContactJacobian J = contactJacobian(scene, pc, as);
    const bool friction = mu > 0;
    const bool rolling = as.rollingLimit[c] > 0;
    double cN = J.cN, cT = J.cT, cR = 0.0;  // closing, slip and rolling of the prescribed motion
    int nfree = 0;
    bool freeRolling = false;  // some unknown rotates the contact (else no moment can act)
    for (int k = 0; k < J.ndofs; ++k) {
      const bool wallDof = pc.wall >= 0 && k == 3;
      const int disc = k < 3 ? pc.i : pc.j;
      const int u = wallDof ? as.wallUnknown[pc.wall] : as.unknown[disc][k % 3];
      if (u < 0) {
        const double presc = as.prescribed[disc][k % 3];
        cN += J.BN[k] * presc;
        cT += J.BT[k] * presc;
        cR += J.BR[k] * presc;
        continue;
      }
      if (J.BN[k] == 0.0 && (!friction || J.BT[k] == 0.0) && (!rolling || J.BR[k] == 0.0)) continue;
      const double sc = as.dofScale[u] / L;
      dofs[nfree] = u;
      bn[nfree] = J.BN[k] * sc;
      bt[nfree] = friction ? J.BT[k] * sc : 0.0;
      br[nfree] = rolling ? J.BR[k] * as.dofScale[u] / rotationUnit : 0.0;  // in L / R radians
      freeRolling = freeRolling || br[nfree] != 0.0;
      ++nfree;
    }
    if (nfree == 0) continue;
    if (rolling && !freeRolling) as.rollingLimit[c] = 0.0;
    if (force) {
      double rowsB[18];
      for (int k = 0; k < nfree; ++k) {
        rowsB[k] = bn[k];
        rowsB[nfree + k] = bt[k];
        rowsB[2 * nfree + k] = br[k];
      }
      // kinematics: (closing - gap, slip, rolling) = B y - c
      const double offsets[3] = {(pc.gap - cN) / L, -cT / L, -cR / rotationUnit};
      if (friction && as.rollingLimit[c] > 0) {
        const double rho = as.rollingLimit[c] / R;  // the moment in F R
        // k x r row-major: N row, T row, R row; rows: slide +, slide -, p >= 0, roll +, roll -
        const double phi[15] = {-mu, -mu, -1.0, -rho, -rho, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, -1.0};
        const double psi[15] = {-nu, -nu, -1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, -1.0};
        as.block[c] = lcp.addBlock(dofs, nfree, rowsB, offsets, 3, phi, psi, 5);
      } else if (friction) {
        const double phi[6] = {-mu, -mu, -1.0, 1.0, -1.0, 0.0};  // k x r row-major: N row, then T row
        const double psi[6] = {-nu, -nu, -1.0, 1.0, -1.0, 0.0};
        as.block[c] = lcp.addBlock(dofs, nfree, rowsB, offsets, 2, phi, psi, 3);
      } else {
        const double one[1] = {-1.0};
        as.block[c] = lcp.addBlock(dofs, nfree, rowsB, offsets, 1, one, one, 1);
      }
      continue;
    }
    // Row-major nrows x nfree: BN + mu BT, BN - mu BT.
    const int nrows = friction ? 2 : 1;
    double rows[12];
    for (int k = 0; k < nfree; ++k) {
      rows[k] = bn[k] + mu * bt[k];
      if (friction) rows[nfree + k] = bn[k] - mu * bt[k];
    }
    const double rhs[2] = {(pc.gap - cN - mu * cT) / L, (pc.gap - cN + mu * cT) / L};
    as.block[c] = conic.addBlock(ConeKind::Orthant, dofs, nfree, rows, rhs, nrows);
  }
  if (force && dynamic && s.tangentialCompliance > 0) {
    // R_t relative to each frictional contact's own tangential Delassus term (B_T H^-1 B_T'): it scales
    // with dt^2 (StepSettings::tangentialCompliance). The elastic reference q_prev enters the slip's offset:
    // slip - R_t (q - q_prev) = the plastic flow.
    lcp.compliance.setZero(lcp.forces());
    as.springOffset.setZero(lcp.forces());
    as.previousTangential.assign(contacts.size(), 0.0);
    // Only the contacts that slide non-associated (nu < mu): the others keep the rigid rule, so nu -> mu
    // approaches the associated answer.
    for (size_t c = 0; c < contacts.size(); ++c) {
      const int b = as.block[c];
      if (b < 0 || lcp.kinStart[b + 1] - lcp.kinStart[b] < 2 || !nonAssociated(s.dilation, as.mu[c]))
        continue;
      const int k0 = lcp.kinStart[b];
      const double w = lcp.delassusDiagonal(b, 1);  // a massless platen adds no term
      if (!(w > 0.0) || !std::isfinite(w)) continue;
      const double R = s.tangentialCompliance * w;
      lcp.compliance[k0 + 1] = R;
      const PotentialContact& pc = contacts[c];
      const bool wall = pc.wall >= 0;
      const auto it = scene.tangentialForces.find(
          pairKey(scene.discs[pc.i].id, wall ? scene.walls[pc.wall].id : scene.discs[pc.j].id, wall));
      if (it == scene.tangentialForces.end()) continue;
      as.previousTangential[c] = it->second;
      as.springOffset[k0 + 1] = R * it->second / F;
      lcp.c[k0 + 1] -= as.springOffset[k0 + 1];
    }
  }
}

Vec2 wallDisplacement(const Scene& scene, const StepAssembly& as, int w, const Eigen::VectorXd& y) {
  Vec2 d = as.wallDisplacement[w];
  const int u = as.wallUnknown[w];
  if (u >= 0) d += scene.walls[w].normal.normalized() * (y[u] * as.dofScale[u]);
  return d;
}

std::array<double, 6> contactDisplacements(const PotentialContact& c, const StepAssembly& as,
                                           const Eigen::VectorXd& y) {
  std::array<double, 6> d{};
  const std::array<double, 3> di = discDisplacement(as, c.i, y);
  for (int k = 0; k < 3; ++k) d[k] = di[k];
  if (c.wall >= 0) {
    const int u = as.wallUnknown[c.wall];
    if (u >= 0) d[3] = y[u] * as.dofScale[u];
  } else {
    const std::array<double, 3> dj = discDisplacement(as, c.j, y);
    for (int k = 0; k < 3; ++k) d[3 + k] = dj[k];
  }
  return d;
}

double zeroForceViolation(const Scene& scene, const StepSettings& s, const PotentialContact& pc, const StepAssembly& as,
                          const Eigen::VectorXd& y) {
  const auto moves = [&](int disc) {
    return as.unknown[disc][0] >= 0 || as.unknown[disc][1] >= 0 || as.unknown[disc][2] >= 0;
  };
  if (!moves(pc.i) && (pc.wall >= 0 ? as.wallUnknown[pc.wall] < 0 : !moves(pc.j))) return -1.0;
  const ContactJacobian J = contactJacobian(scene, pc, as);
  const std::array<double, 6> d = contactDisplacements(pc, as, y);
  double closing = J.cN, slip = J.cT;
  for (int k = 0; k < J.ndofs; ++k) {
    closing += J.BN[k] * d[k];
    slip += J.BT[k] * d[k];
  }
  const double mu = contactFriction(scene, pc, s.model);
  const double nu = as.forceForm && s.dilation >= 0 ? std::min(s.dilation, mu) : mu;
  return nu * std::abs(slip) - (pc.gap - closing);
}

std::array<double, 3> discDisplacement(const StepAssembly& as, int i, const Eigen::VectorXd& y) {
  std::array<double, 3> d = as.prescribed[i];
  for (int k = 0; k < 3; ++k) {
    const int u = as.unknown[i][k];
    if (u >= 0) d[k] = y[u] * as.dofScale[u];
  }
  return d;
}

}  // namespace gcd
