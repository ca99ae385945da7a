// Assembly of one step's QP (eq. 33, or eq. 13 frictionless, or eq. 35 in the static limit) from the scene
// and its potential contacts, non-dimensionalised for the interior-point solver.
//
// Unknowns: the free DOFs of every disc, y = (dx, dy, dphi) (docs/formulation.md conventions). Prescribed DOFs
// (blocked ones, moving with vel * dt; rotations under ContactModel::RotationsLocked, fixed; rotations of
// frictionless discs, ballistic) and wall motions are constants moved to the right-hand side.
//
// Scaling: lengths in L (the mean radius R; in a short dynamic step the loads' motion theta a dt^2 times
// StepSettings::loadLengthFactor when that is shorter), rotations in L / R radians, forces in F (dynamic: the
// larger of the mean m-bar L and the mean external force; static: the mean external force, 1 if none),
// rolling moments in F R. A scaled unknown
// y^_k = y_k / dofScale_k, rows A^ = A diag(dofScale) / L, g^ = g / L, H^ = H dofScale^2 / (F L),
// f^ = f dofScale / (F L); the multipliers come back as lambda = F lambda^.
#pragma once

#include "StepSettings.hpp"
#include "contact/GrainGeometry.hpp"
#include "contact/PotentialContacts.hpp"
#include "scene/Scene.hpp"
#include "solver/ConicProblem.hpp"
#include "solver/LcpProblem.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace gcd {

struct StepAssembly {
  double lengthScale = 1.0;                       ///< L, the program's length unit
  double meanRadius = 1.0;                        ///< R, the unit of the settings in mean radii
  double forceScale = 1.0;                        ///< F
  std::vector<std::array<int, 3>> unknown;        ///< (discs) unknown of (x, y, phi), or -1 if prescribed
  std::vector<std::array<double, 3>> prescribed;  ///< (discs) displacement of prescribed DOFs
  std::vector<double> dofScale;                   ///< (unknowns) physical size of one scaled unit
  std::vector<Vec2> wallDisplacement;             ///< (walls) prescribed part: dt * vel (force-controlled:
                                                  ///< its tangential part only)
  std::vector<int> wallUnknown;                   ///< (walls) unknown of the normal displacement, or -1
  std::vector<double> mu;                         ///< (contacts) friction coefficient used
  /// (contacts) rolling-moment limit per unit normal force, min(eta_a r_a, eta_b r_b) [m] (a wall:
  /// min(eta_disc, eta_wall) r_disc); 0 when rolling is free. A contact with a limit has a third force
  /// component, its rolling moment m, with |m| <= limit p.
  std::vector<double> rollingLimit;
  std::vector<int> block;                         ///< (contacts) block of the QP, -1 if the contact has no
                                                  ///< free DOF (between prescribed bodies: not enforced)
  bool forceForm = false;                         ///< non-associated sliding: the LCP in the force form
  /// (contacts, or empty without the tangential spring) the remembered tangential force q_prev [N]
  /// (Scene::tangentialForces; 0 if none) of the contacts that carry the spring
  std::vector<double> previousTangential;
  /// (force components, or empty without the spring) R q_prev / F: what the spring subtracted from each
  /// component's kinematic offset (JamRelease.hpp rescales it with the compliance)
  Eigen::VectorXd springOffset;
};

/// Contact kinematics of eq. (33): closing du_N = BN . d + cN and slip du_T = BT . d + cT over the local
/// displacements d = (dx_i, dy_i, dphi_i[, dx_j, dy_j, dphi_j]); cN, cT carry a wall's own motion.
struct ContactJacobian {
  int ndofs = 0;  ///< 6 disc-disc; disc-wall 3, or 4 with the normal displacement of a force-controlled wall
  std::array<double, 6> BN{};
  std::array<double, 6> BT{};
  /// Relative rolling dphi_i - dphi_j (a wall: dphi_i), the work conjugate of the rolling moment.
  std::array<double, 6> BR{};
  double cN = 0.0;
  double cT = 0.0;
};

ContactJacobian contactJacobian(const Scene& scene, const PotentialContact& c, const StepAssembly& assembly);

/// mu = tan(min(phi_a, phi_b)) (YADE's FrictMat rule), 0 for ContactModel::Frictionless.
double contactFriction(const Scene& scene, const PotentialContact& c, ContactModel model);

