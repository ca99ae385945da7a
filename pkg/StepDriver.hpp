// What the 2D and 3D steps (ContactDynamics, SphereDynamics) do alike around their geometry: the solve with
// the a-posteriori contact check, the export of every solve's program, and step splitting.
#pragma once

#include "StepSettings.hpp"
#include "solver/SolverStatus.hpp"
#include "util/Clock.hpp"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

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
/// result.assemblySeconds), solve() returns its SolveInfo, unknowns() the solved scaled y, addMissed(round)
/// appends the pairs the a-posteriori check finds overlapping, and the reserve's pairs whose constraint the
/// answer violates (only while round < contacts.verifyRounds) and returns their number. In
/// the static limit an unknown beyond mechanismBound makes the solve Unbounded (the regularised limit shows a
/// load nothing carries as an enormous displacement); while the check adds pairs (at most
/// contacts.verifyRounds times) the step is solved again: the status and residuals are the last solve's, the
/// cost (iterations, factorisations, seconds) that of all of them.
template <class Result, class Assemble, class Solve, class Unknowns, class AddMissed>
void solveWithContactCheck(const StepSettings& s, Result& result, Assemble assemble, Solve solve, Unknowns unknowns,
                           AddMissed addMissed) {
  for (int round = 0;; ++round) {
    const auto ta = Clock::now();
    assemble();
    result.assemblySeconds += secondsSince(ta);
    const SolveInfo info = solve();
    const SolveInfo earlier = result.solve;
    result.solve = info;  // a re-solve with the contacts the check added: its answer replaces the earlier one
    if (round > 0) result.solve.accumulateCost(earlier);  // and the earlier solves' cost is counted
    const auto& y = unknowns();
    if (s.mode == StepMode::Static && result.solved() && y.size() > 0 && y.template lpNorm<Eigen::Infinity>() > s.mechanismBound)
      result.solve.status = SolverStatus::Unbounded;
    if (!result.solved()) break;
    const auto tv = Clock::now();
    const int added = addMissed(round);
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
// (nothing to apply) with the cost of every attempt. An AlmostSolved substep above depth `looseLevels`
// (StepSettings::splitAlmostSolved) is tried in halves as well, on a copy: they replace it when none fails
// and each has a lower residual, otherwise it is applied as it was (so this never turns a usable substep into
// a failure).

inline bool splittable(SolverStatus status) {
  return status == SolverStatus::Stalled || status == SolverStatus::MaxIterations ||
         status == SolverStatus::NumericalError;
}

/// `first`: the whole step that failed or was AlmostSolved (then returned as it was, with the cost of the
/// attempt, unless the halves do better, as for a substep); stepOnce(scene, dt) -> Result solves one
/// (sub)step; apply(result, scene) writes a solved result into the scene. Result has solve, solved(),
/// substeps, splitFrom, stepSeconds.
/// `attempted` false: the whole step was not tried (SplitMemory), `first` is a placeholder; the step is taken
/// in halves from the start and its splitFrom is Unsolved.
template <class Scene, class Result, class StepOnce, class Apply>
Result splitStep(const Scene& scene, double dt, int maxSplits, int looseLevels, Result first, bool attempted,
                 StepOnce stepOnce, Apply apply, Clock::time_point t0) {
  Scene work = scene;
  SolveInfo cost;  // of every attempt, the whole step's included
  if (attempted) cost.accumulateCost(first.solve);
  std::vector<SolveInfo> applied;  // the substeps that make the answer, in order
  Result out;
  const auto accept = [&](Result&& r) {
    applied.push_back(r.solve);
    apply(r, work);
    out = std::move(r);
  };
  // Every substep applied from index `from` on has a lower residual than `residual`.
  const auto lower = [&](size_t from, double residual) {
    for (size_t k = from; k < applied.size(); ++k)
      if (!(applied[k].residual < residual)) return false;
    return true;
  };
  // Advances `work` by h, in halves (recursively, down to maxSplits levels) where a solve does not converge;
  // an AlmostSolved substep above looseLevels is tried in halves too and kept unless they do better.
  const auto advance = [&](auto&& self, double h, int depth) -> bool {
    const bool splitsLoose = depth < looseLevels && depth < maxSplits;  // an AlmostSolved r is tried in halves
    Result r = stepOnce(work, h, !splitsLoose);
    cost.accumulateCost(r.solve);
    const bool loose = r.solve.status == SolverStatus::AlmostSolved && splitsLoose;
    if (r.solved() && !loose) {
      accept(std::move(r));
      return true;
    }
    if (loose) {
      const Scene before = work;
      const size_t kept = applied.size();
      if (self(self, 0.5 * h, depth + 1) && self(self, 0.5 * h, depth + 1) && lower(kept, r.solve.residual))
        return true;
      work = before;
      applied.resize(kept);
      accept(std::move(r));
      return true;
    }
    if (depth >= maxSplits || !splittable(r.solve.status)) {
      out = std::move(r);
      return false;
    }
    return self(self, 0.5 * h, depth + 1) && self(self, 0.5 * h, depth + 1);
  };
  const bool ok = advance(advance, 0.5 * dt, 1) && advance(advance, 0.5 * dt, 1);
  if (attempted && first.solve.status == SolverStatus::AlmostSolved && !(ok && lower(0, first.solve.residual))) {
    first.solve.setCost(cost);  // the whole step stands
    first.stepSeconds = secondsSince(t0);
    return first;
  }
  out.stepSeconds = secondsSince(t0);
  if (!ok) {  // report the substep that failed (nothing to apply), with the cost of every attempt
    out.solve.setCost(cost);
    out.substeps = static_cast<int>(applied.size());
    return out;
  }
  SolveInfo total;  // status and residuals the worst of the applied substeps
  total.status = SolverStatus::Solved;
  for (const SolveInfo& a : applied) total.accumulate(a);
  total.setCost(cost);
  out.solve = total;
  out.substeps = static_cast<int>(applied.size());
  out.splitFrom = attempted ? first.solve.status : SolverStatus::Unsolved;
  return out;
}

/// StepSettings::halvesAfterSplit: how many more steps start in halves, the whole step not tried, after a
/// dynamic step that had to be taken in substeps (kept by ContactDynamics / SphereDynamics between steps).
struct SplitMemory {
  int halvesLeft = 0;
};

/// The whole step (ContactDynamics::step, SphereDynamics::step): stepOnce(scene) with settings.dt; if that
/// does not converge and splitting is allowed, splitStep with settings.dt set to each substep's length (and
/// restored afterwards). A whole step that is AlmostSolved is split likewise (StepSettings::splitAlmostSolved)
/// and kept, with the attempt's cost, unless every substep is solved and the worst residual is lower (dynamic
/// steps only: a static increment's dilation is nu times that increment's slip, so halves would change it).
/// With StepSettings::halvesAfterSplit, a dynamic step that ends in substeps makes the next halvesAfterSplit
/// steps start in halves (`memory`), the whole step not tried: a step that stalled is often followed by more
/// (a collapse's violent phase), and their failed whole-step attempts are most of their cost.
template <class Scene, class StepOnce, class Apply>
auto takeStep(const Scene& scene, StepSettings& settings, ProblemExport& exporter, SplitMemory& memory,
              StepOnce stepOnce, Apply apply) {
  const auto t0 = Clock::now();
  exporter.beginStep();
  const bool dynamic = settings.mode == StepMode::Dynamic;
  const int looseLevels = dynamic ? std::min(settings.splitAlmostSolved, settings.maxSplits) : 0;
  const double dt = settings.dt;
  struct RestoreDt {
    StepSettings& s;
    double dt;
    ~RestoreDt() { s.dt = dt; }
  } restore{settings, dt};
  const auto stepOnceWith = [&](const Scene& work, double h, bool last) {
    settings.dt = h;
    return stepOnce(work, last);
  };
  // Ends a step: a dynamic step split further than it started sets the memory.
  const auto remember = [&](auto&& r, int startSubsteps) {
    if (dynamic && settings.halvesAfterSplit > 0 && r.substeps > startSubsteps)
      memory.halvesLeft = settings.halvesAfterSplit;
    return std::move(r);
  };
  if (dynamic && memory.halvesLeft > 0 && settings.maxSplits > 0) {
    // As many levels of splitting below the halves as below a whole step: without the extra level the
    // 25-step Coulomb column ended a fifth of its steps almost solved (N = 2, 3), with it none (N = 3).
    --memory.halvesLeft;
    return remember(splitStep(scene, dt, settings.maxSplits + 1, looseLevels + 1, decltype(stepOnce(scene, false)){}, false,
                              stepOnceWith, apply, t0),
                    2);
  }
  auto first = stepOnce(scene, looseLevels == 0);  // last: an AlmostSolved whole step is accepted as it is
  const bool loose = first.solve.status == SolverStatus::AlmostSolved && looseLevels > 0;
  if (!loose && (first.solved() || settings.maxSplits == 0 || !splittable(first.solve.status))) return first;
  return remember(splitStep(scene, dt, settings.maxSplits, looseLevels, std::move(first), true, stepOnceWith, apply,
                            t0),
                  1);
}

}  // namespace gcd
