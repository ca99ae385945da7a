// One implicit granular-contact-dynamics step for discs (Krabbenhoft et al. 2012, sections 2-3):
// validate -> potential contacts -> assemble the QP (33) -> primal-dual interior point -> new state.
//
// The object keeps workspaces and the symbolic factorisation between steps (reused while the contact
// pattern is unchanged), never scene state: the same input gives bit-identical output.
#pragma once

#include "StepResult.hpp"
#include "StepDriver.hpp"
#include "StepSettings.hpp"
#include "contact/PotentialContacts.hpp"
#include "scene/Scene.hpp"
#include "solver/InteriorPointSolver.hpp"

#include <memory>
#include <string>
#include <vector>

namespace gcd {

struct StepAssembly;

/// Scene::tangentialForces from a solved step's loaded contacts (the elastic reference of the next step,
/// StepSettings::tangentialCompliance). ContactDynamics::apply calls it.
void rememberTangentialForces(const StepResult& result, Scene& scene);

class ContactDynamics {
 public:
  /// @throws InputError if a setting is outside its range.
  explicit ContactDynamics(const StepSettings& settings);

  /// Computes one step from `scene`, which is not modified.
  /// @throws InputError for bad input (naming the disc or wall, the parameter and its range).
  /// A solve that does not converge is not an exception: see result.solve.status; result.discs is then
  /// empty and nothing should be applied. Before giving up, a step whose solve stalls or runs out of
  /// iterations is taken in two halves, each split again if needed (StepSettings::maxSplits); the result
  /// is then that of the last substep (state, contacts, forces) with the solve statistics summed
  /// (iterations, factorisations, times; residual and status the worst accepted) and result.substeps set.
  StepResult step(const Scene& scene);

  /// Writes a solved result's new state into `scene` (positions, angles, velocities, wall points and velocities).
  /// @throws std::logic_error if the result is not solved or does not match the scene.
  static void apply(const StepResult& result, Scene& scene);

  const StepSettings& settings() const { return settings_; }
  /// @throws InputError if a setting is outside its range.
  void setSettings(const StepSettings& settings);

  /// Writes the program of every solve of the following steps to `directory` (docs/problem-format.md):
  /// `stem.json` for a step's first solve, `stem-K.json` for its K-th re-solve (substeps, contacts added by
  /// the a posteriori check). The directory is created if missing; an empty one turns export off (the
  /// default).
  void setExport(const std::string& directory, const std::string& stem);

 private:
  /// `last`: an AlmostSolved result will be accepted as it is (not split further), and so is released too
  /// (StepSettings::releaseJams).
  StepResult stepOnce(const Scene& scene, bool last);
  int addMissedContacts(const Scene& scene, const StepAssembly& as, StepResult& result, int round);
  /// Unknowns of the last solve (scaled).
  const Eigen::VectorXd& solvedUnknowns(const StepAssembly& as) const;

  StepSettings settings_;
  std::unique_ptr<InteriorPointSolver> solver_;
  PotentialContactFinder finder_;
  PotentialContactFinder checker_;          ///< overlaps of the moved scene (a posteriori check)
  std::vector<PotentialContact> contacts_;
  std::vector<PotentialContact> reserve_;      ///< potential contacts not in the program (programReach)
  std::vector<PotentialContact> overlaps_;    ///< pairs that overlap at the end of the step, or on the way
  std::vector<PotentialContact> candidates_;  ///< pairs that can meet during the step (the check)
  std::vector<long> keys_;
  Scene moved_;
  ConicProblem conic_;      ///< the step's program in the displacement form, or
  LcpProblem lcp_;          ///< in the force form (StepAssembly::forceForm)
  ConicSolution conicSolution_;
  LcpSolution lcpSolution_;
  ProblemExport export_;
  SplitMemory splitMemory_;  ///< StepSettings::halvesAfterSplit
};

}  // namespace gcd
