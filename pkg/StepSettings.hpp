// Settings of one granular-contact-dynamics step: time discretisation, contact model, contact detection and
// solver. Validated in one place (validateSettings in scene/Validation.hpp).
#pragma once

#include "contact/PotentialContacts.hpp"
#include "scene/Scene.hpp"
#include "scene/SphereScene.hpp"
#include "solver/SolverSettings.hpp"

namespace gcd {

enum class StepMode {
  Dynamic,  ///< theta-method step of eqs. (3-5, 26-27): the QP (33)
  Static,   ///< the static limit dt -> infinity (eq. 35): no inertia, dt is a pseudo-time increment
};

enum class ContactModel {
  Frictionless,     ///< eq. (13): one row per contact, friction angles ignored
  Rolling,          ///< eq. (33): Coulomb friction with rotations free (two linear rows per contact in 2D)
  RotationsLocked,  ///< section 3.1: Coulomb friction, rolling precluded (rotations do not change)
};

struct StepSettings {
  /// Time step [s] (the pseudo-time increment in the static limit: prescribed motion is vel * dt). > 0.
  double dt = 0.0;
  /// theta of the theta-method, [1/2, 1]; restitution e = (1 - theta) / theta (eq. 18).
  double theta = 1.0;
  StepMode mode = StepMode::Dynamic;
  ContactModel model = ContactModel::Rolling;
  /// Gravity [m/s^2]: adds mass * gravity to every body's external force. A 2D step needs it in the xy
  /// plane (gravity[2] = 0).
  Vec3 gravity{0.0, 0.0, 0.0};
  /// Dilation coefficient nu of non-associated sliding (paper 4, eq. 39): forces bounded by mu, flow
  /// dilating by min(nu, mu). Negative (default): associated, nu = mu, the QP. [0, mu): the LCP in the force
  /// form (QpProblem.hpp), solved by the same interior-point loop with an unsymmetric (KLU)
  /// factorisation; nu = 0 is the classical frictional contact problem (Coulomb friction, no dilation).
  double dilation = -1.0;
  /// Non-associated sliding only (2D, the force form): an elastic tangential spring in every frictional
  /// contact, of compliance R_t = tangentialCompliance * W_tt, W_tt the contact's own tangential Delassus
  /// term B_T H^-1 B_T' (its slip per unit tangential force over the step, neighbours held), so R_t
  /// scales with dt^2 and the rigid rule returns as dt -> 0. Below the cone the contact slips elastically
  /// by R_t (q - q_prev), q_prev its force at the end of the previous step (Scene::tangentialForces): a
  /// tangential spring as in soft DEM's Cundall-Strack law, recoverable, no creep at rest. Normals stay
  /// rigid. The rigid Coulomb problem of a dense packing can have many solutions or none (every solver we
  /// tried wanders, docs/formulation.md "Coulomb friction"); this makes it well posed. 0: rigid (exact
  /// Coulomb, which a dense dynamic packing rarely lets the solver reach). 0.1, the default, was the most
  /// robust of 0.03 / 0.1 / 0.3 on the 1,500-disc column and its run-out tends to the rigid limit of YADE's
  /// viscoelastic soft DEM as dt shrinks. Dynamic steps only (the static limit has no inertia to scale it
  /// by: there it is ignored). Range [0, 10].
  double tangentialCompliance = 0.1;
  /// Dynamic steps: the program's unit of length is the mean radius, or, when the grains' loads move them by
  /// less than a radius over the step, `loadLengthFactor` times that motion theta a dt^2 (a = the mean load
  /// per unit mass, gravity and applied forces). The solver's tolerance is relative to this unit: a gap
  /// error delta moves a force by m delta / (theta dt^2), so in radii the forces of a short step would be
  /// resolved only to tolerance * r / (theta a dt^2) of the weights (docs/formulation.md, "Scaling"). With
  /// the unit they are resolved to about tolerance * loadLengthFactor of the weights at any dt. 100: steps
  /// whose loads move the grains by more than a hundredth of a radius keep the mean radius (the program
  /// unchanged); 0: always the mean radius. Range [0, 1e6].
  double loadLengthFactor = 100.0;
  ContactSettings contacts;
  SolverSettings solver;
  /// Static limit only: a small inertia epsilon on every disc unknown (scaled units: the force scale per
  /// mean radius), i.e. the static limit approached by a very long step; force-controlled platens keep
  /// their exact force balance. Rattlers, unloaded rotations and
  /// discs free to roll away then stay put instead of making the program singular or unbounded; the
  /// force it adds is epsilon times the displacement in mean radii (1e-3 x 0.03 for a typical biaxial
  /// increment: 3e-5 of the force scale). Smaller values make the Newton systems ill-conditioned
  /// (measured: stalls below 1e-4). Range [0, 1e-2].
  double staticRegularization = 1e-3;
  /// Static limit only: a solved step in which some unknown moves more than this many mean radii is a
  /// mechanism (a load the assembly cannot carry, held only by the regularisation), reported as
  /// InfeasibleOrUnbounded. Range (0, inf).
  double mechanismBound = 10.0;
  /// A step whose solve stalls or runs out of iterations (status Stalled, MaxIterations, NumericalError) is
  /// retried as two half steps (half the time step, or half the increment in the static limit), each split
  /// again up to this many levels (3: at most 8 substeps). Smaller steps are better conditioned (M-bar
  /// grows as 1/dt^2). 3 since 2026-12-18: a Coulomb column (lube_runout.py, a = 2, nu = 0) reached a step
  /// that stalled above acceptableTolerance in quarters and was solved in eighths. 0: no retry. Range [0, 10].
  int maxSplits = 3;
  /// A step solved only to the acceptable tolerance (AlmostSolved: the solve stalled between tolerance and
  /// acceptableTolerance) is taken again in halves, down to this many levels (at most maxSplits), substeps
  /// still AlmostSolved split again like failures; the halves replace the step when none of them fails and
  /// each has a lower residual, otherwise the step stands as it was (its status AlmostSolved, the attempt's
  /// cost added). An accepted unconverged step is a physics error, not a footnote: this trades
  /// solves for steps solved to the tolerance. Dynamic steps only: in the static limit the gap a sliding
  /// contact opens is nu times the increment's slip, so halving an increment would change the answer, not
  /// refine it. 0: accept AlmostSolved steps as they are. Range [0, 10].
  int splitAlmostSolved = 3;
  /// Dynamic steps: after a step that had to be taken in substeps, this many following steps start in
  /// halves, the whole step not tried (StepDriver.hpp, SplitMemory); a half that fails is split further, with
  /// as many levels below it (maxSplits, splitAlmostSolved) as a whole step has, and a step split further
  /// than it started renews the count. The steps are then the same rule at half the time step. 0 (the
  /// default): every step first tried whole. Range [0, 1000].
  int halvesAfterSplit = 0;
  /// Non-associated dynamic steps with the tangential spring: a solve that fails (stalled or out of
  /// iterations above acceptableTolerance), or ends AlmostSolved where the step driver would accept it as it
  /// is (at the last splitAlmostSolved level, or with splitAlmostSolved = 0), is solved again with the
  /// springs of its jammed contacts (a
  /// complementarity pair collapsed below 10^-3 of the mean, at most 1 % of the contacts) three times softer,
  /// up to this many rounds, each kept only if it solves the step or lowers its residual
  /// (solver/JamRelease.hpp; the contacts softened are counted in the step log, softenedContacts). Before
  /// any step splitting. The 26,000-disc settled packing with nu = 0 is solved by it (stalled at 8.4e-4
  /// without). 0: off. Range [0, 10].
  int releaseJams = 2;
};

}  // namespace gcd
