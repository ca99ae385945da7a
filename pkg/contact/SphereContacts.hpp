// Potential contacts of a 3D step: sphere-sphere pairs found through a CGAL 3D triangulation of the centres
// (regular, weights r^2, or Delaunay) and sphere-wall pairs, filtered by the gap criterion of
// PotentialContacts.hpp with 3D free-flight displacements:
//
//     g0_ij <= c_ij = reachFactor |u_i - u_j| + absoluteReach (|u_i| + |u_j|) + minGap rMean.
//
// The same completeness argument holds in 3D (TriangulationSearch.hpp): every pair within the criterion is
// found, not only triangulation edges (the test compares with brute force, also for a fast dilute gas). In
// the static limit (EdgePolicy::Auto) every triangulation edge is a potential contact as well.
#pragma once

#include "contact/PotentialContacts.hpp"
#include "scene/SphereScene.hpp"

#include <memory>
#include <vector>

namespace gcd {

/// One potential contact. Sphere-sphere: normal = (x_j - x_i)/|x_j - x_i| from sphere i to sphere j; a wall:
/// the wall's inward unit normal.
struct SphereContact {
  int i = -1;      ///< sphere index in SphereScene::spheres
  int j = -1;      ///< second sphere index, or -1 for a wall
  int wall = -1;   ///< wall index in SphereScene::walls, or -1
  Vec3 normal{0.0, 0.0, 1.0};
  double gap = 0.0;  ///< g0 (eq. 8): negative when overlapping
};

/// Free-flight displacement of every sphere and wall over the step, and the criterion's coefficients.
struct SphereReach {
  std::vector<Vec3> sphereReach;  ///< (spheres)
  std::vector<Vec3> wallReach;    ///< (walls)
  double reachFactor = 2.0;
  double absoluteReach = 0.5;
  double minGap = 0.1;            ///< in mean radii (sphereStepReach passes the program's unit in them)
  bool allEdges = false;          ///< add every triangulation edge whatever its gap
  int maxPairsPerGrain = 100;     ///< ContactSettings::maxPairsPerGrain
  PairSearch search = PairSearch::Auto;  ///< ContactSettings::pairSearch
};

class SphereContactFinder {
 public:
  SphereContactFinder();
  ~SphereContactFinder();
  SphereContactFinder(const SphereContactFinder&) = delete;
  SphereContactFinder& operator=(const SphereContactFinder&) = delete;

  /// All potential contacts: sphere pairs sorted by (i, j), then wall pairs by wall and sphere. InputError
  /// when the sphere pairs exceed reach.maxPairsPerGrain per sphere.
  void find(const SphereScene& scene, const SphereReach& reach, TriangulationKind kind,
            std::vector<SphereContact>& out);
  /// Sphere pairs of the last find() that are not edges of the triangulation; -1 when found on a grid.
  long nonEdgePairs() const { return nonEdgePairs_; }

  /// Grains far larger than the others that the last find() searched apart (LargeGrains.hpp); nonEdgePairs()
  /// then counts the pairs among the others only.
  int largeGrains() const { return largeGrains_; }

 private:
  int largeGrains_ = 0;
  /// find() without setting the large grains apart, with the criterion's mean radius given.
  void findAll(const SphereScene& scene, const SphereReach& reach, TriangulationKind kind, std::vector<SphereContact>& out, double rMean);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  long nonEdgePairs_ = 0;
};

/// The same criterion by O(n^2) brute force: the reference for tests (and the same InputError).
void findSphereContactsBruteForce(const SphereScene& scene, const SphereReach& reach, std::vector<SphereContact>& out);

/// Gap cutoffs of the criterion for spheres i, j and for sphere i and wall w.
double spherePairCutoff(const SphereReach& reach, double rMean, int i, int j);
double sphereWallCutoff(const SphereReach& reach, double rMean, int i, int w);

/// Mean sphere radius of a scene (1 if it has no spheres).
double meanRadius(const SphereScene& scene);

}  // namespace gcd
