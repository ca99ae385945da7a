// Settings of one granular-contact-dynamics step: time discretisation, contact model, contact detection and
// solver. Validated in one place (validateSettings in scene/Validation.hpp).
#pragma once

#include "contact/PotentialContacts.hpp"
#include "scene/Scene.hpp"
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
  /// Gravity [m/s^2]: adds mass * gravity to every disc's external force.
  Vec2 gravity{0.0, 0.0};
  ContactSettings contacts;
  SolverSettings solver;
};

}  // namespace gcd
