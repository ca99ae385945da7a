// Potential contacts of a step (paper 2.8): disc-disc pairs found through a CGAL triangulation of the centres
// (or, where grains move little, a uniform grid: contact/GridSearch.hpp, the same pairs) and disc-wall pairs,
// both filtered by one documented gap criterion.
//
// Criterion. Let u_i be disc i's free-flight displacement over the step (what it would travel with no
// contact: dt v_i + theta dt^2 a_i in the dynamic mode, with a_i the external acceleration and gravity; dt v_i
// in the static limit, where only prescribed motion is known; a blocked DOF moves dt v exactly). A pair is a
// potential contact when its initial gap is within reach:
//
//     g0_ij <= c_ij = reachFactor |u_i - u_j| + absoluteReach (|u_i| + |u_j|) + minGap rMean
//
// (a wall w: u_j = dt v_w). The relative term covers pairs that close on their own; the absolute one covers
// momentum passed along by collisions within the step (a disc at rest hit by a neighbour moves like the
// neighbour, so two discs of similar free flight can still meet); minGap keeps every touching or nearly
// touching pair and is the whole criterion in a static packing. It is a heuristic: the paper (2.8) notes that
// a pair missed this way costs a penetration that the next step corrects, and that the time step controls it.
//
// Edges. In the static limit (EdgePolicy::Auto) every edge of the triangulation is a potential contact as
// well, whatever its gap, as in the paper: with no inertia a grain that loses its equilibrium can travel far
// within one increment, and the triangulation still names the grains it can meet across a void.
//
// Completeness. Every pair satisfying the criterion is found, not only triangulation edges: the segment
// between the centres of such a pair crosses only cells of discs near the segment: power cells of discs
// within R_i = r_i + 2 r_max + 2 C_i of centre i, Voronoi cells of centres within 1.5 (r_i + r_max + C_i),
// with C_i >= c_ij. A search over the triangulation from the endpoint of larger reach, restricted to that
// ball, reaches every partner. The test compares with brute force.
#pragma once

#include "scene/Scene.hpp"

#include <memory>
#include <vector>

