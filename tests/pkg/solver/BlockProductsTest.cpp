// Products with a block-sparse matrix on two threads: the same numbers as on one, bit for bit, and those of
// an independent sparse product.
#include "solver/BlockProducts.hpp"

#include <gtest/gtest.h>

#include <Eigen/SparseCore>

#include <random>
#include <vector>

namespace gcd::test {
namespace {

struct BlockMatrix {
  int n = 0;
  std::vector<int> start{0}, dofStart{0}, dofs, valueStart{0};
  std::vector<double> values;
};

// Blocks like a packing's: two rows over the six unknowns of two discs, or one row over a disc's three (a
// wall), the discs near each other in numbering; every tenth entry exactly zero.
BlockMatrix randomBlocks(int bodies, int blocks, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  std::uniform_int_distribution<int> body(0, bodies - 1), near(1, 40), rows(1, 2);
  BlockMatrix m;
  m.n = 3 * bodies;
  for (int b = 0; b < blocks; ++b) {
    const int i = body(rng), r = rows(rng);
    const int j = (i + near(rng)) % bodies;
    const std::vector<int> owners = r == 2 ? std::vector<int>{i, j} : std::vector<int>{i};
    for (int o : owners)
      for (int k = 0; k < 3; ++k) m.dofs.push_back(3 * o + k);
    m.dofStart.push_back(static_cast<int>(m.dofs.size()));
    m.start.push_back(m.start.back() + r);
    for (int e = 0; e < r * 3 * static_cast<int>(owners.size()); ++e)
      m.values.push_back(m.values.size() % 10 == 0 ? 0.0 : value(rng));
    m.valueStart.push_back(static_cast<int>(m.values.size()));
  }
  return m;
}

Eigen::SparseMatrix<double> sparse(const BlockMatrix& m) {
  std::vector<Eigen::Triplet<double>> t;
  for (size_t b = 0; b + 1 < m.start.size(); ++b) {
    const int nd = m.dofStart[b + 1] - m.dofStart[b];
    for (int r = m.start[b]; r < m.start[b + 1]; ++r)
      for (int k = 0; k < nd; ++k)
        t.emplace_back(r, m.dofs[m.dofStart[b] + k], m.values[m.valueStart[b] + (r - m.start[b]) * nd + k]);
  }
  Eigen::SparseMatrix<double> a(m.start.back(), m.n);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

TEST(BlockProducts, TwoThreadsGiveOneThreadsNumbersBitForBit) {
  const BlockMatrix m = randomBlocks(100000, 320000, 7);
  ASSERT_GE(static_cast<long>(m.values.size()), BlockProducts::kParallelEntries);
  const int blocks = static_cast<int>(m.start.size()) - 1, rows = m.start.back();
  BlockProducts one, two;
  one.bind(blocks, m.start, m.dofStart, m.dofs, m.valueStart, m.values, m.n, 1);
  two.bind(blocks, m.start, m.dofStart, m.dofs, m.valueStart, m.values, m.n, 2);
  EXPECT_FALSE(one.parallel());
  ASSERT_TRUE(two.parallel());

  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd y(m.n), x(rows), base(m.n);
  for (int k = 0; k < m.n; ++k) y[k] = u(rng), base[k] = u(rng);
  for (int r = 0; r < rows; ++r) x[r] = r % 7 == 0 ? 0.0 : u(rng);  // the serial product skips zeros

  Eigen::VectorXd my1, my2;
  one.multiply(y, my1);
  two.multiply(y, my2);
  ASSERT_EQ(my1.size(), rows);
  EXPECT_TRUE((my1.array() == my2.array()).all());

  Eigen::VectorXd add1 = base, add2 = base, sub1 = base, sub2 = base;
  one.transposeAdd(x, add1);
  two.transposeAdd(x, add2);
  one.transposeSubtract(x, sub1);
  two.transposeSubtract(x, sub2);
  EXPECT_TRUE((add1.array() == add2.array()).all());
  EXPECT_TRUE((sub1.array() == sub2.array()).all());

  const Eigen::SparseMatrix<double> a = sparse(m);
  const Eigen::VectorXd ay = a * y, atx = a.transpose() * x;
  EXPECT_LT((my2 - ay).lpNorm<Eigen::Infinity>(), 1e-12 * ay.lpNorm<Eigen::Infinity>());
  EXPECT_LT((add2 - base - atx).lpNorm<Eigen::Infinity>(), 1e-12 * atx.lpNorm<Eigen::Infinity>());
  EXPECT_LT((sub2 - base + atx).lpNorm<Eigen::Infinity>(), 1e-12 * atx.lpNorm<Eigen::Infinity>());
}

TEST(BlockProducts, SmallMatricesStaySerial) {
  const BlockMatrix m = randomBlocks(100, 150, 3);
  BlockProducts two;
  two.bind(static_cast<int>(m.start.size()) - 1, m.start, m.dofStart, m.dofs, m.valueStart, m.values, m.n, 2);
  EXPECT_FALSE(two.parallel());
  Eigen::VectorXd y = Eigen::VectorXd::LinSpaced(m.n, -1.0, 1.0), out;
  two.multiply(y, out);
  const Eigen::VectorXd ay = sparse(m) * y;
  EXPECT_LT((out - ay).lpNorm<Eigen::Infinity>(), 1e-13);
}

}  // namespace
}  // namespace gcd::test
