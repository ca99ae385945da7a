// The sparse factorisations behind the interior-point loop against a dense reference: CHOLMOD on a
// symmetric positive definite matrix (upper triangle), KLU, UMFPACK and the supernodal LU on unsymmetric ones
// with a symmetric pattern (the LCP's K), including refactorisations with new values on the same pattern.
#include "solver/CholmodSettings.hpp"
#include "solver/LinearSolver.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <numeric>

#include <dirent.h>

#include <random>

namespace gcd::test {
namespace {

// A banded-plus-random pattern on n unknowns (symmetric), values from `rng`; `symmetric` mirrors them.
struct Sparse {
  SparsePattern pattern;
  std::vector<double> values;
  Eigen::MatrixXd dense;
};

// The sparse form of `a`: every entry of its symmetric pattern (a(i, j) or a(j, i) nonzero, and the
// diagonal), the upper triangle only when `upper`.
Sparse fromDense(const Eigen::MatrixXd& a, bool upper) {
  const int n = static_cast<int>(a.rows());
  Sparse s;
  s.dense = a;
  s.pattern.n = n;
  s.pattern.upper = upper;
  s.pattern.colPtr.assign(1, 0);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i)
      if ((a(i, j) != 0.0 || a(j, i) != 0.0 || i == j) && (!upper || i <= j)) {
        s.pattern.rowIdx.push_back(i);
        s.values.push_back(a(i, j));
      }
    s.pattern.colPtr.push_back(static_cast<int>(s.pattern.rowIdx.size()));
  }
  return s;
}

Sparse makeMatrix(int n, bool symmetric, unsigned seed, double shift) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j : {i - 1, i + 1, (i * 7 + 3) % n})
      if (j >= 0 && j < n && j != i) {
        a(i, j) = u(rng);
        a(j, i) = symmetric ? a(i, j) : u(rng);
      }
  for (int i = 0; i < n; ++i) a(i, i) = shift + a.row(i).cwiseAbs().sum();  // diagonally dominant
  return fromDense(a, symmetric);
}

void expectSolves(LinearSolver& solver, const Sparse& m, unsigned seed) {
  ASSERT_TRUE(solver.factor(m.values.data()));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd b(m.pattern.n), x(m.pattern.n);
  for (int i = 0; i < b.size(); ++i) b[i] = u(rng);
  solver.solve(b.data(), x.data());
  EXPECT_LT((m.dense * x - b).lpNorm<Eigen::Infinity>(), 1e-12 * b.lpNorm<Eigen::Infinity>());
  EXPECT_GT(solver.factorNnz(), 0);
}

// The upper triangle of a 3D grid Laplacian on side^3 unknowns (7-point stencil, large supernodes):
// off-diagonal -1 (the j-neighbour's -1 - skew * i) and diagonal `diagonal` (+ 0.002 skew j), column by column.
struct Grid {
  SparsePattern pattern;
  std::vector<double> values;
};

Grid gridLaplacian(int side, double diagonal, double skew) {
  auto id = [side](int i, int j, int k) { return (k * side + j) * side + i; };
  Grid g;
  g.pattern.n = side * side * side;
  g.pattern.colPtr.assign(1, 0);
  for (int k = 0; k < side; ++k)
    for (int j = 0; j < side; ++j)
      for (int i = 0; i < side; ++i) {  // column id(i, j, k): its lower neighbours, then the diagonal
        if (k > 0) g.pattern.rowIdx.push_back(id(i, j, k - 1)), g.values.push_back(-1.0);
        if (j > 0) g.pattern.rowIdx.push_back(id(i, j - 1, k)), g.values.push_back(-1.0 - skew * i);
        if (i > 0) g.pattern.rowIdx.push_back(id(i - 1, j, k)), g.values.push_back(-1.0);
        g.pattern.rowIdx.push_back(id(i, j, k));
        g.values.push_back(diagonal + 2 * skew * j);
        g.pattern.colPtr.push_back(static_cast<int>(g.pattern.rowIdx.size()));
      }
  return g;
}

