// The orthant on its own: its Nesterov-Todd scaling and Jordan algebra are elementwise, and every operation
// of the Cone seam must equal its general definition (W = diag(sqrt(s/z)), lambda = sqrt(s z)).
#include "solver/Orthant.hpp"
#include "solver/CompositeCone.hpp"

#include "util/Packing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

namespace gcd {
namespace {

TEST(Orthant, ScalingAndRightHandSidesMatchTheGeneralDefinitions) {
  const int m = 50;
  UniformRandom rnd(3);
  std::vector<double> s(m), z(m), ds(m), dz(m);
  for (int r = 0; r < m; ++r) {
    s[r] = std::pow(10.0, -8 + 10 * rnd.next());
    z[r] = std::pow(10.0, -8 + 10 * rnd.next());
    ds[r] = 2 * rnd.next() - 1;
    dz[r] = 2 * rnd.next() - 1;
  }
  Orthant cone(m);
  const double rho = 1e-9;
  ASSERT_TRUE(cone.updateScaling(s.data(), z.data(), rho));
  std::vector<double> a(m), b(m), c(m);
  cone.mulW(z.data(), a.data());
  cone.mulWinv(s.data(), b.data());
  for (int r = 0; r < m; ++r) {
    const double lambda = std::sqrt(s[r] * z[r]);
    EXPECT_NEAR(a[r], lambda, 1e-14 * lambda);  // W z = lambda
    EXPECT_NEAR(b[r], lambda, 1e-14 * lambda);  // W^{-1} s = lambda
  }
  cone.mulW2(ds.data(), a.data());
  cone.mulRegularizedInverse(ds.data(), b.data());
  for (int r = 0; r < m; ++r) {
    EXPECT_DOUBLE_EQ(a[r], s[r] / z[r] * ds[r]);
    EXPECT_DOUBLE_EQ(b[r], ds[r] / (s[r] / z[r] + rho));
  }
  // lambda o lambda + (W^{-1} ds) o (W dz) - sigma mu = s z + ds dz - sigma mu; W (lambda \ d) = d / z.
  cone.combinedRhs(s.data(), z.data(), ds.data(), dz.data(), 0.5, a.data());
  cone.rhsShift(z.data(), a.data(), c.data());
  for (int r = 0; r < m; ++r) {
    EXPECT_DOUBLE_EQ(a[r], s[r] * z[r] + ds[r] * dz[r] - 0.5);
    EXPECT_DOUBLE_EQ(c[r], a[r] / z[r]);
  }
  cone.affineRhs(s.data(), z.data(), a.data());
  cone.centredRhs(s.data(), z.data(), 0.25, b.data());
  for (int r = 0; r < m; ++r) EXPECT_DOUBLE_EQ(b[r], a[r] - 0.25);
  EXPECT_EQ(cone.degree(), m);
  EXPECT_NEAR(cone.unitDot(s.data()), std::accumulate(s.begin(), s.end(), 0.0), 1e-12);
}

TEST(Orthant, StepToTheBoundaryAndGondzioRule) {
  Orthant cone(3);
  const double x[3] = {1.0, 2.0, 3.0}, dx[3] = {-4.0, 1.0, -1.0};
  EXPECT_DOUBLE_EQ(cone.stepLength(x, dx), 0.25);
  const double up[3] = {1.0, 0.0, 2.0};
  EXPECT_EQ(cone.stepLength(x, up), std::numeric_limits<double>::infinity());
  // Products at the trial point: 0.5, 5, 50 against [1, 10]: raise the first by 0.5, leave the second,
  // lower the third by at most hi = 10.
  const double s[3] = {0.5, 5.0, 50.0}, z[3] = {1.0, 1.0, 1.0}, zero[3] = {0, 0, 0};
  double d[3] = {0.0, 0.0, 0.0};
  cone.gondzioCorrection(s, z, zero, zero, 1.0, 1.0, 10.0, d);
  EXPECT_DOUBLE_EQ(d[0], -0.5);
  EXPECT_DOUBLE_EQ(d[1], 0.0);
  EXPECT_DOUBLE_EQ(d[2], 10.0);
  double floorMe[3] = {-1.0, 1e-12, 2.0};
  cone.floorInterior(floorMe, 1e-8);
  EXPECT_EQ(floorMe[0], 1e-8);
  EXPECT_EQ(floorMe[1], 1e-8);
  EXPECT_EQ(floorMe[2], 2.0);
  const double notInterior[3] = {1.0, 0.0, 1.0};
  EXPECT_FALSE(cone.updateScaling(notInterior, z, 0.0));
}

TEST(Orthant, ReducedBlockIsTheWeightedSumOfRowProducts) {
  Orthant cone(4);
  const double s[4] = {1.0, 2.0, 3.0, 4.0}, z[4] = {2.0, 2.0, 1.0, 0.5};
  ASSERT_TRUE(cone.updateScaling(s, z, 0.0));
  // A block of rows 2 and 3 of the segment, over two unknowns.
  const double a[4] = {1.0, 2.0, -1.0, 3.0};
  const int map[3] = {0, 1, 2};
  double k[3] = {0.0, 0.0, 0.0};
  cone.addReduced(a, 2, 2, 2, k, map);
  const double d2 = 1.0 / 3.0, d3 = 0.5 / 4.0;  // z / s
  EXPECT_DOUBLE_EQ(k[0], d2 * 1 * 1 + d3 * -1 * -1);
  EXPECT_DOUBLE_EQ(k[1], d2 * 1 * 2 + d3 * -1 * 3);
  EXPECT_DOUBLE_EQ(k[2], d2 * 4 + d3 * 9);
}

// The blocks of a 2D step (two or three rows over six unknowns, or over three) added to K by two threads, each
// for its half of K's positions, give K bit for bit as one pass does: every entry the same terms in the same
// order.
TEST(Orthant, ReducedBlocksAddedByPositionRangesEqualOnePass) {
  const int rows = 3 * 400;
  Orthant cone(rows);
  std::vector<double> s(rows), z(rows);
  for (int r = 0; r < rows; ++r) s[r] = 1.0 + std::sin(0.7 * r) * 0.9, z[r] = 1.0 + std::cos(1.3 * r) * 0.9;
  ASSERT_TRUE(cone.updateScaling(s.data(), z.data(), 1e-9));
  const int positions = 900;
  std::vector<double> one(positions, 0.25), split(positions, 0.25);
  int first = 0;
  for (int b = 0; first < rows; ++b) {
    const int nr = b % 3 == 2 ? 3 : 2, nd = b % 4 == 3 ? 3 : 6, pairs = nd * (nd + 1) / 2;
    if (first + nr > rows) break;
    std::vector<double> a(static_cast<size_t>(nr) * nd);
    for (size_t e = 0; e < a.size(); ++e) a[e] = std::sin(0.37 * (b + 1) * (e + 1));
    std::vector<int> map(pairs);
    for (int p = 0; p < pairs; ++p) map[p] = (b * 131 + p * 37) % positions;  // positions shared by blocks
    cone.addReduced(a.data(), nr, nd, first, one.data(), map.data());
    cone.addReducedWithin(a.data(), nr, nd, first, split.data(), map.data(), 0, positions / 3);
    cone.addReducedWithin(a.data(), nr, nd, first, split.data(), map.data(), positions / 3, positions);
    first += nr;
  }
  for (int p = 0; p < positions; ++p) EXPECT_EQ(one[p], split[p]) << p;
}

// The step to the boundary of a large program on two threads (s on one, z on the other) is the one-thread
// step exactly, whichever of s and z limits it.
TEST(Orthant, TwoThreadsFindTheSameStepLength) {
  const int rows = CompositeCone::kParallelRows + 1000;
  CompositeCone one, two;
  one.buildOrthant(rows);
  two.buildOrthant(rows);
  two.setThreads(2);
  Eigen::VectorXd s(rows), ds(rows), z(rows), dz(rows);
  for (int r = 0; r < rows; ++r) {
    s[r] = 1.0 + 0.5 * std::sin(0.1 * r);
    z[r] = 1.0 + 0.5 * std::cos(0.3 * r);
    ds[r] = std::sin(1.7 * r);
    dz[r] = std::cos(2.9 * r);
  }
  for (double scale : {1.0, 3.0, 0.2}) {
    const Eigen::VectorXd dzScaled = scale * dz;
    const double a = one.stepLength(s, ds, z, dzScaled), b = two.stepLength(s, ds, z, dzScaled);
    EXPECT_EQ(a, b);
    EXPECT_EQ(a, std::min(one.stepLength(s, ds), one.stepLength(z, dzScaled)));
    EXPECT_GT(a, 0.0);
    EXPECT_LT(a, std::numeric_limits<double>::infinity());
  }
}

}  // namespace
}  // namespace gcd
