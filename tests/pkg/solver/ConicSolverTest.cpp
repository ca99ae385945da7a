// The interior-point solver on conic QPs with second-order cones: random problems of a few hundred cones
// checked by an independent KKT test (cone membership of s and z, stationarity, complementarity, zero
// duality gap), sparse against dense, a 2D step whose two rows per contact are rewritten as 2-dimensional
// cones, and infeasible and unbounded programs. (tests/python/test_cvxopt.py compares with CVXOPT.)
#include "TestScenes.hpp"

#include "solver/InteriorPointSolver.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace gcd::test {
namespace {

using Vec = Eigen::VectorXd;

// Smallest spectral value of block b's slice of x (orthant: min entry; second-order cone: x_0 - |x_1|).
double minSpectral(const ConicProblem& pb, int b, const Vec& x) {
  const int r0 = pb.rowStart[b], d = pb.rowStart[b + 1] - r0;
  if (pb.cone[b] == ConeKind::Orthant) return x.segment(r0, d).minCoeff();
  return x[r0] - x.segment(r0 + 1, d - 1).norm();
}

struct ConicKktReport {
  double primal = 0.0;           ///< most negative spectral value of g - A y
  double dual = 0.0;             ///< most negative spectral value of z
  double stationarity = 0.0;     ///< |H y - f + A'z| / max(|f|, |A'z|)
  double gap = 0.0;              ///< primal minus dual objective, relative
  double complementarity = 0.0;  ///< (g - A y)'z, relative to the objective scale
};

ConicKktReport checkKkt(const ConicProblem& pb, const ConicSolution& sol) {
  ConicKktReport r;
  Vec ay, hy, atz = Vec::Zero(pb.n);
  pb.multiply(sol.y, ay);
  const Vec s = pb.g - ay;
  pb.multiplyTransposeAdd(sol.z, atz);
  pb.hessianMultiply(sol.y, hy);
  for (int b = 0; b < pb.blocks(); ++b) {
    r.primal = std::min(r.primal, minSpectral(pb, b, s));
    r.dual = std::min(r.dual, minSpectral(pb, b, sol.z));
  }
  const double forceScale = std::max({pb.f.lpNorm<Eigen::Infinity>(), atz.lpNorm<Eigen::Infinity>(), 1e-6});
  r.stationarity = (hy - pb.f + atz).lpNorm<Eigen::Infinity>() / forceScale;
  // The dual of min 1/2 y'Hy - f'y s.t. g - Ay in K is max -1/2 y'Hy - g'z s.t. Hy - f + A'z = 0, z in K.
  const double primalObjective = 0.5 * sol.y.dot(hy) - pb.f.dot(sol.y);
  const double dualObjective = -0.5 * sol.y.dot(hy) - pb.g.dot(sol.z);
  const double scale = 1.0 + std::abs(primalObjective);
  r.gap = (primalObjective - dualObjective) / scale;
  r.complementarity = s.dot(sol.z) / scale;
  return r;
}

// A random strictly convex conic QP: n unknowns, `cones` blocks (three quarters second-order cones of sizes
// 2-5, the rest orthant blocks of 1-2 rows), each on 3-6 random unknowns, y = 0 strictly feasible, and
// H = D + B'B with off-diagonal entries.
ConicProblem randomConic(std::uint64_t seed, int n, int cones) {
  UniformRandom rnd(seed);
  ConicProblem pb;
  pb.reset(n);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) H(i, i) = 0.2 + rnd.next();
  for (int k = 0; k < n / 2; ++k) {
    const int i = static_cast<int>(rnd.next() * n), j = static_cast<int>(rnd.next() * n);
    const double a = 2 * rnd.next() - 1, b = 2 * rnd.next() - 1;
    H(i, i) += a * a;
    H(j, j) += b * b;
    H(i, j) += a * b;
    H(j, i) += a * b;
  }
  std::vector<int> rows, cols;
  std::vector<double> vals;
  for (int j = 0; j < n; ++j) {
    pb.H[j] = H(j, j);
    for (int i = 0; i < j; ++i)
      if (H(i, j) != 0.0) {
        rows.push_back(i);
        cols.push_back(j);
        vals.push_back(H(i, j));
      }
  }
  pb.Hupper = SparseUpper::fromTriplets(n, rows, cols, vals);
  for (int i = 0; i < n; ++i) pb.f[i] = 6 * rnd.next() - 3;
  const int sizes[6] = {2, 3, 3, 3, 4, 5};
  for (int c = 0; c < cones; ++c) {
    const bool soc = rnd.next() < 0.75;
    const int d = soc ? sizes[static_cast<int>(rnd.next() * 6)] : 1 + static_cast<int>(rnd.next() * 2);
    const int nd = 3 + static_cast<int>(rnd.next() * 4);
    std::vector<int> dofs;
    while (static_cast<int>(dofs.size()) < nd) {
      const int j = static_cast<int>(rnd.next() * n);
      if (std::find(dofs.begin(), dofs.end(), j) == dofs.end()) dofs.push_back(j);
    }
    std::vector<double> a(static_cast<size_t>(d) * nd), g(d);
    for (double& v : a) v = 2 * rnd.next() - 1;
    double tail = 0.0;
    for (int k = 0; k < d; ++k) {
      g[k] = soc ? rnd.next() - 0.5 : 0.05 + rnd.next();
      if (k > 0) tail += g[k] * g[k];
    }
    if (soc) g[0] = std::sqrt(tail) + 0.05 + rnd.next();
    pb.addBlock(soc ? ConeKind::SecondOrderCone : ConeKind::Orthant, dofs.data(), nd, a.data(), g.data(), d);
  }
  return pb;
}