TEST(LinearSolver, CholmodSolvesSymmetricPositiveDefinite) {
  const Sparse m = makeMatrix(200, true, 1, 0.5);
  using Make = std::unique_ptr<LinearSolver> (*)();
  for (Make make : {Make([] { return makeCholmodSolver(); }), Make([] { return makeMultifrontalCholeskySolver(); })}) {
    auto solver = make();
    solver->analyse(m.pattern);
    expectSolves(*solver, m, 2);
  }
}

// The multifrontal Cholesky on a 3D grid Laplacian (large fronts: several panels per supernode, update
// matrices passed up a deep tree), in each ordering, against CHOLMOD's solution; and a matrix that is not
// positive definite fails.
TEST(LinearSolver, MultifrontalCholeskyMatchesCholmod) {
  const int side = 20, n = side * side * side;
  const Grid grid = gridLaplacian(side, 6.01, 0.001);
  const SparsePattern& pattern = grid.pattern;
  const std::vector<double>& values = grid.values;
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  Eigen::VectorXd reference(n);
  auto cholmod = makeCholmodSolver();
  cholmod->analyse(pattern);
  ASSERT_TRUE(cholmod->factor(values.data()));
  cholmod->solve(b.data(), reference.data());
  for (Ordering ordering : {Ordering::Auto, Ordering::Amd, Ordering::Metis, Ordering::NestedDissection})
    for (int threads : {1, 2}) {  // 2: the two halves of the tree side by side (this one has the work for it)
      auto solver = makeMultifrontalCholeskySolver(ordering, threads);
      solver->analyse(pattern);
      ASSERT_TRUE(solver->factor(values.data()));
      Eigen::VectorXd x(n);
      solver->solve(b.data(), x.data());
      EXPECT_LT((x - reference).lpNorm<Eigen::Infinity>(), 1e-11 * reference.lpNorm<Eigen::Infinity>());
      EXPECT_GT(solver->factorNnz(), static_cast<long>(pattern.rowIdx.size()));
    }
  std::vector<double> indefinite = values;
  indefinite[pattern.colPtr[n / 2 + 1] - 1] = -1.0;  // a negative diagonal entry
  auto solver = makeMultifrontalCholeskySolver();
  solver->analyse(pattern);
  EXPECT_FALSE(solver->factor(indefinite.data()));
}

// A non-finite K fails the multifrontal Cholesky, and so does one whose factor overflows: a tiny first pivot
// under a huge coupling makes L's entry 1e300 and the second pivot 1 - 1e600 = -inf (the pivot test catches
// every non-finite factor entry there, since each enters a later pivot).
TEST(LinearSolver, MultifrontalCholeskyFailsOnNonFiniteEntriesAndOverflow) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(4, 4);
  a << 4, 1, 0, 0,
       1, 4, 1, 0,
       0, 1, 4, 1,
       0, 0, 1, 4;
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    Eigen::MatrixXd b = a;
    b(1, 2) = b(2, 1) = bad;
    const Sparse s = fromDense(b, true);
    auto solver = makeMultifrontalCholeskySolver();
    solver->analyse(s.pattern);
    EXPECT_FALSE(solver->factor(s.values.data())) << bad;
  }
  Eigen::MatrixXd c = Eigen::MatrixXd::Identity(2, 2);
  c(0, 0) = 1e-200;
  c(0, 1) = c(1, 0) = 1e200;
  const Sparse s = fromDense(c, true);
  auto solver = makeMultifrontalCholeskySolver();
  solver->analyse(s.pattern);
  EXPECT_FALSE(solver->factor(s.values.data()));
  const Sparse fine = fromDense(a, true);
  solver->analyse(fine.pattern);
  EXPECT_TRUE(solver->factor(fine.values.data()));
}

// Threads of this process (Linux: the entries of /proc/self/task).
int threadCount() {
  DIR* dir = opendir("/proc/self/task");
  if (dir == nullptr) return -1;
  int n = 0;
  while (const dirent* e = readdir(dir))
    if (e->d_name[0] != '.') ++n;
  closedir(dir);
  return n;
}

