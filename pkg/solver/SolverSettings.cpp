#include "solver/SolverSettings.hpp"

#include "InputError.hpp"

#include <omp.h>

#include <algorithm>
#include <sstream>

namespace gcd {
namespace {

void require(bool ok, const char* name, double value, const char* range) {
  if (ok) return;
  std::ostringstream os;
  os.precision(17);
  os << "solver settings: " << name << " = " << value << " is outside its allowed range " << range;
  throw InputError(os.str());
}

}  // namespace

void validate(const SolverSettings& s) {
  require(s.tolerance > 0 && s.tolerance < 1, "tolerance", s.tolerance, "(0, 1)");
  require(s.acceptableTolerance >= s.tolerance && s.acceptableTolerance < 1, "acceptableTolerance",
          s.acceptableTolerance, "[tolerance, 1)");
  require(s.maxIterations >= 1, "maxIterations", s.maxIterations, "[1, inf)");
  require(s.stallIterations >= 1, "stallIterations", s.stallIterations, "[1, inf)");
  require(s.stepFraction > 0 && s.stepFraction < 1, "stepFraction", s.stepFraction, "(0, 1)");
  require(s.regularization >= 0 && s.regularization <= 1e-2, "regularization", s.regularization, "[0, 1e-2]");
  require(s.dualRegularization >= 0 && s.dualRegularization <= 1e-4, "dualRegularization",
          s.dualRegularization, "[0, 1e-4]");
  require(s.centralityCorrectors >= 0 && s.centralityCorrectors <= 10, "centralityCorrectors",
          s.centralityCorrectors, "[0, 10]");
  require(s.divergenceBound > 1, "divergenceBound", s.divergenceBound, "(1, inf)");
  require(s.threads >= 0 && s.threads <= 64, "threads", s.threads, "[0, 64]");
}

int factorisationThreads(int threads) {
  return std::min(2, threads > 0 ? threads : std::max(1, omp_get_max_threads()));
}

bool operator==(const SolverSettings& a, const SolverSettings& b) {
  return a.tolerance == b.tolerance && a.acceptableTolerance == b.acceptableTolerance &&
         a.maxIterations == b.maxIterations && a.stallIterations == b.stallIterations &&
         a.stepFraction == b.stepFraction && a.regularization == b.regularization &&
         a.dualRegularization == b.dualRegularization && a.predictorCorrector == b.predictorCorrector &&
         a.centralityCorrectors == b.centralityCorrectors && a.divergenceBound == b.divergenceBound &&
         a.dense == b.dense && a.ordering == b.ordering &&
         a.reuseOrdering == b.reuseOrdering && a.conicCholesky == b.conicCholesky &&
         a.forceFormLu == b.forceFormLu && a.threads == b.threads;
}

}  // namespace gcd