namespace gcd {

enum class TriangulationKind {
  Regular,   ///< weighted (power) triangulation with weights r^2: the natural one for polydisperse discs
  Delaunay,  ///< plain Delaunay triangulation of the centres, as in the paper
};

/// Whether every edge of the triangulation is a potential contact whatever its gap (the paper's 2.8
/// definition) on top of the gap criterion.
enum class EdgePolicy {
  Auto,    ///< in the static limit only, where no inertia bounds how far a grain moves in one increment
  Always,
  Never,
};

/// How the grain pairs within the criterion are found (the same pairs either way).
enum class PairSearch {
  Auto,           ///< a uniform grid when few grains fall in each grain's neighbouring cells, else the triangulation
  Triangulation,  ///< the triangulation of the centres (`triangulation`), as in the paper
  Grid,           ///< the grid whenever its cells do not outnumber the grains four to one (tests, comparisons)
};

struct ContactSettings {
  /// Safety factor on the relative free-flight displacement. Range >= 0.
  double reachFactor = 2.0;
  /// Factor on the sum of the two free-flight displacements. Range >= 0.
  double absoluteReach = 0.5;
  /// The pairs of the potential set that enter a dynamic step's first solve: those within the criterion with
  /// absoluteReach replaced by this (the rest, the reserve, zero-force pairs of the same model, enter a
  /// re-solve only where the answer violates their constraint: docs/formulation.md, "The reserve"). A value
  /// >= absoluteReach puts the whole potential set in the first solve. Range >= 0.
  double programReach = 0.1;
  /// Gap always kept, in units of the step's program length (mean radii; in a short dynamic step the loads'
  /// motion times StepSettings::loadLengthFactor, stepReach). Range >= 0.
  double minGap = 0.1;
  TriangulationKind triangulation = TriangulationKind::Regular;
  EdgePolicy edges = EdgePolicy::Auto;
  /// The search of grain pairs (contact/GridSearch.hpp). A search that must add every triangulation edge
  /// (edges) always triangulates.
  PairSearch pairSearch = PairSearch::Auto;
  /// A posteriori check: after a solve the moved scene is searched for overlapping pairs (a triangulation
  /// of the new centres, and every disc against every wall), and the initial one for pairs that overlapped on
  /// the way (grains move along straight lines over a step: a pair whose gap is within its relative
  /// displacement and whose centres came closer than the sum of the radii before the end, e.g. a fast grain
  /// passing through another); a pair overlapping by more than verifyOverlap (in the program's length unit,
  /// as minGap) that is not a
  /// potential contact is added and the step solved again, at most verifyRounds times (0: no re-solve; the
  /// largest overlap is still reported). The criterion above is a heuristic; this makes a missed pair cost
  /// one more solve instead of a penetration. Ranges >= 0.
  int verifyRounds = 3;
  double verifyOverlap = 1e-4;
  /// Grain-grain pairs a search may return, per grain on average: a time step so long that every grain's
  /// free flight reaches hundreds of others (10,000 discs in 4 steps of a collapsing column: all 5*10^7
  /// pairs) is refused with an InputError naming the fastest grain, instead of assembling a program that
  /// does not fit in memory. At 1,500 discs, 66 per grain (every grain's free flight 2.4 column widths)
  /// still solve in 4 s. Range >= 1.
  int maxPairsPerGrain = 100;
};

/// One potential contact. For disc-disc, normal = (x_j - x_i)/|x_j - x_i| points from disc i to disc j; for
/// a wall it is the wall's inward unit normal (from the wall to the disc).
struct PotentialContact {
  int i = -1;      ///< disc index in Scene::discs
  int j = -1;      ///< second disc index, or -1 for a wall
  int wall = -1;   ///< wall index in Scene::walls, or -1
  Vec2 normal{0.0, 0.0};
  double gap = 0.0;  ///< g0 (eq. 8): negative when overlapping
};

/// Free-flight displacement u_i of every disc over the step (see the criterion above).
struct ReachInput {
  std::vector<Vec2> discReach;  ///< (discs)
  std::vector<Vec2> wallReach;  ///< (walls)
  double reachFactor = 2.0;
  double absoluteReach = 0.5;
  double minGap = 0.1;          ///< in mean radii (stepReach passes the program's unit in them)
  bool allEdges = false;        ///< add every triangulation edge whatever its gap
  int maxPairsPerGrain = 100;   ///< ContactSettings::maxPairsPerGrain
  PairSearch search = PairSearch::Auto;  ///< ContactSettings::pairSearch
};

class PotentialContactFinder {
 public:
  PotentialContactFinder();
  ~PotentialContactFinder();
  PotentialContactFinder(const PotentialContactFinder&) = delete;
  PotentialContactFinder& operator=(const PotentialContactFinder&) = delete;

  /// All disc-disc pairs (i < j, sorted by i then j) and then disc-wall pairs (sorted by wall then disc)
  /// within the criterion. Deterministic. InputError when the disc-disc pairs exceed
  /// reach.maxPairsPerGrain per disc.
  void find(const Scene& scene, const ReachInput& reach, TriangulationKind kind,
            std::vector<PotentialContact>& out);

  /// Number of disc-disc pairs of the last find() that are not edges of the triangulation; -1 when they
  /// were found on a grid (no triangulation).
  long nonEdgePairs() const { return nonEdgePairs_; }

  /// Grains far larger than the others that the last find() searched apart (LargeGrains.hpp); nonEdgePairs()
  /// then counts the pairs among the others only.
  int largeGrains() const { return largeGrains_; }

 private:
  int largeGrains_ = 0;
  /// find() without setting the large grains apart, with the criterion's mean radius given.
  void findAll(const Scene& scene, const ReachInput& reach, TriangulationKind kind, std::vector<PotentialContact>& out, double rMean);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  long nonEdgePairs_ = 0;
};

/// The same criterion by O(n^2) brute force: the reference for tests (and the same InputError).
void findPotentialContactsBruteForce(const Scene& scene, const ReachInput& reach,
                                     std::vector<PotentialContact>& out);

/// Gap cutoff c_ij of the criterion for discs i and j.
double discPairCutoff(const ReachInput& reach, double rMean, int i, int j);
/// Gap cutoff of the criterion for disc i and wall w.
double discWallCutoff(const ReachInput& reach, double rMean, int i, int w);

/// Mean disc radius of a scene (1 if it has no discs).
double meanRadius(const Scene& scene);

}  // namespace gcd