// CHOLMOD's supernodal factorisation shares out the scatter of large supernodes to a fixed team of 4 OpenMP
// threads whatever OMP_NUM_THREADS says; on 2 cores that cost more than it saved (CholmodSolver.cpp). The
// factorisation of a 3D grid Laplacian (large supernodes) must leave the process with the threads it had, and
// solve accurately.
TEST(LinearSolver, CholmodSupernodalFactorisationStartsNoThreads) {
  const int side = 28, n = side * side * side;
  const Grid grid = gridLaplacian(side, 6.5, 0.0);
  const SparsePattern& pattern = grid.pattern;
  const std::vector<double>& values = grid.values;
  const int before = threadCount();
  ASSERT_GT(before, 0);
  auto solver = makeCholmodSolver(Ordering::Metis);
  solver->analyse(pattern);
  ASSERT_TRUE(solver->factor(values.data()));
  EXPECT_EQ(threadCount(), before);
  Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 1.0), x(n), r = -b;
  solver->solve(b.data(), x.data());
  for (int j = 0; j < n; ++j)  // r = K x - b from the upper triangle
    for (int e = pattern.colPtr[j]; e < pattern.colPtr[j + 1]; ++e) {
      const int i = pattern.rowIdx[e];
      r[i] += values[e] * x[j];
      if (i != j) r[j] += values[e] * x[i];
    }
  EXPECT_LT(r.lpNorm<Eigen::Infinity>(), 1e-12);
}

TEST(LinearSolver, KluAndUmfpackSolveUnsymmetricAndRefactor) {
  const Sparse m = makeMatrix(200, false, 3, 0.5);
  using Make = std::unique_ptr<LinearSolver> (*)();
  const Make makers[] = {&makeKluSolver, [] { return makeUmfpackSolver(false); },
                         [] { return makeUmfpackSolver(true); }, [] { return makeSupernodalLuSolver(); }};
  for (Make make : makers) {
    auto solver = make();
    solver->analyse(m.pattern);
    expectSolves(*solver, m, 4);
    // New values on the same pattern (KLU reuses its pivot order while well conditioned).
    const Sparse next = makeMatrix(200, false, 5, 1e-3);
    ASSERT_EQ(next.pattern.rowIdx, m.pattern.rowIdx);
    expectSolves(*solver, next, 6);
  }
}

// The supernodal LU on the graph of a 2D packing's reduced matrix (3 unknowns per node of a 30 x 30 grid,
// every node coupled to its 8 neighbours: supernodes of many columns, fronts with update matrices passed
// up the tree), unsymmetric values with a dominant diagonal, against the dense matrix, in each ordering;
// then new values on the same pattern.
TEST(LinearSolver, SupernodalLuSolvesUnsymmetricWithSymmetricPattern) {
  const int side = 30, dofs = 3, n = side * side * dofs;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto build = [&](double shift) {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
    for (int y = 0; y < side; ++y)
      for (int x = 0; x < side; ++x)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            if (x + dx < 0 || x + dx >= side || y + dy < 0 || y + dy >= side) continue;
            for (int i = 0; i < dofs; ++i)
              for (int j = 0; j < dofs; ++j)
                a(((y * side + x) * dofs) + i, (((y + dy) * side + x + dx) * dofs) + j) = u(rng);
          }
    for (int i = 0; i < n; ++i) a(i, i) = shift + a.row(i).cwiseAbs().sum();
    return fromDense(a, false);
  };
  const Sparse m = build(0.5), next = build(1e-3);
  ASSERT_EQ(next.pattern.rowIdx, m.pattern.rowIdx);
  for (Ordering ordering : {Ordering::Auto, Ordering::Amd, Ordering::Metis, Ordering::NestedDissection}) {
    auto solver = makeSupernodalLuSolver(ordering);
    solver->analyse(m.pattern);
    expectSolves(*solver, m, 12);
    // L + U of a supernodal factor: more than the matrix, less than the dense matrix.
    EXPECT_GT(solver->factorNnz(), m.pattern.nnz());
    EXPECT_LT(solver->factorNnz(), static_cast<long>(n) * n / 4);
    expectSolves(*solver, next, 13);
  }
}

