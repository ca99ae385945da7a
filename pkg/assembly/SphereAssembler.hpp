// Assembly of one 3D step's conic QP (the paper's 3.8; frictionless: eq. 13; static limit: eq. 35) from the
// scene and its potential contacts, non-dimensionalised as in 2D (StepAssembler.hpp).
//
// Unknowns: the free DOFs of every sphere, y = (dx, dy, dz, dphi_x, dphi_y, dphi_z) (global frame), and the
// normal displacement of every force-controlled wall. Per contact, with the unit normal n (sphere i to
// sphere j, or the wall's inward normal) and a tangent basis (t1, t2, n x t1 = t2):
//     closing  du_N = n.(dx_i - dx_j)                     wall: -n.(dx_i - dc)
//     slip     du_T = P_t (dx_i - dx_j + r_i dphi_i x n + r_j dphi_j x n)
//                                                        wall: P_t (dx_i - dc - r_i dphi_i x n)
// as components along t1, t2. Associated friction: (g0 - du_N, mu du_T) in the second-order cone K^3 — one
// block of three rows (B_N; -mu B_T1; -mu B_T2), right-hand side (g0 - c_N, mu c_T1, mu c_T2), so that
// s = g - A y = (g0 - du_N, mu du_T). Its multipliers z give the forces p = z_0 and q = -mu (z_1, z_2) in
// (t1, t2): |q| <= mu p holds by z in K. Frictionless (mu = 0): one orthant row.
//
// Non-associated sliding (nu < mu, StepSettings::dilation) is assembled in the force form of LcpProblem.hpp
// instead: per frictional contact the forces sigma = (p, q1, q2), the kinematic rows (B_N; B_T1; B_T2) with
// offsets (g0 - c_N, -c_T1, -c_T2) (so B y - c = (closing - gap, slip)), the friction cone
// (mu p, q1, q2) in K^3 with flow psi = -diag(nu, 1, 1) (the gap opens by nu |slip|, the slip runs along q), and
// the row p >= 0 that closes the problem at nu = 0 (as in 2D); frictionless contacts: the row p >= 0 alone.
// With StepSettings::tangentialCompliance the slip has the contact spring of 2D (StepAssembler.hpp) on both
// tangential components, isotropic: R_t = eps_t (W_11 + W_22) / 2 of the contact's own tangential Delassus
// terms, against the force the pair carried at the end of the previous step turned into today's tangent plane.
// Rolling resistance (ContactModel::Rolling, Sphere::rollingResistance; always the force form): a rolling
// moment m = (m1, m2) in (t1, t2) against the relative rolling (dphi_i - dphi_j) . t_k (a wall: dphi_i . t_k),
// bounded by the second-order cone (rho p, m1, m2), rho the pair's rollingLimit (StepAssembler.hpp), whose flow
// has no normal part: relative rolling along m, and the moment never opens the contact (as in 2D; Siconos'
// rolling cone). The block is then sigma = (p, q1, q2, m1, m2) with the two cones and p >= 0.
#pragma once

#include "StepSettings.hpp"
#include "contact/GrainGeometry.hpp"
#include "contact/SphereContacts.hpp"
#include "scene/SphereScene.hpp"
#include "solver/ConicProblem.hpp"
#include "solver/LcpProblem.hpp"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace gcd {

struct SphereAssembly {
  double lengthScale = 1.0;                       ///< L, the program's length unit (StepAssembler.hpp)
  double meanRadius = 1.0;                        ///< R, the unit of the settings in mean radii
  double forceScale = 1.0;                        ///< F
  std::vector<std::array<int, 6>> unknown;        ///< (spheres) unknown of (x, y, z, phi_x, phi_y, phi_z), or -1
  std::vector<std::array<double, 6>> prescribed;  ///< (spheres) displacement of prescribed DOFs
  std::vector<double> dofScale;                   ///< (unknowns) physical size of one scaled unit
  std::vector<Vec3> wallDisplacement;             ///< (walls) prescribed part: dt * vel (force-controlled:
                                                  ///< its tangential part only)
  std::vector<int> wallUnknown;                   ///< (walls) unknown of the normal displacement, or -1
  std::vector<double> mu;                         ///< (contacts) friction coefficient used
  /// (contacts) rolling-moment limit per unit normal force [m] (rollingLimit of StepAssembler.hpp; a wall:
  /// the sphere's radius for both sides); 0 when rolling is free. A contact with a limit has the moment m.
  std::vector<double> rollingLimit;
  std::vector<int> block;                         ///< (contacts) block of the program, -1 if the contact has
                                                  ///< no free DOF (between prescribed bodies: not enforced)
  std::vector<std::array<Vec3, 2>> tangent;       ///< (contacts) the tangent basis t1, t2
  bool forceForm = false;                         ///< non-associated sliding: the LCP in the force form
  /// (contacts, or empty without the tangential spring) the remembered tangential force q_prev [N], as this
  /// step's q (SphereContactResult), turned into this step's tangent plane (0 if none)
  std::vector<Vec3> previousTangential;
  /// (force components, or empty without the spring) R q_prev / F along t1, t2: what the spring subtracted
  /// from the kinematic offsets (JamRelease.hpp rescales it with the compliance)
  Eigen::VectorXd springOffset;
};

