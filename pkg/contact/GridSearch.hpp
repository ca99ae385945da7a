// The search of potential grain-grain pairs over a uniform grid of cells, for discs (2D) and spheres (3D).
//
// Every pair within the criterion has its centres at most r_i + r_j + c_ij <= 2 r_max + c_max apart, c_max a
// bound of the criterion over all pairs (c_ij <= (reachFactor + absoluteReach)(|u_i| + |u_j|) + minGap rMean).
// With cells of that side, such a pair lies in the same cell or in neighbouring ones (3^D cells around
// each grain): the search is complete by construction, and returns exactly the pairs of the triangulation
// search (the tests compare both with brute force). It costs O(grains x grains per 3^D cells) with no
// triangulation to build, and is used while that is the cheaper (kGridCandidatesPerGrain): the triangulation
// where the cells hold many grains (a fast grain or a wide spread of radii makes them large) or the grains
// spread so thinly over their bounding box that the cells would outnumber them.
#pragma once

#include "contact/GrainGeometry.hpp"
#include "contact/PotentialContacts.hpp"
#include "contact/TriangulationSearch.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace gcd {

/// The grid search is taken when it visits at most kGridCandidatesPerGrain[D] candidates per grain
/// (estimated from the grains' mean density over their bounding box) and needs at most kGridCellsPerGrain
/// cells per grain. Measured (gcd-bench settled deposits, one thread, per search): the grid costs about
/// 0.6 us per grain plus 3 ns per candidate, the triangulation search at least 2.8 us per disc and 12.6 us per
/// sphere, more as the reach grows (its search balls grow with it: with every grain's reach larger, 1,500
/// discs at 2,250 candidates per grain, the grid was still 3.7x faster, 1,000 spheres at 1,000 candidates
/// 9.6x). The limits keep the grid where it costs no more than the triangulation's least, which is what the
/// triangulation costs when a single fast grain sets the cells' size for all: 500 candidates for discs, 2,000
/// for spheres.
constexpr double kGridCandidatesPerGrain[4] = {0.0, 0.0, 500.0, 2000.0};
constexpr double kGridCellsPerGrain = 4.0;

/// Workspace of gridPairs, reused between calls.
struct GridSearchWork {
  std::vector<int> cellStart;  ///< (cells + 1) grains of each cell, compressed
  std::vector<int> grains;     ///< grains sorted by cell
  std::vector<long> cellOf;    ///< (grains) linear cell index
  std::vector<int> fill;       ///< (cells) workspace of the sort
};

/// The grid of a search: D cells of side `side` per axis from `lower`.
template <int D>
struct Grid {
  std::array<double, D> lower{};
  std::array<long, D> count{};
  double side = 0.0;
  long cells() const {
    long c = 1;
    for (long k : count) c *= k;
    return c;
  }
};

/// The grid for grains at pos(0..n-1) and a pair reach (centre distance) of at most `reach`; false when it
/// needs more than kGridCellsPerGrain cells per grain or, unless `anyCost`, when the grid search could cost
/// more than the triangulation (kGridCandidatesPerGrain).
template <int D, class Pos>
bool planGrid(int n, double reach, Pos pos, bool anyCost, Grid<D>& grid) {
  const double side = reach * (1.0 + 1e-9);  // a pair at exactly `reach` stays within it despite rounding
  if (n < 2 || !(side > 0) || !std::isfinite(side)) return false;
  std::array<double, D> lo, hi;
  lo.fill(INFINITY);
  hi.fill(-INFINITY);
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < D; ++d) {
      lo[d] = std::min(lo[d], pos(i)[d]);
      hi[d] = std::max(hi[d], pos(i)[d]);
    }
  double volume = 1.0, cells = 1.0;
  std::array<double, D> count;
  for (int d = 0; d < D; ++d) {
    const double extent = hi[d] - lo[d];
    if (!std::isfinite(extent)) return false;
    count[d] = std::floor(extent / side) + 1.0;
    cells *= count[d];
    volume *= count[d] * side;  // the cells' volume: at least side^D, whatever the extent
  }
  const double candidates = std::pow(3.0 * side, D) * n / volume;
  if (!(cells <= kGridCellsPerGrain * n) || !(anyCost || candidates <= kGridCandidatesPerGrain[D])) return false;
  for (int d = 0; d < D; ++d) {
    grid.lower[d] = lo[d];
    grid.count[d] = static_cast<long>(count[d]);
  }
  grid.side = side;
  return true;
}