// The supernodal LU with two threads on an unsymmetric matrix with the 3D grid's pattern (work enough for the
// two halves of the tree to go side by side): its residual, and the one-thread solution.
TEST(LinearSolver, SupernodalLuWithTwoThreadsMatchesOne) {
  const Grid grid = gridLaplacian(20, 9.0, 0.001);  // diagonally dominant after the perturbation below
  const SparsePattern& upper = grid.pattern;
  const int n = upper.n;
  // The whole pattern, the lower triangle's values perturbed (unsymmetric).
  std::vector<std::vector<std::pair<int, double>>> columns(n);
  for (int j = 0; j < n; ++j)
    for (int e = upper.colPtr[j]; e < upper.colPtr[j + 1]; ++e) {
      const int i = upper.rowIdx[e];
      columns[j].push_back({i, grid.values[e]});
      if (i != j) columns[i].push_back({j, grid.values[e] * (1.0 + 0.3 * ((i + 2 * j) % 5) / 5.0)});
    }
  SparsePattern whole;
  whole.n = n;
  whole.upper = false;
  whole.colPtr.assign(1, 0);
  std::vector<double> values;
  for (auto& column : columns) {
    std::sort(column.begin(), column.end());
    for (const auto& [i, v] : column) {
      whole.rowIdx.push_back(i);
      values.push_back(v);
    }
    whole.colPtr.push_back(static_cast<int>(whole.rowIdx.size()));
  }
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  Eigen::VectorXd x1(n), x2(n), r = -b;
  auto one = makeSupernodalLuSolver(Ordering::Metis, 1), two = makeSupernodalLuSolver(Ordering::Metis, 2);
  one->analyse(whole);
  two->analyse(whole);
  ASSERT_TRUE(one->factor(values.data()));
  ASSERT_TRUE(two->factor(values.data()));
  one->solve(b.data(), x1.data());
  two->solve(b.data(), x2.data());
  for (int j = 0; j < n; ++j)
    for (int e = whole.colPtr[j]; e < whole.colPtr[j + 1]; ++e) r[whole.rowIdx[e]] += values[e] * x2[j];
  EXPECT_LT(r.lpNorm<Eigen::Infinity>(), 1e-12 * b.lpNorm<Eigen::Infinity>());
  EXPECT_LT((x2 - x1).lpNorm<Eigen::Infinity>(), 1e-12 * x1.lpNorm<Eigen::Infinity>());
}

// The graph of a 2D packing's reduced matrix: 3 unknowns per node of a side x side grid, coupled together
// (a body's diagonal block), to those of the node's 8 neighbours and to those of the nodes of `extra` (pairs
// of nodes: contacts that entered the program), the nodes numbered through `label` (node k of the grid is
// node label[k] of the matrix); values from seed 21, diagonally dominant (symmetric: positive definite).
Sparse packingMatrix(int side, const std::vector<std::pair<int, int>>& extra, const std::vector<int>& label,
                     bool symmetric) {
  const int dofs = 3, n = side * side * dofs;
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  const auto couple = [&](int p, int q) {
    for (int i = 0; i < dofs; ++i)
      for (int j = 0; j < dofs; ++j) {
        const int r = label[p] * dofs + i, c = label[q] * dofs + j;
        a(r, c) = u(rng);
        a(c, r) = symmetric ? a(r, c) : u(rng);
      }
  };
  for (int k = 0; k < side * side; ++k) couple(k, k);  // a body's own unknowns (K's dense diagonal blocks)
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x)
      for (int dy = 0; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if ((dy > 0 || dx > 0) && x + dx >= 0 && x + dx < side && y + dy < side)
            couple(y * side + x, (y + dy) * side + x + dx);
  for (const auto& [p, q] : extra) couple(p, q);
  for (int i = 0; i < n; ++i) a(i, i) = 0.5 + a.row(i).cwiseAbs().sum();
  return fromDense(a, symmetric);
}

