// What the 2D and 3D steps (ContactDynamics, SphereDynamics) do alike around their geometry: the solve with
// the a-posteriori contact check, the export of every solve's program, and step splitting.
#pragma once

#include "StepSettings.hpp"
#include "solver/SolverStatus.hpp"
#include "util/Clock.hpp"

#include <string>
#include <utility>

namespace gcd {

/// Where the programs of a step's solves are written (ContactDynamics::setExport): `stem.json` for the
/// first solve of a step, `stem-K.json` for its K-th re-solve.
class ProblemExport {
 public:
  /// Creates the directory if missing; an empty one turns export off.
  void set(const std::string& directory, const std::string& stem);
  void beginStep() { count_ = 0; }
  bool active() const { return !directory_.empty(); }
  /// The path of the next solve's file.
  std::string nextPath();

 private:
  std::string directory_;
  std::string stem_;
  int count_ = 0;
};

/// One (sub)step's solves (StepResult or SphereStepResult `result`): assemble() builds the program (timed into
/// result.assemblySeconds), solve() returns its SolveInfo, unknowns() the solved scaled y, addMissed(add)
/// appends the pairs the a-posteriori check finds overlapping (only when `add`) and returns their number. In
/// the static limit an unknown beyond mechanismBound makes the solve Unbounded (the regularised limit shows a
/// load nothing carries as an enormous displacement); while the check adds pairs (at most
/// contacts.verifyRounds times) the step is solved again, the statistics accumulated.
template <class Result, class Assemble, class Solve, class Unknowns, class AddMissed>
void solveWithContactCheck(const StepSettings& s, Result& result, Assemble assemble, Solve solve, Unknowns unknowns,
                           AddMissed addMissed) {
  for (int round = 0;; ++round) {
    const auto ta = Clock::now();
    assemble();
    result.assemblySeconds += secondsSince(ta);
    const SolveInfo info = solve();
    if (round == 0)
      result.solve = info;
    else
      result.solve.accumulate(info);  // a re-solve with the contacts the check added
    const auto& y = unknowns();
    if (s.mode == StepMode::Static && result.solved() && y.size() > 0 && y.template lpNorm<Eigen::Infinity>() > s.mechanismBound)
      result.solve.status = SolverStatus::Unbounded;
    if (!result.solved()) break;
    const auto tv = Clock::now();
    const int added = addMissed(round < s.contacts.verifyRounds);
    result.contactSeconds += secondsSince(tv);
    if (added == 0) break;
    result.addedContacts += added;
  }
}

// Step splitting (StepSettings::maxSplits): a step whose solve stalls, runs out of iterations or fails
// numerically is taken again as two half steps, each split again if needed, on a copy of the scene. The
// result is the last substep's (state, contacts, forces) with the solve statistics of the applied substeps
// accumulated (SolveInfo::accumulate: status and residuals the worst of them) plus the cost of the failed
// attempts they replaced (SolveInfo::accumulateCost), and `substeps` set; if a substep still fails, that substep's result
// (nothing to apply) with the attempts' iterations and factorisations summed.

inline bool splittable(SolverStatus status) {
  return status == SolverStatus::Stalled || status == SolverStatus::MaxIterations ||
         status == SolverStatus::NumericalError;
}

/// `first`: the failed whole step; stepOnce(scene, dt) -> Result solves one (sub)step; apply(result, scene)
/// writes a solved result into the scene. Result has solve, solved(), substeps, splitFrom, stepSeconds.
template <class Scene, class Result, class StepOnce, class Apply>
Result splitStep(const Scene& scene, double dt, int maxSplits, Result first, StepOnce stepOnce, Apply apply,
                 Clock::time_point t0) {
  Scene work = scene;
  SolveInfo total = first.solve;
  total.status = SolverStatus::Solved;
  total.residual = total.primalResidual = total.dualResidual = total.complementarity = 0.0;
  total.stalled = false;
  Result out;
  int substeps = 0;
  // Advances `work` by h, in halves (recursively, down to maxSplits levels) where a solve does not converge.
  const auto advance = [&](auto&& self, double h, int depth) -> bool {
    Result r = stepOnce(work, h);
    if (r.solved())
      total.accumulate(r.solve);
    else
      total.accumulateCost(r.solve);  // replaced by its halves (or the failure reported below)
    if (r.solved()) {
      apply(r, work);
      ++substeps;
      out = std::move(r);
      return true;
    }
    if (depth >= maxSplits || !splittable(r.solve.status)) {
      out = std::move(r);
      return false;
    }
    return self(self, 0.5 * h, depth + 1) && self(self, 0.5 * h, depth + 1);
  };
  const bool ok = advance(advance, 0.5 * dt, 1) && advance(advance, 0.5 * dt, 1);
  out.substeps = substeps;
  const double seconds = secondsSince(t0);
  if (!ok) {  // report the substep that failed (nothing to apply)
    out.solve.iterations = total.iterations;
    out.solve.factorizations = total.factorizations;
    out.stepSeconds = seconds;
    return out;
  }
  out.solve = total;
  out.splitFrom = first.solve.status;
  out.stepSeconds = seconds;
  return out;
}

/// The whole step (ContactDynamics::step, SphereDynamics::step): stepOnce(scene) with settings.dt; if that
/// does not converge and splitting is allowed, splitStep with settings.dt set to each substep's length (and
/// restored afterwards).
template <class Scene, class StepOnce, class Apply>
auto takeStep(const Scene& scene, StepSettings& settings, ProblemExport& exporter, StepOnce stepOnce, Apply apply) {
  const auto t0 = Clock::now();
  exporter.beginStep();
  auto first = stepOnce(scene);
  if (first.solved() || settings.maxSplits == 0 || !splittable(first.solve.status)) return first;
  const double dt = settings.dt;
  struct RestoreDt {
    StepSettings& s;
    double dt;
    ~RestoreDt() { s.dt = dt; }
  } restore{settings, dt};
  return splitStep(
      scene, dt, settings.maxSplits, std::move(first),
      [&](const Scene& work, double h) {
        settings.dt = h;
        return stepOnce(work);
      },
      apply, t0);
}

}  // namespace gcd
