// The engine's attributes (the YADE-style camelCase keywords of gcd.ContactDynamicsEngine) and the core
// settings they set, in one table: read from the engine's settings dict, and exported as the defaults
// (gcd.SETTINGS is built from defaultEngineSettings(), which reads a default-constructed StepSettings). The
// defaults themselves live only in the core's structs (StepSettings, SolverSettings, ContactSettings).
#pragma once

#include "StepSettings.hpp"

#include <boost/python.hpp>

#include <string>

namespace gcd {

struct EngineSettings {
  StepSettings step;
  std::string exportProblem;  ///< directory for every solve's program (empty: off), docs/problem-format.md
  /// Rolling resistance eta of every grain and wall, [0, 100]; negative (default): from each body's
  /// material (CohFrictMat.etaRoll with momentRotationLaw, docs/formulation.md "Rolling resistance").
  double rollingResistance = -1.0;
};

/// The settings of an engine dict; absent keys keep the core's defaults (an absent acceptableTolerance is
/// raised to the tolerance when that is larger). Unknown keys are left to the Python side (e.g.
/// mirrorInteractions).
/// @throws InputError for a value outside its allowed values, naming the attribute.
EngineSettings readEngineSettings(const boost::python::dict& settings);

/// {attribute: default} for every attribute of the table.
boost::python::dict defaultEngineSettings();

}  // namespace gcd
