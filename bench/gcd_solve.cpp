// gcd-solve: solves a stored problem (docs/problem-format.md) with gcd's interior-point solver and prints
// one JSON line: status, iterations, objective, residual, seconds, factorizations, factorization_seconds,
// stalled, solves, substitution_seconds, analyse_seconds, factor_nnz (of the last factorisation: L, or L + U).
//
//   gcd-solve FILE.json [--tolerance T] [--ordering auto|amd|metis|nesdis] [--cholesky auto|multifrontal|cholmod]
//             [--lu supernodal|klu|umfpack] [--threads N] [--repeat K] [--write-solution OUT.json] [--history]
//
// --ordering replaces the file's fill-reducing ordering (of CHOLMOD and of the supernodal LU);
// --cholesky chooses the conic programs' Cholesky (default auto: multifrontal in 2D, CHOLMOD with cones),
// --lu the force form's LU (default supernodal; klu and umfpack, SuiteSparse's, for comparison); --threads the
// threads of gcd's own factorisations (SolverSettings::threads; default 0: OpenMP's thread count, at most 2);
// --tolerance replaces the file's tolerance (and raises its acceptable tolerance to at least T);
// --repeat solves the problem K times, each with a new solver (a fresh analysis), and reports the last solve,
// made in a warm process (for profiling and for small problems, whose first solve pays for the process's start);
// --history adds the residual at the start of every iteration and the step length taken in each; exit status 0 when the problem was read
// and solved or not (the status says which), 2 for bad usage or a bad file.
#include "OrderingOption.hpp"
#include "InputError.hpp"
#include "solver/ProblemIO.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

namespace {

[[noreturn]] void usage() {
  std::fprintf(stderr,
               "usage: gcd-solve FILE.json [--tolerance T] [--ordering auto|amd|metis|nesdis] "
               "[--cholesky auto|multifrontal|cholmod] [--lu supernodal|klu|umfpack] [--threads N] [--repeat K] "
               "[--write-solution OUT.json] [--history]\n");
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  std::string file, solutionPath;
  double tolerance = -1.0;
  bool history = false;
  std::optional<gcd::Ordering> ordering;
  std::optional<gcd::ForceFormLu> lu;
  std::optional<gcd::ConicCholesky> cholesky;
  int threads = -1, repeat = 1;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--tolerance" && a + 1 < argc) {
      char* end = nullptr;
      tolerance = std::strtod(argv[++a], &end);
      if (*end != '\0') usage();
    } else if (arg == "--write-solution" && a + 1 < argc) {
      solutionPath = argv[++a];
    } else if (arg == "--ordering" && a + 1 < argc) {
      ordering = gcd::bench::parseChoice(gcd::bench::kOrderings, argv[++a]);
      if (!ordering) usage();
    } else if (arg == "--threads" && a + 1 < argc) {
      threads = std::atoi(argv[++a]);
      if (threads < 0) usage();
    } else if (arg == "--repeat" && a + 1 < argc) {
      repeat = std::atoi(argv[++a]);
      if (repeat < 1) usage();
    } else if (arg == "--cholesky" && a + 1 < argc) {
      cholesky = gcd::bench::parseChoice(gcd::bench::kConicCholeskys, argv[++a]);
      if (!cholesky) usage();
    } else if (arg == "--lu" && a + 1 < argc) {
      lu = gcd::bench::parseChoice(gcd::bench::kForceFormLus, argv[++a]);
      if (!lu) usage();
    } else if (arg == "--history") {
      history = true;
    } else if (!arg.empty() && arg[0] != '-' && file.empty()) {
      file = arg;
    } else {
      usage();
    }
  }
  if (file.empty()) usage();
  try {
    gcd::StoredProblem stored = gcd::readProblem(file);
    if (tolerance >= 0) {
      stored.settings.tolerance = tolerance;
      stored.settings.acceptableTolerance = std::max(stored.settings.acceptableTolerance, tolerance);
    }
    if (ordering) stored.settings.ordering = *ordering;
    if (lu) stored.settings.forceFormLu = *lu;
    if (cholesky) stored.settings.conicCholesky = *cholesky;
    if (threads >= 0) stored.settings.threads = threads;
    for (int k = 1; k < repeat; ++k) gcd::solveStored(stored);
    const auto t0 = std::chrono::steady_clock::now();
    const gcd::StoredSolve out = gcd::solveStored(stored);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const gcd::SolveInfo& info = out.info;
    std::printf("{\"status\": \"%s\", \"iterations\": %d, \"objective\": %.17g, \"residual\": %.17g, "
                "\"seconds\": %.6f, \"factorizations\": %d, \"factorization_seconds\": %.6f, \"stalled\": %s, "
                "\"solves\": %d, \"substitution_seconds\": %.6f, \"analyse_seconds\": %.6f, \"factor_nnz\": %ld",
                gcd::toString(info.status), info.iterations, out.objective, info.residual, seconds,
                info.factorizations, info.factorizationSeconds, info.stalled ? "true" : "false", info.solves,
                info.substitutionSeconds, info.analyseSeconds, info.factorNnz);
    if (history) {
      std::printf(", \"residual_history\": [");
      for (size_t k = 0; k < info.residualHistory.size(); ++k)
        std::printf("%s%.17g", k ? ", " : "", info.residualHistory[k]);
      std::printf("], \"step_lengths\": [");
      for (size_t k = 0; k < info.stepLengths.size(); ++k)
        std::printf("%s%.4g", k ? ", " : "", info.stepLengths[k]);
      std::printf("]");
    }
    std::printf("}\n");
    if (!solutionPath.empty()) {
      if (stored.forceForm)
        gcd::writeSolution(solutionPath, out.lcp.y, out.lcp.sigma, out.lcp.z, out.lcp.kappa);
      else
        gcd::writeSolution(solutionPath, out.conic.y, out.conic.z);
    }
  } catch (const gcd::InputError& e) {
    std::fprintf(stderr, "gcd-solve: %s\n", e.what());
    return 2;
  }
  return 0;
}
