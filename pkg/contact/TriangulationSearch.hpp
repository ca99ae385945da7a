// The search of potential grain-grain pairs over a triangulation of the centres, for discs (2D) and
// spheres (3D) alike (the completeness argument of PotentialContacts.hpp holds in any dimension).
//
// From every site i a depth-first search over the triangulation's edges, restricted to the ball of radius
// searchRadius(r_i, r_max, C_i) around centre i, visits every site whose cell the segment from i to a
// partner within the criterion can cross; the pair is kept when its gap is within the criterion. A pair is
// searched from its endpoint with the larger free-flight reach (of equal reaches, the smaller index):
// c_ij <= C_i = (reachFactor + absoluteReach) 2 |u_i| + minGap rMean whenever |u_i| >= |u_j|.
#pragma once

#include <algorithm>
#include <vector>

namespace gcd {

/// A potential pair found by the search; `edge`: the partner is a triangulation neighbour of i.
struct CandidatePair {
  int i, j;
  char edge;
};

/// Search radius of the completeness argument for a regular (power) triangulation: power cells crossed by
/// the segment of a pair (i, j) with gap g <= C belong to sites within r_i + 2 r_max + 2 C of centre i.
inline double regularSearchRadius(double ri, double rMax, double c) { return ri + 2.0 * rMax + 2.0 * c; }
/// The same for a Delaunay triangulation: Voronoi cells of centres within 1.5 (r_i + r_max + C).
inline double delaunaySearchRadius(double ri, double rMax, double c) { return 1.5 * (ri + rMax + c); }

/// The triangulation's finite edges as adjacency lists (both directions, compressed rows): the search walks
/// plain arrays instead of the triangulation's circulators (about 3x faster for the 2D search).
struct Adjacency {
  std::vector<int> start;  ///< (sites + 1)
  std::vector<int> list;
  std::vector<int> fill;   ///< workspace
  /// edges(f) calls f(a, b) once for every finite edge between sites a and b.
  template <class Edges>
  void build(int n, Edges&& edges) {
    start.assign(static_cast<size_t>(n) + 1, 0);
    edges([&](int a, int b) {
      ++start[a + 1];
      ++start[b + 1];
    });
    for (int k = 0; k < n; ++k) start[k + 1] += start[k];
    list.resize(static_cast<size_t>(start[n]));
    fill.assign(start.begin(), start.end() - 1);
    edges([&](int a, int b) {
      list[fill[a]++] = b;
      list[fill[b]++] = a;
    });
  }
  template <class F>
  void forEach(int k, F&& f) const {
    for (int e = start[k]; e < start[k + 1]; ++e) f(list[e]);
  }
};

/// Workspace of searchPairs, reused between calls.
struct PairSearchWork {
  std::vector<int> stamp;    ///< (sites) last source that reached each site, + 1
  std::vector<char> isEdge;  ///< (sites) reached directly from the source
  std::vector<int> stack;
};

/// Every pair within the criterion, sorted by (i, j), each once; false (and `pairs` incomplete) as soon as more
/// than maxPairs are found (with allEdges, an edge within the criterion counts twice).
///   pos(k): centre (an Eigen vector); radius(k); reachNorm(k) = |u_k|; cutoff(i, k) = c_ik;
///   searchRadius(r_i, r_max, C_i); forEachNeighbour(k, f): f(m) for every finite triangulation neighbour m
///   of site k, in a fixed order. allEdges: every triangulation edge is a pair too. sourceReach = the
///   C_i factors (reachFactor + absoluteReach, minGap rMean).
template <class Pos, class Radius, class ReachNorm, class Cutoff, class SearchRadius, class Neighbours>
bool searchPairs(int n, double rMax, double reachCoefficient, double minGapLength, Pos pos, Radius radius,
                 ReachNorm reachNorm, Cutoff cutoff, SearchRadius searchRadius, Neighbours forEachNeighbour,
                 bool allEdges, long maxPairs, PairSearchWork& work, std::vector<CandidatePair>& pairs) {
  std::vector<int>& stamp = work.stamp;
  std::vector<char>& isEdge = work.isEdge;
  std::vector<int>& stack = work.stack;
  stamp.assign(n, 0);
  isEdge.assign(n, 0);
  pairs.clear();
  for (int i = 0; i < n; ++i) {
    const auto& pi = pos(i);
    const double ri = radius(i);
    const double ui = reachNorm(i);
    const double ci = reachCoefficient * 2.0 * ui + minGapLength;
    const double rs = searchRadius(ri, rMax, ci);
    const double rs2 = rs * rs;
    if (allEdges)
      forEachNeighbour(i, [&](int k) {
        if (k > i) pairs.push_back({i, k, 1});
      });
    stack.assign(1, i);
    stamp[i] = i + 1;
    bool source = true;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      forEachNeighbour(v, [&](int k) {
        if (stamp[k] == i + 1) return;
        stamp[k] = i + 1;
        isEdge[k] = source ? 1 : 0;
        if ((pos(k) - pi).squaredNorm() > rs2) return;
        const double uk = reachNorm(k);
        if (uk < ui || (uk == ui && k > i)) {  // searched from one end only (equal reach: the smaller index)
          const double gap = (pos(k) - pi).norm() - ri - radius(k);
          if (gap <= cutoff(i, k)) pairs.push_back({std::min(i, k), std::max(i, k), isEdge[k]});
        }
        stack.push_back(k);
      });
      source = false;
    }
    if (static_cast<long>(pairs.size()) > maxPairs) return false;
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const CandidatePair& a, const CandidatePair& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
  pairs.erase(std::unique(pairs.begin(), pairs.end(),
                          [](const CandidatePair& a, const CandidatePair& b) { return a.i == b.i && a.j == b.j; }),
              pairs.end());
  return true;
}

}  // namespace gcd