/// The rolling-moment limit per unit normal force [m] of a pair (YADE's maxRollPl of
/// Ip2_CohFrictMat_CohFrictMat_CohFrictPhys): 0 when either eta is 0; kMaxRollingResistance min(r_a, r_b)
/// (locked) when either is kMaxRollingResistance; else min(eta_a r_a, eta_b r_b). A wall contact passes the
/// disc's radius for r_b.
inline double rollingLimit(double etaA, double rA, double etaB, double rB) {
  if (!(etaA > 0) || !(etaB > 0)) return 0.0;
  if (etaA >= kMaxRollingResistance || etaB >= kMaxRollingResistance) return kMaxRollingResistance * std::min(rA, rB);
  return std::min(etaA * rA, etaB * rB);
}

/// contactRollingLimit of the pair; 0 unless the model is ContactModel::Rolling and the contact has friction
/// (mu > 0: a frictionless contact carries no rolling moment in gcd).
double contactRollingLimit(const Scene& scene, const PotentialContact& c, ContactModel model);

/// The pair rules of a contact c (fields i, j, wall) between grains (discs or spheres) and walls of either
/// dimension, which both have frictionAngle, rollingResistance and (grains) radius: contactFriction and
/// contactRollingLimit in 2D, sphereContactFriction and sphereContactRollingLimit in 3D.
template <class Grains, class Walls, class Contact>
double pairFriction(const Grains& grains, const Walls& walls, const Contact& c, ContactModel model) {
  if (model == ContactModel::Frictionless) return 0.0;
  const double phiA = grains[c.i].frictionAngle;
  const double phiB = c.wall >= 0 ? walls[c.wall].frictionAngle : grains[c.j].frictionAngle;
  return std::tan(std::min(phiA, phiB));
}

template <class Grains, class Walls, class Contact>
double pairRollingLimit(const Grains& grains, const Walls& walls, const Contact& c, ContactModel model) {
  if (model != ContactModel::Rolling || pairFriction(grains, walls, c, model) <= 0) return 0.0;
  const auto& a = grains[c.i];
  const bool wall = c.wall >= 0;
  const double etaB = wall ? walls[c.wall].rollingResistance : grains[c.j].rollingResistance;
  const double rB = wall ? a.radius : grains[c.j].radius;
  return rollingLimit(a.rollingResistance, a.radius, etaB, rB);
}

/// A contact of friction mu slides by the non-associated rule (the force form, and the tangential spring's
/// contacts) for StepSettings::dilation in [0, mu); a negative dilation, or nu = mu, is the associated rule.
inline bool nonAssociated(double dilation, double mu) { return dilation >= 0 && mu > 0 && dilation < mu; }

enum class AssemblyForm {
  Auto,   ///< the displacement-form QP, or the force-form LCP when some contact has nu < mu or a rolling
          ///< resistance (its moment does not dilate the contact: not a QP)
  Force,  ///< the force form even when nu = mu everywhere (the associated QP through the LCP path)
};

/// Builds the scaled program: one block per contact with a free DOF, in the order of `contacts`: the
/// displacement form in `conic`, or the force form in `lcp` (assembly.forceForm says which; the other is
/// left empty).
void assembleStep(const Scene& scene, const StepSettings& settings, const std::vector<PotentialContact>& contacts,
                  StepAssembly& assembly, ConicProblem& conic, LcpProblem& lcp, AssemblyForm form = AssemblyForm::Auto);

/// Physical displacement (dx, dy, dphi) of disc i for the scaled solution y.
std::array<double, 3> discDisplacement(const StepAssembly& assembly, int i, const Eigen::VectorXd& y);
/// Physical displacement of wall w for the scaled solution y.
Vec2 wallDisplacement(const Scene& scene, const StepAssembly& assembly, int w, const Eigen::VectorXd& y);
/// Local displacements (as ContactJacobian orders them) of a contact for the scaled solution y.
std::array<double, 6> contactDisplacements(const PotentialContact& c, const StepAssembly& assembly,
                                           const Eigen::VectorXd& y);

/// How far pair c's linearised gap after the step (eq. 8, for the scaled solution y) falls short of what a pair
/// carrying no force must keep, nu |slip| (nu = min(dilation, mu) in the force form, mu otherwise): > 0 when the
/// answer violates a constraint of c that the program left out (the reserve, ContactSettings::programReach);
/// -1 for a pair between bodies the program does not move.
double zeroForceViolation(const Scene& scene, const StepSettings& settings, const PotentialContact& c,
                          const StepAssembly& assembly, const Eigen::VectorXd& y);

/// The units of a step's program (StepUnits, contact/GrainGeometry.hpp).
StepUnits stepUnits(const Scene& scene, const StepSettings& settings);

/// Free-flight displacement of every disc and wall over the step (the reach of PotentialContacts.hpp), minGap
/// in units of the program's length (stepUnits: mean radii unless the step is short).
ReachInput stepReach(const Scene& scene, const StepSettings& settings);

}  // namespace gcd
