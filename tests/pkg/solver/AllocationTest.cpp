// The interior-point loop allocates nothing (InteriorPointSolver.hpp): the heap allocations of a solve do
// not depend on how many iterations it takes — with gcd's multifrontal Cholesky and supernodal LU (the
// defaults) none at all, with CHOLMOD none beyond those it makes inside its own solves (its numeric
// factorisation of the K CholmodSolver hands it already permuted allocates nothing).
// malloc, calloc and realloc are counted by interposition (glibc's __libc_* entry points), which is why
// this test is an executable of its own.
#include "TestScenes.hpp"

#include "solver/InteriorPointSolver.hpp"

#include <gtest/gtest.h>

#include <cstddef>
#include <utility>
#include <vector>

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
}

namespace {
bool gCounting = false;
long gAllocations = 0;
}  // namespace

extern "C" {
void* malloc(std::size_t size) {
  if (gCounting) ++gAllocations;
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  if (gCounting) ++gAllocations;
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) {
  if (gCounting) ++gAllocations;
  return __libc_realloc(p, size);
}
}

namespace gcd::test {
namespace {

struct Counted {
  long allocations = 0;
  SolveInfo info;
};

// Heap allocations of a solve of `pb` by a solver that has solved it once already (its pattern and
// factorisation workspaces exist), and the solve's statistics.
template <class Problem, class Solution>
Counted countedSolve(const Problem& pb, double tolerance, ConicCholesky cholesky = ConicCholesky::Multifrontal,
                     int threads = 1) {
  SolverSettings s;
  s.conicCholesky = cholesky;
  s.threads = threads;
  s.tolerance = tolerance;
  s.acceptableTolerance = std::max(s.acceptableTolerance, tolerance);
  InteriorPointSolver solver(s);
  Solution sol;
  solver.solve(pb, sol);
  Counted c;
  gAllocations = 0;
  gCounting = true;
  c.info = solver.solve(pb, sol);
  gCounting = false;
  c.allocations = gAllocations;
  return c;
}

// CHOLMOD's own allocations per numeric factorisation and per solve, on a small SPD matrix.
std::pair<long, long> cholmodAllocations() {
  SparsePattern p;
  p.n = 3;
  p.upper = true;
  p.colPtr = {0, 1, 3, 5};
  p.rowIdx = {0, 0, 1, 1, 2};
  const std::vector<double> v = {4, 1, 4, 1, 4};
  auto solver = makeCholmodSolver();
  solver->analyse(p);
  solver->factor(v.data());
  double b[3] = {1, 2, 3}, x[3];
  solver->solve(b, x);
  gAllocations = 0;
  gCounting = true;
  solver->factor(v.data());
  gCounting = false;
  const long factor = gAllocations;
  gAllocations = 0;
  gCounting = true;
  solver->solve(b, x);
  gCounting = false;
  return {factor, gAllocations};
}

struct Programs {
  ConicProblem conic;
  LcpProblem lcp;
};

Programs step(double nu, int discs = 300) {
  Programs p;
  assembleProgram(randomPacking(discs, 4, 1.0), packingStep(nu), p.conic, p.lcp);
  return p;
}

TEST(Allocation, ConicLoopAllocatesNothing) {
  const Programs p = step(-1.0);
  const Counted loose = countedSolve<ConicProblem, ConicSolution>(p.conic, 1e-3);
  const Counted tight = countedSolve<ConicProblem, ConicSolution>(p.conic, 1e-10);
  ASSERT_GE(tight.info.iterations, loose.info.iterations + 4);  // solves of different lengths
  EXPECT_EQ(tight.allocations, loose.allocations)
      << loose.info.iterations << " and " << tight.info.iterations << " iterations";
}

// With two threads the factorisations, substitutions (from 1e6 flops, which 1,000 discs exceed) and the large
// products run half on the process's second thread, which waits for its tasks between them: handing it one
// allocates nothing (a std::thread started per task did).
TEST(Allocation, ConicLoopOnTwoThreadsAllocatesNothing) {
  const Programs p = step(-1.0, 1000);
  const Counted loose = countedSolve<ConicProblem, ConicSolution>(p.conic, 1e-3, ConicCholesky::Multifrontal, 2);
  const Counted tight = countedSolve<ConicProblem, ConicSolution>(p.conic, 1e-10, ConicCholesky::Multifrontal, 2);
  ASSERT_GE(tight.info.iterations, loose.info.iterations + 4);
  EXPECT_EQ(tight.allocations, loose.allocations)
      << loose.info.iterations << " and " << tight.info.iterations << " iterations";
}

TEST(Allocation, ConicLoopWithCholmodAllocatesOnlyInCholmodsSolves) {
  const Programs p = step(-1.0);
  // The difference is CHOLMOD's own allocations in the extra solves; its factorisations allocate nothing
  // (before CholmodSolver permuted K itself, cholmod_factorize made two transposed copies of it each time).
  const auto [perFactor, perSolve] = cholmodAllocations();
  EXPECT_EQ(perFactor, 0) << "CHOLMOD's simplicial factorisation of the pre-permuted K allocates";
  const Counted loose = countedSolve<ConicProblem, ConicSolution>(p.conic, 1e-3, ConicCholesky::Cholmod);
  const Counted tight = countedSolve<ConicProblem, ConicSolution>(p.conic, 1e-10, ConicCholesky::Cholmod);
  ASSERT_GE(tight.info.iterations, loose.info.iterations + 4);
  const long library = perFactor * (tight.info.factorizations - loose.info.factorizations) +
                       perSolve * (tight.info.solves - loose.info.solves);
  EXPECT_EQ(tight.allocations - loose.allocations, library)
      << "CHOLMOD: " << perFactor << " per factorisation, " << perSolve << " per solve";
}

TEST(Allocation, ForceFormLoopAllocatesNothing) {
  const Programs p = step(0.01);
  const Counted loose = countedSolve<LcpProblem, LcpSolution>(p.lcp, 1e-3);
  const Counted tight = countedSolve<LcpProblem, LcpSolution>(p.lcp, 1e-8);
  ASSERT_GE(tight.info.iterations, loose.info.iterations + 3);
  EXPECT_EQ(tight.allocations, loose.allocations)
      << loose.info.iterations << " and " << tight.info.iterations << " iterations";
}

}  // namespace
}  // namespace gcd::test