/// Every pair (i < j) whose gap |x_j - x_i| - r_i - r_j is at most cutoff(i, j), sorted by (i, j), each
/// once (edge = 0: no triangulation says otherwise), on the grid of planGrid, whose side bounds the centre
/// distance of every such pair; false (and `pairs` incomplete) as soon as more than maxPairs are found.
template <int D, class Pos, class Radius, class Cutoff>
bool gridPairs(int n, const Grid<D>& grid, Pos pos, Radius radius, Cutoff cutoff, long maxPairs, GridSearchWork& work,
               std::vector<CandidatePair>& pairs) {
  const long cells = grid.cells();
  const auto coordinate = [&](int i, int d) {
    const long c = static_cast<long>((pos(i)[d] - grid.lower[d]) / grid.side);
    return std::min(std::max(c, 0L), grid.count[d] - 1);
  };
  work.cellOf.resize(n);
  work.cellStart.assign(static_cast<size_t>(cells) + 1, 0);
  for (int i = 0; i < n; ++i) {
    long c = 0;
    for (int d = D - 1; d >= 0; --d) c = c * grid.count[d] + coordinate(i, d);
    work.cellOf[i] = c;
    ++work.cellStart[c + 1];
  }
  for (long c = 0; c < cells; ++c) work.cellStart[c + 1] += work.cellStart[c];
  work.grains.resize(n);
  work.fill.assign(work.cellStart.begin(), work.cellStart.end() - 1);
  for (int i = 0; i < n; ++i) work.grains[work.fill[work.cellOf[i]]++] = i;  // ascending within each cell
  pairs.clear();
  const double side2 = grid.side * grid.side;
  for (int i = 0; i < n; ++i) {
    std::array<long, D> ci;
    for (int d = 0; d < D; ++d) ci[d] = coordinate(i, d);
    const size_t first = pairs.size();
    const auto& pi = pos(i);
    const double ri = radius(i);
    // The 3^D cells around i's, in a fixed order.
    std::array<int, D> offset;
    offset.fill(-1);
    for (;;) {
      long c = 0;
      bool inside = true;
      for (int d = D - 1; d >= 0 && inside; --d) {
        const long k = ci[d] + offset[d];
        inside = k >= 0 && k < grid.count[d];
        c = c * grid.count[d] + k;
      }
      if (inside)
        for (int e = work.cellStart[c]; e < work.cellStart[c + 1]; ++e) {
          const int k = work.grains[e];
          if (k <= i) continue;
          const double d2 = (pos(k) - pi).squaredNorm();
          if (d2 > side2) continue;
          const double gap = std::sqrt(d2) - ri - radius(k);
          if (gap <= cutoff(i, k)) pairs.push_back({i, k, 0});
        }
      int d = 0;
      while (d < D && offset[d] == 1) offset[d++] = -1;
      if (d == D) break;
      ++offset[d];
    }
    std::sort(pairs.begin() + static_cast<long>(first), pairs.end(),
              [](const CandidatePair& a, const CandidatePair& b) { return a.j < b.j; });
    if (static_cast<long>(pairs.size()) > maxPairs) return false;
  }
  return true;
}

/// A finder's grid search (D = 2: discs, 3: spheres; `kind` names them in errors): the pairs (i < j) of
/// `grains` within cutoff(i, j), the criterion of `reach` (reachFactor, absoluteReach, minGap, search,
/// allEdges, maxPairsPerGrain) for the free flights grainReach, appended to `out` with their geometry. False
/// (nothing appended) when the search is to triangulate: PairSearch::Triangulation, allEdges, or a grid that
/// does not pay (planGrid). InputError beyond maxPairsPerGrain pairs per grain, as the triangulation search.
template <int D, class Contact, class Grain, class Wall, class Vec, class Reach, class Cutoff>
bool findOnGrid(const char* kind, const std::vector<Grain>& grains, const std::vector<Wall>& walls,
                const std::vector<Vec>& grainReach, const Reach& reach, double rMean, Cutoff cutoff,
                GridSearchWork& work, std::vector<CandidatePair>& pairs, std::vector<Contact>& out) {
  if (reach.search == PairSearch::Triangulation || reach.allEdges) return false;
  const int n = static_cast<int>(grains.size());
  double rMax = 0.0, uMax = 0.0;
  for (const Grain& g : grains) rMax = std::max(rMax, g.radius);
  for (const Vec& u : grainReach) uMax = std::max(uMax, u.norm());
  // c_ij <= (reachFactor + absoluteReach) (|u_i| + |u_j|) + minGap rMean: the pair's centres are within
  // 2 r_max + c_max.
  const double pairReach =
      2.0 * rMax + 2.0 * (reach.reachFactor + reach.absoluteReach) * uMax + reach.minGap * rMean;
  const auto pos = [&](int k) -> const auto& { return grains[k].pos; };
  Grid<D> grid;
  if (!planGrid<D>(n, pairReach, pos, reach.search == PairSearch::Grid, grid)) return false;
  if (!gridPairs<D>(n, grid, pos, [&](int k) { return grains[k].radius; }, cutoff,
                    pairLimit(n, reach.maxPairsPerGrain), work, pairs))
    throwTooManyPairs(kind, grains, grainReach, rMean, reach.maxPairsPerGrain);
  for (const CandidatePair& pr : pairs) out.push_back(grainPair<Contact>(pr.i, pr.j, grains, walls));
  return true;
}

}  // namespace gcd
