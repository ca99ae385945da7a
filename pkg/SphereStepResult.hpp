// Output of one 3D step: the new state, the contacts with their forces, and the solver's statistics.
#pragma once

#include "StepResult.hpp"
#include "scene/SphereScene.hpp"
#include "solver/SolverStatus.hpp"

#include <vector>

namespace gcd {

/// One potential contact and its forces. Force on sphere `a` is -p n - q, on sphere `b` +p n + q; for a wall
/// contact the force on the sphere is +p n - q (n the wall's inward normal). q is tangential (q . n = 0),
/// |q| <= mu p. State: sliding when the force is on the cone or the contact point slips by more than 100
/// solver tolerances of a mean radius, sticking otherwise (open: no force).
struct SphereContactResult {
  int a = -1;                 ///< first sphere id
  int b = -1;                 ///< second sphere id, or the wall id when `wall`
  bool wall = false;
  int indexA = -1;            ///< index of sphere a in SphereScene::spheres
  int indexB = -1;            ///< index of sphere b, or of the wall in SphereScene::walls
  Vec3 normal{0.0, 0.0, 1.0}; ///< from a to b (sphere-sphere), or the wall's inward normal
  double gap = 0.0;           ///< initial gap g0 (eq. 8)
  double mu = 0.0;            ///< friction coefficient tan(min(phi_a, phi_b)) (0 when frictionless)
  double p = 0.0;             ///< normal force, >= 0
  Vec3 q{0.0, 0.0, 0.0};      ///< tangential force vector
  double closing = 0.0;       ///< normal closing displacement over the step
  Vec3 slip{0.0, 0.0, 0.0};   ///< tangential slip of the contact point over the step (a relative to b)
  Vec3 elasticSlip{0.0, 0.0, 0.0};  ///< the spring's part of the slip, R_t (q - q_prev) (0 without it)
  /// Rolling resistance (Sphere::rollingResistance): the limit per unit normal force [m], the rolling moment
  /// m (perpendicular to the normal) [N m], |m| <= rollingLimit p, acting -m on a and +m on b (a plane's
  /// sphere: -m), and the relative rolling, the part of dphi_a - dphi_b perpendicular to the normal.
  double rollingLimit = 0.0;
  Vec3 m{0.0, 0.0, 0.0};
  Vec3 rolling{0.0, 0.0, 0.0};
  ContactState state = ContactState::Open;
};

struct SphereState {
  Vec3 pos{0.0, 0.0, 0.0};
  Quat ori = Quat::Identity();
  Vec3 vel{0.0, 0.0, 0.0};
  Vec3 angVel{0.0, 0.0, 0.0};
};

struct SphereStepResult {
  SolveInfo solve;                            ///< status, iterations, residuals, factorisations, timings
  std::vector<SphereState> spheres;           ///< (spheres) new state; filled only when solved()
  std::vector<Vec3> wallPoints;               ///< (walls) new wall points
  std::vector<Vec3> wallVelocities;           ///< (walls) new velocities (changed only for force control)
  std::vector<Vec3> wallForces;               ///< (walls) total contact force on each wall
  std::vector<SphereContactResult> contacts;  ///< all potential contacts (forces zero unless solved)
  int potentialContacts = 0;
  int activeContacts = 0;                     ///< contacts carrying a force
  int looseSpheres = 0;                       ///< spheres with no active contact
  long nonEdgePairs = 0;                      ///< potential pairs that are not triangulation edges
  int substeps = 1;                           ///< 1, or the number of substeps the step was split into
  SolverStatus splitFrom = SolverStatus::Solved;  ///< when substeps > 1: the status that made it split
  int addedContacts = 0;                      ///< pairs the criterion missed, added by the a posteriori check
  /// The reserve (ContactSettings::programReach): potential contacts left out of every solve of the step, the
  /// answer keeping their constraint with no force (`contacts` lists them, open), and those a violated
  /// constraint brought into a re-solve.
  int reserveContacts = 0;
  int reserveAdded = 0;
  /// Largest overlap of the new configuration or on the way to it (a pair passing through another), in mean
  /// radii.
  double maxOverlap = 0.0;
  double flowRuleResidual = 0.0;              ///< the sliding rule checked per contact, as StepResult's
  double penetration = 0.0;
  double coneResidual = 0.0;
  double contactSeconds = 0.0;
  double assemblySeconds = 0.0;
  double stepSeconds = 0.0;
  double lengthScale = 0.0;
  double forceScale = 0.0;
  double forceResolution = 0.0;  ///< as StepResult's
  bool solved() const {
    return solve.status == SolverStatus::Solved || solve.status == SolverStatus::AlmostSolved;
  }
};

}  // namespace gcd
