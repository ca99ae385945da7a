// Output of one step: the new state (eq. 4), the contacts with their forces, and the solver's statistics.
#pragma once

#include "scene/Scene.hpp"
#include "solver/SolverStatus.hpp"

#include <vector>

namespace gcd {

enum class ContactState {
  Open,      ///< no force
  Sticking,  ///< force strictly inside the friction cone (no slip)
  Sliding,   ///< force on the cone |q| = mu p (or any loaded frictionless contact)
};

const char* toString(ContactState state);

/// One potential contact and its forces. Force on disc `a` is -p n - q t, on disc `b` +p n + q t, with
/// t = (-n_y, n_x); for a wall contact the force on the disc is +p n - q t (n the wall's inward normal).
struct ContactResult {
  int a = -1;            ///< first disc id
  int b = -1;            ///< second disc id, or the wall id when `wall`
  bool wall = false;
  int indexA = -1;       ///< index of disc a in Scene::discs
  int indexB = -1;       ///< index of disc b in Scene::discs, or of the wall in Scene::walls
  Vec2 normal{0.0, 0.0}; ///< from a to b (disc-disc), or the wall's inward normal
  double gap = 0.0;      ///< initial gap g0 (eq. 8)
  double mu = 0.0;       ///< friction coefficient tan(min(phi_a, phi_b)) (0 when frictionless)
  double p = 0.0;        ///< normal force, >= 0
  double q = 0.0;        ///< tangential force, |q| <= mu p
  double closing = 0.0;  ///< normal closing displacement du_N over the step (eq. 33)
  double slip = 0.0;     ///< tangential slip du_T over the step (eq. 33)
  /// The tangential spring's part of slip (StepSettings::tangentialCompliance): R_t (q - q_prev); the rest
  /// is the plastic flow, which dilates by nu. 0 when rigid.
  double elasticSlip = 0.0;
  /// Rolling resistance (Disc::rollingResistance): the limit per unit normal force [m], the rolling moment
  /// m [N m], |m| <= rollingLimit p, acting -m on disc a and +m on b (a wall's disc: -m), and the relative
  /// rolling dphi_a - dphi_b over the step (a wall: dphi_a), which m opposes (m rolling >= 0).
  double rollingLimit = 0.0;
  double m = 0.0;
  double rolling = 0.0;
  ContactState state = ContactState::Open;
};

struct DiscState {
  Vec2 pos{0.0, 0.0};
  double angle = 0.0;
  Vec2 vel{0.0, 0.0};
  double angVel = 0.0;
};

/// StepResult::forceResolution of a program with this load level (ConicProblem::loadLevel; 0: unknown, the
/// tolerance itself).
inline double forceResolution(double tolerance, double loadLevel) {
  return loadLevel > 0 && loadLevel < 1 ? tolerance / loadLevel : tolerance;
}

struct StepResult {
  SolveInfo solve;                      ///< status, iterations, residuals, factorisations, timings
  std::vector<DiscState> discs;         ///< (discs) new state; filled only when solved()
  std::vector<Vec2> wallPoints;         ///< (walls) new wall points
  std::vector<Vec2> wallVelocities;     ///< (walls) new velocities (changed only for force-controlled walls)
  std::vector<Vec2> wallForces;         ///< (walls) total contact force on each wall
  std::vector<ContactResult> contacts;  ///< all potential contacts (forces zero unless solved)
  int potentialContacts = 0;
  int activeContacts = 0;               ///< contacts carrying a force
  int looseDiscs = 0;                   ///< discs with no active contact (a direct measure of the
                                        ///< associated rule's dilation, paper 5.1)
  long nonEdgePairs = 0;                ///< potential pairs that are not triangulation edges
  int substeps = 1;                     ///< 1, or the number of substeps the step was split into
  /// When substeps > 1: the status of the whole step's solve that made it split.
  SolverStatus splitFrom = SolverStatus::Solved;
  int addedContacts = 0;                ///< pairs the criterion missed that overlapped after the solve, added
                                        ///< before solving again (ContactSettings::verifyRounds)
  /// The reserve (ContactSettings::programReach): potential contacts left out of every solve of the step, the
  /// answer keeping their constraint with no force (`contacts` lists them, open), and those a violated
  /// constraint brought into a re-solve.
  int reserveContacts = 0;
  int reserveAdded = 0;
  /// Largest overlap of the new configuration or on the way to it (a pair passing through another), in mean
  /// radii.
  double maxOverlap = 0.0;
  /// The sliding rule checked contact by contact on the step's answer (docs/formulation.md, "Checking a
  /// step"), nu = min(dilation, mu) (mu when associated), gap' = g0 - closing the gap after the step:
  /// flowRuleResidual, in mean radii weighted by the forces relative to the largest normal force p_max, the
  /// largest (p / p_max) |gap' - nu |slip|| + ((mu p - |q|) / p_max) |slip| + max(0, -q slip) / p_max (a gap
  /// under a normal force, a slip inside the cone, a slip against the force: at the most loaded contact the
  /// first is the gap error itself); penetration, in mean
  /// radii, the largest nu |slip| - gap' > 0 of any contact (admissibility); coneResidual the largest
  /// |q| - mu p > 0 relative to p_max. All three vanish at an exact solution; a solved
  /// step has them at the level of the tolerance, an AlmostSolved one shows what was accepted.
  double flowRuleResidual = 0.0;
  double penetration = 0.0;
  double coneResidual = 0.0;
  double contactSeconds = 0.0;          ///< potential-contact detection
  double assemblySeconds = 0.0;         ///< building the QP
  double stepSeconds = 0.0;             ///< whole step
  double lengthScale = 0.0;             ///< scales of the solver's non-dimensionalised problem
  double forceScale = 0.0;
  /// How finely the tolerance resolves the contact forces against the grains' own loads: tolerance /
  /// min(1, loadLevel) (ConicProblem::loadLevel), the largest over the step's solves. A gap error of
  /// tolerance length units L moves a force by M-bar times it, tolerance L / (theta g dt^2) of a grain's
  /// weight; with L the loads' motion (StepSettings::loadLengthFactor) that is tolerance times the factor.
  double forceResolution = 0.0;
  /// Solved, or AlmostSolved (a usable best iterate above the tolerance, see SolverSettings).
  bool solved() const {
    return solve.status == SolverStatus::Solved || solve.status == SolverStatus::AlmostSolved;
  }
};

}  // namespace gcd
