// The non-negative orthant of `size` independent rows: s_r >= 0, z_r >= 0, s_r z_r = 0. Its Nesterov-Todd
// scaling is diagonal, W = diag(sqrt(s / z)), and every operation of the Cone seam is elementwise; they are
// computed from s and z directly (E = s / z, d / z, s z + ds dz), never through sqrt(s z).
#pragma once

#include "solver/Cone.hpp"

#include <vector>

namespace gcd {

class Orthant final : public Cone {
 public:
  explicit Orthant(int size);

  int size() const override { return size_; }
  int degree() const override { return size_; }

  double minSpectral(const double* x) const override;
  double unitDot(const double* x) const override;
  void shiftByUnit(double* x, double alpha) const override;
  void floorInterior(double* x, double floor) const override;
  double stepLength(const double* x, const double* dx) const override;

  void setIdentityScaling() override;
  bool updateScaling(const double* s, const double* z, double rho) override;
  void mulW(const double* x, double* y) const override;
  void mulWinv(const double* x, double* y) const override;
  void mulW2(const double* x, double* y) const override;
  void mulRegularizedInverse(const double* x, double* y) const override;
  void addReduced(const double* a, int rows, int nd, int firstRow, double* kValues, const int* map) const override;
  /// addReduced for the entries whose position in kValues lies in [lo, hi) only, the others skipped.
  void addReducedWithin(const double* a, int rows, int nd, int firstRow, double* kValues, const int* map, int lo,
                        int hi) const;

  void affineRhs(const double* s, const double* z, double* d) const override;
  void centredRhs(const double* s, const double* z, double sigmaMu, double* d) const override;
  void combinedRhs(const double* s, const double* z, const double* ds, const double* dz, double sigmaMu,
                   double* d) const override;
  void gondzioCorrection(const double* s, const double* z, const double* ds, const double* dz, double alpha,
                         double lo, double hi, double* d) const override;
  void rhsShift(const double* z, const double* d, double* y) const override;

 private:
  int size_;
  std::vector<double> ratio_;        ///< (size) W^2 = s / z
  std::vector<double> regularized_;  ///< (size) 1 / (s / z + rho): the regularised inverse of W^2
};

}  // namespace gcd
