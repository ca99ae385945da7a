// Deposited packings: no overlaps, inside the box, at rest on their supports, deterministic.
#include "TestScenes.hpp"

#include <gtest/gtest.h>

namespace gcd::test {
namespace {

TEST(Packing, DepositIsDenseNonOverlappingAndDeterministic) {
  DepositionSpec spec;
  spec.count = 800;
  spec.width = 40.0;
  spec.seed = 3;
  const std::vector<Disc> a = depositDiscs(spec);
  const std::vector<Disc> b = depositDiscs(spec);
  ASSERT_EQ(a.size(), 800u);
  double top = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].pos, b[i].pos);
    EXPECT_GE(a[i].radius, spec.rMin);
    EXPECT_LE(a[i].radius, spec.rMax);
    EXPECT_GE(a[i].pos.x() - a[i].radius, -1e-9);
    EXPECT_LE(a[i].pos.x() + a[i].radius, spec.width + 1e-9);
    EXPECT_GE(a[i].pos.y() - a[i].radius, -1e-9);
    top = std::max(top, a[i].pos.y() + a[i].radius);
    for (size_t j = 0; j < i; ++j)
      EXPECT_GT((a[i].pos - a[j].pos).norm() - a[i].radius - a[j].radius, -1e-9) << i << " " << j;
  }
  // Sequential deposition of 2D discs: porosity near 0.2 below the rough top.
  const double phi = porosity(a, spec.width, 0.8 * top);
  EXPECT_GT(phi, 0.15);
  EXPECT_LT(phi, 0.25);
}

TEST(Packing, EveryDiscRestsOnSupports) {
  DepositionSpec spec;
  spec.count = 300;
  spec.width = 25.0;
  const std::vector<Disc> d = depositDiscs(spec);
  for (size_t i = 0; i < d.size(); ++i) {
    int touching = 0;
    const bool floor = std::abs(d[i].pos.y() - d[i].radius) < 1e-9;
    for (size_t j = 0; j < i; ++j)
      touching += (d[i].pos - d[j].pos).norm() - d[i].radius - d[j].radius < 1e-9;
    const bool side = d[i].pos.x() - d[i].radius < 1e-9 || d[i].pos.x() + d[i].radius > spec.width - 1e-9;
    EXPECT_TRUE(floor || touching >= 2 || (touching >= 1 && side)) << "disc " << i;
  }
}

}  // namespace
}  // namespace gcd::test
