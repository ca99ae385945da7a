// Dense packings for tests, benchmarks and examples: sequential deposition under gravity (Visscher &
// Bolsterli 1972). Each disc falls at a random x, then rolls over the discs it meets until it rests on two
// supports (or the floor, or a support and a side wall). The result is at rest under gravity -y with every
// disc touching its supports (gap 0 to round-off): a settled packing, with porosity near 0.18 in 2D.
#pragma once

#include "scene/Scene.hpp"

#include <cstdint>
#include <vector>

namespace gcd {

struct DepositionSpec {
  int count = 0;               ///< discs to deposit
  double rMin = 0.5;           ///< radii uniform in [rMin, rMax] (d_max/d_min = rMax/rMin)
  double rMax = 1.15;
  double width = 0.0;          ///< box [0, width] above the floor y = 0
  double density = 1.0;        ///< mass per unit area: m = density pi r^2, inertia = m r^2 / 2 (discs)
  double frictionAngle = 0.5;  ///< [rad]
  std::uint64_t seed = 1;
};

/// Deposited discs (ids 0..count-1). Deterministic for a given spec.
std::vector<Disc> depositDiscs(const DepositionSpec& spec);

/// The deposited discs in a box: floor y = 0 and side walls x = 0 and x = width (ids count..count+2), all
/// fixed, with the discs' friction angle.
Scene depositedBox(const DepositionSpec& spec);

/// Porosity of the discs below height h in [0, width] x [0, h] (area of disc parts inside, exactly).
double porosity(const std::vector<Disc>& discs, double width, double height);

/// Deterministic uniform numbers in [0, 1) (splitmix64), identical on every platform.
class UniformRandom {
 public:
  explicit UniformRandom(std::uint64_t seed) : state_(seed) {}
  double next();

 private:
  std::uint64_t state_;
};

}  // namespace gcd