// The multifrontal Cholesky and the supernodal LU with a quarter of CHOLMOD's explicit zeros in their
// amalgamated supernodes (kFrontZeros: the 3D programs' Cholesky, ConicKkt.cpp, and every force form's LU,
// LcpKkt.cpp): the same matrix solved exactly, by a factor with fewer entries.
TEST(LinearSolver, FewerExplicitZerosStillSolveExactlyWithASmallerFactor) {
  const int side = 30;
  std::vector<int> label(side * side);
  std::iota(label.begin(), label.end(), 0);
  std::shuffle(label.begin(), label.end(), std::mt19937(13));
  for (const bool symmetric : {true, false}) {
    SCOPED_TRACE(symmetric ? "multifrontal Cholesky" : "supernodal LU");
    const Sparse m = packingMatrix(side, {{31, 93}, {400, 462}}, label, symmetric);
    const auto make = [&](double zeros) {
      return symmetric ? makeMultifrontalCholeskySolver(Ordering::Auto, 1, false, zeros)
                       : makeSupernodalLuSolver(Ordering::Auto, 1, false, zeros);
    };
    auto columns = make(1.0), fewer = make(0.25);
    columns->analyse(m.pattern);
    fewer->analyse(m.pattern);
    expectSolves(*columns, m, 41);
    expectSolves(*fewer, m, 41);
    EXPECT_LT(fewer->factorNnz(), 0.95 * columns->factorNnz());
  }
}

// SolverSettings::reuseOrdering: a pattern that gained a few couplings is analysed on the ordering kept from
// the one before, and solved exactly, with about the fill of a fresh ordering; the same couplings numbered
// anew (the kept ordering now a bad one: its fill beyond kKeptOrderingFill) are ordered afresh, as are
// patterns of a solver that keeps nothing - both exactly as a new solver orders them.
TEST(LinearSolver, KeptOrderingServesTheNextPatternUntilItsFillGrows) {
  const int side = 30, nodes = side * side;
  std::vector<int> identity(nodes), shuffled(nodes);
  std::iota(identity.begin(), identity.end(), 0);
  shuffled = identity;
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(5));
  const std::vector<std::pair<int, int>> entered = {{31, 93}, {400, 462}, {700, 702}, {12, 72}, {888, 890}};
  struct Kind {
    const char* name;
    bool symmetric;
    std::unique_ptr<LinearSolver> (*make)(bool reuse);
  };
  const Kind kinds[] = {
      {"multifrontal Cholesky", true, [](bool reuse) { return makeMultifrontalCholeskySolver(Ordering::Auto, 1, reuse); }},
      {"CHOLMOD", true, [](bool reuse) { return makeCholmodSolver(Ordering::Auto, reuse); }},
      {"supernodal LU", false, [](bool reuse) { return makeSupernodalLuSolver(Ordering::Auto, 1, reuse); }}};
  for (const Kind& kind : kinds) {
    SCOPED_TRACE(kind.name);
    const Sparse before = packingMatrix(side, {}, identity, kind.symmetric);
    const Sparse after = packingMatrix(side, entered, identity, kind.symmetric);
    const Sparse relabelled = packingMatrix(side, entered, shuffled, kind.symmetric);
    ASSERT_GT(after.pattern.nnz(), before.pattern.nnz());
    const auto freshFill = [&](const Sparse& m) {
      auto fresh = kind.make(true);
      fresh->analyse(m.pattern);
      EXPECT_FALSE(fresh->orderingKept());
      EXPECT_TRUE(fresh->factor(m.values.data()));
      return fresh->factorNnz();
    };
    auto solver = kind.make(true);
    solver->analyse(before.pattern);
    EXPECT_FALSE(solver->orderingKept());
    expectSolves(*solver, before, 31);
    solver->analyse(after.pattern);
    EXPECT_TRUE(solver->orderingKept());
    expectSolves(*solver, after, 32);
    EXPECT_LT(solver->factorNnz(), 1.05 * freshFill(after));
    solver->analyse(relabelled.pattern);
    EXPECT_FALSE(solver->orderingKept());
    expectSolves(*solver, relabelled, 33);
    EXPECT_EQ(solver->factorNnz(), freshFill(relabelled));

    auto forgetful = kind.make(false);
    forgetful->analyse(before.pattern);
    forgetful->analyse(after.pattern);
    EXPECT_FALSE(forgetful->orderingKept());
    expectSolves(*forgetful, after, 34);
    EXPECT_EQ(forgetful->factorNnz(), freshFill(after));
  }
}