TEST(ConicSolver, RandomSocpsSatisfyTheKktConditions) {
  SolverSettings settings;
  settings.tolerance = 1e-9;
  InteriorPointSolver solver(settings);
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const ConicProblem pb = randomConic(seed, 200, 300);
    ConicSolution sol;
    const SolveInfo info = solver.solve(pb, sol);
    ASSERT_EQ(info.status, SolverStatus::Solved) << "seed " << seed << ": " << toString(info.status);
    EXPECT_LE(info.iterations, 25) << "seed " << seed;
    const ConicKktReport k = checkKkt(pb, sol);
    EXPECT_GT(k.primal, -1e-8) << "seed " << seed;
    EXPECT_GE(k.dual, 0.0) << "seed " << seed;  // z stays interior
    EXPECT_LT(k.stationarity, 1e-8) << "seed " << seed;
    EXPECT_LT(std::abs(k.gap), 1e-7) << "seed " << seed;
    EXPECT_LT(std::abs(k.complementarity), 1e-7) << "seed " << seed;
    // Some cones are active (on their boundary with a load), some not: the test is not vacuous.
    int active = 0;
    for (int b = 0; b < pb.blocks(); ++b) active += sol.z[pb.rowStart[b]] > 1e-3;
    EXPECT_GT(active, 10) << "seed " << seed;
    EXPECT_LT(active, pb.blocks()) << "seed " << seed;
  }
}

TEST(ConicSolver, SparseAndDenseFactorisationsAgree) {
  const ConicProblem pb = randomConic(42, 60, 80);
  SolverSettings sparse, dense;
  sparse.tolerance = dense.tolerance = 1e-9;
  dense.dense = true;
  InteriorPointSolver a(sparse), b(dense);
  ConicSolution x, y;
  ASSERT_EQ(a.solve(pb, x).status, SolverStatus::Solved);
  ASSERT_EQ(b.solve(pb, y).status, SolverStatus::Solved);
  EXPECT_LT((x.y - y.y).lpNorm<Eigen::Infinity>(), 1e-7);
  EXPECT_NEAR(pb.objective(x.y), pb.objective(y.y), 1e-9 * (1 + std::abs(pb.objective(x.y))));
}

// A 2D contact's two rows s+- = (g - (B_N +- mu B_T) y) >= 0 are the 2-dimensional cone s_0 >= |s_1| with
// s_0 = (s+ + s-) / 2, s_1 = (s- - s+) / 2: the same program, hence the same motion and contact forces.
TEST(ConicSolver, TwoDimensionalConesReproduceTheOrthantRowsOfA2dStep) {
  ConicProblem rows;
  LcpProblem unused;
  assembleProgram(randomPacking(300, 4, 1.0), packingStep(), rows, unused);
  ConicProblem cones;
  cones.reset(rows.n);
  cones.H = rows.H;
  cones.f = rows.f;
  int twoRow = 0;
  for (int b = 0; b < rows.blocks(); ++b) {
    const int r0 = rows.rowStart[b], nr = rows.rowStart[b + 1] - r0, nd = rows.dofStart[b + 1] - rows.dofStart[b];
    const int* dofs = &rows.dofs[rows.dofStart[b]];
    const double* a = &rows.values[rows.valueStart[b]];
    if (nr == 1) {
      cones.addBlock(ConeKind::Orthant, dofs, nd, a, &rows.g[r0], 1);
      continue;
    }
    ++twoRow;
    std::vector<double> c(2 * static_cast<size_t>(nd));
    for (int k = 0; k < nd; ++k) {
      c[k] = 0.5 * (a[k] + a[nd + k]);       // (row+ + row-) / 2 = B_N
      c[nd + k] = 0.5 * (a[nd + k] - a[k]);  // (row- - row+) / 2 = -mu B_T
    }
    const double g[2] = {0.5 * (rows.g[r0] + rows.g[r0 + 1]), 0.5 * (rows.g[r0 + 1] - rows.g[r0])};
    cones.addBlock(ConeKind::SecondOrderCone, dofs, nd, c.data(), g, 2);
  }
  ASSERT_GT(twoRow, 500);
  SolverSettings tight;
  tight.tolerance = 1e-9;
  InteriorPointSolver a(tight), b(tight);
  ConicSolution x, y;
  const SolveInfo ia = a.solve(rows, x), ib = b.solve(cones, y);
  ASSERT_EQ(ia.status, SolverStatus::Solved);
  ASSERT_EQ(ib.status, SolverStatus::Solved) << toString(ib.status);
  EXPECT_LT((x.y - y.y).lpNorm<Eigen::Infinity>(), 1e-5);  // in mean radii
  // Objectives to the duality gap the tolerance allows: s'z <= tol (sum z + m |f|) (the solver's relative
  // complementarity).
  const double gapBound = tight.tolerance * (x.z.sum() + rows.rows() * rows.f.lpNorm<Eigen::Infinity>());
  EXPECT_NEAR(rows.objective(x.y), cones.objective(y.y), 2 * gapBound);
  // The generalised contact forces agree: A'z is the same vector in both forms.
  Vec fx = Vec::Zero(rows.n), fy = Vec::Zero(rows.n);
  rows.multiplyTransposeAdd(x.z, fx);
  cones.multiplyTransposeAdd(y.z, fy);
  EXPECT_LT((fx - fy).lpNorm<Eigen::Infinity>(), 1e-5 * std::max(1.0, fx.lpNorm<Eigen::Infinity>()));
  EXPECT_LE(ib.iterations, ia.iterations + 5);
}

