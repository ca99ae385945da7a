#include "solver/Orthant.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>

namespace gcd {
namespace {

using ConstMap = Eigen::Map<const Eigen::VectorXd>;
using ConstArray = Eigen::Map<const Eigen::ArrayXd>;
using Array = Eigen::Map<Eigen::ArrayXd>;

}  // namespace

Orthant::Orthant(int size) : size_(size), ratio_(size, 1.0), regularized_(size, 1.0) {}

double Orthant::minSpectral(const double* x) const {
  return size_ ? ConstMap(x, size_).minCoeff() : std::numeric_limits<double>::infinity();
}

double Orthant::unitDot(const double* x) const { return size_ ? ConstMap(x, size_).sum() : 0.0; }

void Orthant::shiftByUnit(double* x, double alpha) const { Array(x, size_) += alpha; }

void Orthant::floorInterior(double* x, double floor) const { Array(x, size_) = Array(x, size_).max(floor); }

// The smallest -x/dx over the rows with dx < 0, dividing only at the rows that can beat the smallest so far
// (their test slackened by 1e-12, so the exact smallest quotient is never skipped: the result is bit for bit
// the minimum of all the quotients). Few rows pass the test, so its branch is predicted; a branch on the sign
// of dx alone, taken half the time at random, took 6 ns per row at 676,000 rows; the branchless minimum of
// all the quotients (Eigen's select) 0.66 ns per row at 7,000 rows and 5.2 ns at 700,000, this loop 0.57 ns
// at both (random rows, one thread).
double Orthant::stepLength(const double* x, const double* dx) const {
  constexpr double kSlack = 1.0 + 1e-12;
  double alpha = std::numeric_limits<double>::infinity();
  for (int i = 0; i < size_; ++i)
    if ((dx[i] < 0.0) & (x[i] < -alpha * kSlack * dx[i])) alpha = std::min(alpha, -x[i] / dx[i]);
  return alpha;
}

void Orthant::setIdentityScaling() {
  std::fill(ratio_.begin(), ratio_.end(), 1.0);
  std::fill(regularized_.begin(), regularized_.end(), 1.0);
}

bool Orthant::updateScaling(const double* s, const double* z, double rho) {
  const ConstArray sa(s, size_), za(z, size_);
  if (!((sa > 0).all() && (za > 0).all())) return false;
  Array ratio(ratio_.data(), size_);
  ratio = sa / za;
  Array(regularized_.data(), size_) = (ratio + rho).inverse();
  return true;
}

void Orthant::mulW(const double* x, double* y) const {
  Array(y, size_) = ConstArray(ratio_.data(), size_).sqrt() * ConstArray(x, size_);
}

void Orthant::mulWinv(const double* x, double* y) const {
  Array(y, size_) = ConstArray(x, size_) / ConstArray(ratio_.data(), size_).sqrt();
}

void Orthant::mulW2(const double* x, double* y) const {
  Array(y, size_) = ConstArray(ratio_.data(), size_) * ConstArray(x, size_);
}

void Orthant::mulRegularizedInverse(const double* x, double* y) const {
  Array(y, size_) = ConstArray(regularized_.data(), size_) * ConstArray(x, size_);
}

// K_b = sum_r D~_r a_r a_r', upper triangle, D~ = 1 / (s/z + rho).
namespace {

// K += A_b' D A_b for a block of `rows` rows over `nd` unknowns (upper triangle, row by row, in `map`'s order);
// compile-time sizes for the usual blocks let the compiler unroll the loops.
// Only the entries whose position lies in [lo, hi) (Within: two threads share K's values by position).
template <int Nd, int Rows, bool Within>
void addBlock(const double* d, const double* a, int rows, int nd, double* kValues, const int* map, int lo, int hi) {
  const int n = Nd > 0 ? Nd : nd, m = Rows > 0 ? Rows : rows;
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) {
      const int at = *map++;
      if (Within && (at < lo || at >= hi)) continue;
      double v = 0.0;
      for (int r = 0; r < m; ++r) v += d[r] * a[r * n + i] * a[r * n + j];
      kValues[at] += v;
    }
}

template <bool Within>
void addReducedBlock(const double* d, const double* a, int rows, int nd, double* kValues, const int* map, int lo,
                     int hi) {
  if (nd == 6 && rows == 2) return addBlock<6, 2, Within>(d, a, rows, nd, kValues, map, lo, hi);
  if (nd == 6 && rows == 3) return addBlock<6, 3, Within>(d, a, rows, nd, kValues, map, lo, hi);
  if (nd == 3 && rows == 2) return addBlock<3, 2, Within>(d, a, rows, nd, kValues, map, lo, hi);
  if (nd == 3 && rows == 3) return addBlock<3, 3, Within>(d, a, rows, nd, kValues, map, lo, hi);
  addBlock<0, 0, Within>(d, a, rows, nd, kValues, map, lo, hi);
}

}  // namespace

// The blocks of a step's programs: a disc pair's two or three rows over six unknowns, a disc–wall contact's
// over three (3D and rolling blocks take the general loop). The same operations in the same order either way.
void Orthant::addReduced(const double* a, int rows, int nd, int firstRow, double* kValues, const int* map) const {
  addReducedBlock<false>(regularized_.data() + firstRow, a, rows, nd, kValues, map, 0, 0);
}

void Orthant::addReducedWithin(const double* a, int rows, int nd, int firstRow, double* kValues, const int* map,
                               int lo, int hi) const {
  addReducedBlock<true>(regularized_.data() + firstRow, a, rows, nd, kValues, map, lo, hi);
}

void Orthant::affineRhs(const double* s, const double* z, double* d) const {
  Array(d, size_) = ConstArray(s, size_) * ConstArray(z, size_);
}

void Orthant::centredRhs(const double* s, const double* z, double sigmaMu, double* d) const {
  Array(d, size_) = ConstArray(s, size_) * ConstArray(z, size_) - sigmaMu;
}

void Orthant::combinedRhs(const double* s, const double* z, const double* ds, const double* dz, double sigmaMu,
                          double* d) const {
  Array(d, size_) = (ConstArray(s, size_) * ConstArray(z, size_) + ConstArray(ds, size_) * ConstArray(dz, size_)) -
                    sigmaMu;
}

void Orthant::gondzioCorrection(const double* s, const double* z, const double* ds, const double* dz, double alpha,
                                double lo, double hi, double* d) const {
  for (int r = 0; r < size_; ++r) {
    const double v = (s[r] + alpha * ds[r]) * (z[r] + alpha * dz[r]);
    double t = 0.0;
    if (v < lo) t = lo - v;
    else if (v > hi) t = std::max(hi - v, -hi);
    d[r] -= t;
  }
}

void Orthant::rhsShift(const double* z, const double* d, double* y) const {
  Array(y, size_) = ConstArray(d, size_) / ConstArray(z, size_);
}

}  // namespace gcd
