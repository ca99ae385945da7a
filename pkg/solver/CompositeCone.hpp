// The product K = K_1 x ... x K_p of a problem's cones, in row order, as the interior-point loop sees it:
// the Cone operations on whole row vectors (s, z, directions, right-hand sides of size rows()).
//
// Built from the blocks of a problem: consecutive orthant blocks are merged into one Orthant segment (a 2D
// step is a single segment, whose operations are then the whole-vector arithmetic of the loop before the
// seam existed), and every second-order-cone block is one SecondOrderCone segment. Dispatch is on ConeKind,
// per segment, to the concrete classes: no virtual call per row.
#pragma once

#include "solver/Cone.hpp"
#include "solver/Orthant.hpp"
#include "solver/SecondOrderCone.hpp"

#include <Eigen/Core>

#include <vector>

namespace gcd {

class CompositeCone {
 public:
  /// The cones of blocks with `kinds` and row starts `rowStart` (blocks + 1 entries).
  /// @throws std::invalid_argument for a second-order-cone block of an unsupported size.
  void build(const std::vector<ConeKind>& kinds, const std::vector<int>& rowStart);
  /// All `rows` in one orthant (the force form's complementarity pairs).
  void buildOrthant(int rows);

  int rows() const { return rows_; }
  /// The second-order cone of block `block` (of the build call).
  /// @throws std::logic_error if that block is an orthant.
  const SecondOrderCone& secondOrderCone(int block) const;
  /// Sum of the cones' degrees: mu = s'z / degree().
  int degree() const { return degree_; }
  bool orthantOnly() const { return socs_.empty(); }

  double minSpectral(const Eigen::VectorXd& x) const;
  /// e' x over all cones.
  double unitDot(const Eigen::VectorXd& x) const;
  /// Sum over the second-order cones of |s_0 z_1 + z_0 s_1|, the vector part of their Jordan product s o z
  /// (zero for orthants): linear in the angle by which a cone's s and z miss being opposite on their
  /// boundaries, where s'z is quadratic in it (the complementarity residual, docs/formulation.md).
  double jordanVectorSum(const Eigen::VectorXd& s, const Eigen::VectorXd& z) const;
  void shiftByUnit(Eigen::VectorXd& x, double alpha) const;
  void floorInterior(Eigen::VectorXd& x, double floor) const;
  /// Largest alpha with s + alpha ds and z + alpha dz in K.
  double stepLength(const Eigen::VectorXd& s, const Eigen::VectorXd& ds, const Eigen::VectorXd& z,
                    const Eigen::VectorXd& dz) const;
  /// Largest alpha with x + alpha dx in K.
  double stepLength(const Eigen::VectorXd& x, const Eigen::VectorXd& dx) const;
  /// Threads (1 or 2) for the step lengths of programs of at least kParallelRows rows.
  void setThreads(int threads) { threads_ = threads; }
  static constexpr int kParallelRows = 1 << 18;

  void setIdentityScaling();
  bool updateScaling(const Eigen::VectorXd& s, const Eigen::VectorXd& z, double rho);
  void mulW2(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;
  void mulRegularizedInverse(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;
  /// Block b's A_b' (W^2 + rho I)^{-1} A_b into kValues (see Cone::addReduced).
  void addReduced(int block, const double* a, int rows, int nd, double* kValues, const int* map) const;
  /// The same for the entries whose position in kValues lies in [lo, hi) (orthantOnly() cones only).
  void addReducedWithin(int block, const double* a, int rows, int nd, double* kValues, const int* map, int lo,
                        int hi) const;

  void affineRhs(const Eigen::VectorXd& s, const Eigen::VectorXd& z, Eigen::VectorXd& d) const;
  void centredRhs(const Eigen::VectorXd& s, const Eigen::VectorXd& z, double sigmaMu, Eigen::VectorXd& d) const;
  void combinedRhs(const Eigen::VectorXd& s, const Eigen::VectorXd& z, const Eigen::VectorXd& ds,
                   const Eigen::VectorXd& dz, double sigmaMu, Eigen::VectorXd& d) const;
  void gondzioCorrection(const Eigen::VectorXd& s, const Eigen::VectorXd& z, const Eigen::VectorXd& ds,
                         const Eigen::VectorXd& dz, double alpha, double lo, double hi, Eigen::VectorXd& d) const;
  void rhsShift(const Eigen::VectorXd& z, const Eigen::VectorXd& d, Eigen::VectorXd& y) const;

 private:
  struct Segment {
    ConeKind kind;
    int index;  ///< into orthants_ or socs_
    int start;  ///< first row
  };
  // Calls f(cone, firstRow) for every segment, with the concrete cone type.
  template <class F>
  void forEach(F&& f) const;
  template <class F>
  void forEach(F&& f);

  int rows_ = 0;
  int degree_ = 0;
  int threads_ = 1;
  std::vector<Segment> segments_;
  std::vector<Orthant> orthants_;
  std::vector<SecondOrderCone> socs_;
  std::vector<int> blockSegment_;   ///< (blocks) segment of each block
  std::vector<int> blockFirstRow_;  ///< (blocks) first row of the block within its segment
};

}  // namespace gcd
