#include "solver/LinearSolver.hpp"

#include <chrono>

namespace gcd {

void LinearSolver::solve(const double* b, double* x) {
  const auto t0 = std::chrono::steady_clock::now();
  substitute(b, x);
  substitutionSeconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace gcd