/// A right-handed orthonormal basis (t1, t2) of the plane orthogonal to the unit vector n, with t2 = n x t1:
/// t1 = normalise(e_z x n) unless n is nearly along z (then e_x x n), so that for n in the xy plane t1 is
/// the 2D tangent (-n_y, n_x, 0) and t2 = e_z.
void tangentBasis(const Vec3& n, Vec3& t1, Vec3& t2);

/// Contact kinematics: closing = BN . d + cN and the slip components = BT_k . d + cT_k over the local
/// displacements d = (dx_i, dphi_i[, dx_j, dphi_j]) (wall: d = (dx_i, dphi_i[, delta]) with delta the normal
/// displacement of a force-controlled wall); cN, cT carry a wall's own motion.
struct SphereJacobian {
  int ndofs = 0;  ///< 12 sphere-sphere; sphere-wall 6, or 7 with a force-controlled wall
  std::array<double, 12> BN{};
  std::array<double, 12> BT1{};
  std::array<double, 12> BT2{};
  /// Relative rolling (dphi_i - dphi_j) . t_k (a wall: dphi_i . t_k), the work conjugates of the moment.
  std::array<double, 12> BR1{};
  std::array<double, 12> BR2{};
  double cN = 0.0;
  double cT1 = 0.0;
  double cT2 = 0.0;
};

SphereJacobian sphereJacobian(const SphereScene& scene, const SphereContact& c, const SphereAssembly& assembly,
                              const Vec3& t1, const Vec3& t2);

/// mu = tan(min(phi_a, phi_b)) (YADE's FrictMat rule), 0 for ContactModel::Frictionless.
double sphereContactFriction(const SphereScene& scene, const SphereContact& c, ContactModel model);

/// The rolling-moment limit per unit normal force of a pair [m]: 0 unless the model is ContactModel::Rolling
/// and the contact has friction (as in 2D).
double sphereContactRollingLimit(const SphereScene& scene, const SphereContact& c, ContactModel model);

/// Builds the scaled program: one block per contact with a free DOF, in the order of `contacts`: the conic
/// program in `conic`, or the force form in `lcp` when some frictional contact has nu < mu (or `force`);
/// assembly.forceForm says which, and the other is left empty.
void assembleSphereStep(const SphereScene& scene, const StepSettings& settings,
                        const std::vector<SphereContact>& contacts, SphereAssembly& assembly, ConicProblem& conic,
                        LcpProblem& lcp, bool force = false);

/// The key of a 3D pair in SphereScene::tangentialForces, and the sign that turns the contact's q into the
/// stored force (the q of the pair with its smaller id first, SphereScene::tangentialForces) and back.
PairKey spherePairKey(const SphereScene& scene, const SphereContact& c, double& sign);

/// Physical displacement (dx, dphi) of sphere i for the scaled solution y.
std::array<double, 6> sphereDisplacement(const SphereAssembly& assembly, int i, const Eigen::VectorXd& y);
/// Physical displacement of wall w for the scaled solution y.
Vec3 planeDisplacement(const SphereScene& scene, const SphereAssembly& assembly, int w, const Eigen::VectorXd& y);
/// Local displacements (as SphereJacobian orders them) of a contact for the scaled solution y.
std::array<double, 12> sphereContactDisplacements(const SphereContact& c, const SphereAssembly& assembly,
                                                  const Eigen::VectorXd& y);

/// zeroForceViolation (StepAssembler.hpp) of a sphere pair: nu |slip| minus its linearised gap after the step.
double sphereZeroForceViolation(const SphereScene& scene, const StepSettings& settings, const SphereContact& c,
                                const SphereAssembly& assembly, const Eigen::VectorXd& y);

/// The units of a 3D step's program, as stepUnits in 2D (a platen's force spread over n^(2/3) contacts).
StepUnits sphereStepUnits(const SphereScene& scene, const StepSettings& settings);

/// Free-flight displacement of every sphere and wall over the step (the reach of SphereContacts.hpp), minGap
/// in units of the program's length.
SphereReach sphereStepReach(const SphereScene& scene, const StepSettings& settings);

}  // namespace gcd