TEST(ConicSolver, InfeasibleAndUnboundedSocpsAreReported) {
  InteriorPointSolver solver;
  {
    // (1 - y0, y1, 0) in K and y0 - 2 >= 0: y0 <= 1 - |y1| and y0 >= 2.
    ConicProblem pb;
    pb.reset(2);
    pb.H.setOnes();
    const int dofs[2] = {0, 1};
    const double a[6] = {1, 0, 0, -1, 0, 0}, g[3] = {1, 0, 0};
    pb.addBlock(ConeKind::SecondOrderCone, dofs, 2, a, g, 3);
    const double b[1] = {-1}, h[1] = {-2};
    pb.addBlock(ConeKind::Orthant, dofs, 1, b, h, 1);
    ConicSolution sol;
    const SolveInfo info = solver.solve(pb, sol);
    EXPECT_EQ(info.status, SolverStatus::Infeasible) << toString(info.status);
  }
  // minimise -y0 over (1 + y0, y0, -y1) in K: unbounded along y0 unless something else bounds it.
  const auto openLp = []() {
    ConicProblem pb;
    pb.reset(2);
    pb.f[0] = 1.0;
    const int dofs[2] = {0, 1};
    const double a[6] = {-1, 0, -1, 0, 0, 1}, g[3] = {1, 0, 0};
    pb.addBlock(ConeKind::SecondOrderCone, dofs, 2, a, g, 3);
    return pb;
  };
  {
    ConicProblem pb = openLp();  // and |y1| <= 1
    const int one = 1;
    const double b[2] = {1, -1}, h[2] = {1, 1};
    pb.addBlock(ConeKind::Orthant, &one, 1, b, h, 2);
    ConicSolution sol;
    const SolveInfo info = solver.solve(pb, sol);
    EXPECT_EQ(info.status, SolverStatus::Unbounded) << toString(info.status);
  }
  {
    // The same LP bounded by a second cone (y0 <= 3): solved, y0 = 3 on the boundary.
    ConicProblem pb = openLp();
    const int dofs[2] = {0, 1};
    const double c[6] = {1, 0, 0, 0, 0, 1}, h[3] = {3, 0, 0};  // (3 - y0, 0, -y1) in K
    pb.addBlock(ConeKind::SecondOrderCone, dofs, 2, c, h, 3);
    ConicSolution sol;
    SolverSettings tight;
    tight.tolerance = 1e-9;
    InteriorPointSolver lp(tight);
    ASSERT_EQ(lp.solve(pb, sol).status, SolverStatus::Solved);
    EXPECT_NEAR(sol.y[0], 3.0, 1e-7);
    EXPECT_NEAR(sol.y[1], 0.0, 1e-7);
  }
}

// A solve counts its substitutions and their time; a settled packing's needs few per factorisation (the
// predictor, the corrector, up to two centrality correctors, and refinement near the end).
TEST(ConicSolver, CountsItsSubstitutions) {
  const Scene scene = randomPacking(300, 11, 0.0);
  ConicProblem conic;
  LcpProblem lcp;
  assembleProgram(scene, packingStep(), conic, lcp);
  InteriorPointSolver solver{SolverSettings()};
  ConicSolution sol;
  const SolveInfo info = solver.solve(conic, sol);
  ASSERT_EQ(info.status, SolverStatus::Solved);
  EXPECT_GT(info.substitutionSeconds, 0.0);
  EXPECT_LT(info.substitutionSeconds, info.solveSeconds);
  EXPECT_GE(info.solves, 2 * info.iterations);
  EXPECT_LE(info.solves, 6 * info.factorizations);
}

}  // namespace
}  // namespace gcd::test