// cholmod_settings::SupervariableOrdering: on a packing's graph (3 unknowns per node, the nodes numbered at
// random) the ordering of the nodes' graph keeps each node's unknowns together and in order, and its fill is
// within a few per cent of CHOLMOD's AMD on the unknowns themselves (which finds the same supervariables); a
// pattern without any (a tridiagonal matrix: no two neighbouring columns alike) is left to CHOLMOD.
TEST(LinearSolver, SupervariableOrderingKeepsEachBodysUnknownsTogether) {
  const int side = 20, nodes = side * side;
  std::vector<int> label(nodes);
  std::iota(label.begin(), label.end(), 0);
  std::shuffle(label.begin(), label.end(), std::mt19937(9));
  Sparse m = packingMatrix(side, {{3, 250}, {17, 380}}, label, true);
  cholmod_common c;
  cholmod_start(&c);
  const auto wrap = [](const SparsePattern& p) {
    return cholmod_settings::patternView(p.n, p.colPtr.data(), p.rowIdx.data(), static_cast<size_t>(p.nnz()), 1);
  };
  cholmod_sparse a = wrap(m.pattern);
  std::vector<int> perm;
  cholmod_settings::SupervariableOrdering supervariables;
  ASSERT_TRUE(supervariables.order(a, c, Ordering::Amd, perm));
  ASSERT_EQ(static_cast<int>(perm.size()), m.pattern.n);
  std::vector<int> sorted = perm;
  std::sort(sorted.begin(), sorted.end());
  for (int k = 0; k < m.pattern.n; ++k) ASSERT_EQ(sorted[k], k);
  for (int k = 0; k < m.pattern.n; k += 3) {
    EXPECT_EQ(perm[k] % 3, 0);
    EXPECT_EQ(perm[k + 1], perm[k] + 1);
    EXPECT_EQ(perm[k + 2], perm[k] + 2);
  }
  c.nmethods = 1;
  c.method[0].ordering = CHOLMOD_GIVEN;
  cholmod_factor* given = cholmod_analyze_p(&a, perm.data(), nullptr, 0, &c);
  ASSERT_NE(given, nullptr);
  const double compressedFill = c.lnz;
  c.method[0].ordering = CHOLMOD_AMD;
  cholmod_factor* amd = cholmod_analyze(&a, &c);
  ASSERT_NE(amd, nullptr);
  EXPECT_LT(compressedFill, 1.05 * c.lnz);
  EXPECT_GT(compressedFill, 0.9 * c.lnz);
  cholmod_free_factor(&given, &c);
  cholmod_free_factor(&amd, &c);

  Sparse band = makeMatrix(50, true, 4, 1.0);
  for (int j = 0; j < 50; ++j) band.dense(j, (j * 7 + 3) % 50) = band.dense((j * 7 + 3) % 50, j) = 0.0;
  band = fromDense(band.dense, true);  // tridiagonal
  cholmod_sparse t = wrap(band.pattern);
  perm.assign(1, -1);
  EXPECT_FALSE(supervariables.order(t, c, Ordering::Amd, perm));
  EXPECT_EQ(perm, std::vector<int>(1, -1));
  cholmod_finish(&c);

  // Every solver orders the packing so, and solves it exactly.
  auto solver = makeMultifrontalCholeskySolver(Ordering::Auto, 1, false);
  solver->analyse(m.pattern);
  expectSolves(*solver, m, 35);
}

// A matrix that needs pivoting ([0 1; 1 0] blocks on the diagonal): the unpivoted LU fails its pivot floor
// and KLU factorises it, and the next factorisation of the pattern too.
TEST(LinearSolver, SupernodalLuFallsBackToKluWithoutAUsablePivot) {
  const int n = 40;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i + 1 < n; i += 2) {
    a(i, i + 1) = 1.0 + 0.01 * i;
    a(i + 1, i) = 2.0;
    a(i + 1, i + 1) = 0.5;
  }
  const Sparse m = fromDense(a, false);  // 2 x 2 blocks, the zero pivots included
  auto solver = makeSupernodalLuSolver(Ordering::Amd);
  solver->analyse(m.pattern);
  expectSolves(*solver, m, 14);
  expectSolves(*solver, m, 15);
  // An empty system (no unknowns) is factorised and solved trivially.
  SparsePattern empty;
  empty.upper = false;
  empty.colPtr.assign(1, 0);
  solver->analyse(empty);
  EXPECT_TRUE(solver->factor(nullptr));
  solver->solve(nullptr, nullptr);
  EXPECT_EQ(solver->factorNnz(), 0);
}

}  // namespace
}  // namespace gcd::test
