// One implicit granular-contact-dynamics step for spheres in 3D (Krabbenhoft et al. 2012, section 3.8):
// validate -> potential contacts (CGAL 3D triangulation) -> assemble the SOCP (or, for non-associated
// sliding nu < mu, its force form with second-order cones) -> primal-dual interior point with second-order
// cones -> new state. The 3D counterpart of ContactDynamics, with the same modes
// (frictionless, rolling, rotations locked, the static limit with force-controlled platens), the same
// a-posteriori contact check, step splitting and statuses.
//
// The object keeps workspaces and the symbolic factorisation between steps, never scene state: the same
// input gives bit-identical output.
#pragma once

#include "SphereStepResult.hpp"
#include "StepDriver.hpp"
#include "StepSettings.hpp"
#include "assembly/SphereAssembler.hpp"
#include "contact/SphereContacts.hpp"
#include "scene/SphereScene.hpp"
#include "solver/InteriorPointSolver.hpp"

#include <memory>
#include <string>
#include <vector>

namespace gcd {

class SphereDynamics {
 public:
  /// @throws InputError if a setting is outside its range.
  explicit SphereDynamics(const StepSettings& settings);

  /// Computes one step from `scene`, which is not modified.
  /// @throws InputError for bad input (naming the sphere or wall, the parameter and its range).
  /// A solve that does not converge is not an exception: see result.solve.status; result.spheres is then
  /// empty. A step that stalls or runs out of iterations is taken in halves first (StepSettings::maxSplits).
  SphereStepResult step(const SphereScene& scene);

  /// Writes a solved result's new state into `scene`, and the tangential forces of its loaded contacts into
  /// scene.tangentialForces (the spring's reference of the next step).
  /// @throws std::logic_error if the result is not solved or does not match the scene.
  static void apply(const SphereStepResult& result, SphereScene& scene);

  const StepSettings& settings() const { return settings_; }
  /// @throws InputError if a setting is outside its range.
  void setSettings(const StepSettings& settings);

  /// Writes the program of every solve of the following steps to `directory` (as ContactDynamics).
  void setExport(const std::string& directory, const std::string& stem);

 private:
  /// `last`: an AlmostSolved result will be accepted as it is (not split further), and so is released too
  /// (StepSettings::releaseJams).
  SphereStepResult stepOnce(const SphereScene& scene, bool last);
  int addMissedContacts(const SphereScene& scene, const SphereAssembly& as, SphereStepResult& result, int round);
  /// The scaled unknowns of the last solve (of the conic program or of the force form).
  const Eigen::VectorXd& unknowns(const SphereAssembly& as) const { return as.forceForm ? lcpSolution_.y : solution_.y; }

  StepSettings settings_;
  std::unique_ptr<InteriorPointSolver> solver_;
  SphereContactFinder finder_;
  SphereContactFinder checker_;  ///< overlaps of the moved scene (a posteriori check)
  std::vector<SphereContact> contacts_;
  std::vector<SphereContact> reserve_;  ///< potential contacts not in the program (programReach)
  std::vector<SphereContact> overlaps_;    ///< pairs that overlap at the end of the step, or on the way
  std::vector<SphereContact> candidates_;  ///< pairs that can meet during the step (the check)
  std::vector<long> keys_;
  SphereScene moved_;
  ConicProblem problem_;
  ConicSolution solution_;
  LcpProblem lcp_;          ///< non-associated sliding (SphereAssembler.hpp)
  LcpSolution lcpSolution_;
  ProblemExport export_;
  SplitMemory splitMemory_;  ///< StepSettings::halvesAfterSplit
};

/// scene.tangentialForces from a solved result: the q of every loaded contact, oriented with the smaller id
/// first (SphereScene::tangentialForces).
void rememberTangentialForces(const SphereStepResult& result, SphereScene& scene);

}  // namespace gcd
