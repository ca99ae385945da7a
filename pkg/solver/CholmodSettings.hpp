// CHOLMOD settings shared by CHOLMOD's Cholesky (CholmodSolver.cpp) and gcd's multifrontal factorisations
// (Multifrontal.cpp), which both take CHOLMOD's supernodal analysis. Included by those two sources only (it
// needs cholmod.h).
#pragma once

#include "solver/SolverSettings.hpp"

#include <cholmod.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace gcd::cholmod_settings {

/// AMD alone below this many unknowns (the ordering is redone whenever the contact pattern changes, so its
/// cost counts); AMD and METIS above, keeping the one with less fill (30 % fewer flops at 26,000 discs).
constexpr int kMetisFrom = 30000;

/// Supernodes amalgamated up to 16 / 48 / 96 columns with at most 40 / 20 / 10 % explicit zeros: at 26,000
/// discs 18-22 % faster per Cholesky solve than 32 / 96 / 192 with 95 / 40 / 20 % (the factor's zeros cost
/// every triangular solve), 3D 17 % (1,000 spheres) and 30 % (5,000).
inline void amalgamate(cholmod_common& c) {
  c.nrelax[0] = 16;
  c.nrelax[1] = 48;
  c.nrelax[2] = 96;
  c.zrelax[0] = 0.4;
  c.zrelax[1] = 0.2;
  c.zrelax[2] = 0.1;
}

/// A CHOLMOD view of the pattern of an n x n matrix in packed compressed columns with sorted int row indices:
/// stype 1 when it is the upper triangle of a symmetric matrix, -1 the lower one, 0 unsymmetric. CHOLMOD
/// reads colPtr and rowIdx, which must outlive the view; the values are set by the caller where needed.
inline cholmod_sparse patternView(int n, const int* colPtr, const int* rowIdx, size_t nnz, int stype) {
  cholmod_sparse a{};
  a.nrow = a.ncol = static_cast<size_t>(n);
  a.nzmax = nnz;
  a.p = const_cast<int*>(colPtr);
  a.i = const_cast<int*>(rowIdx);
  a.stype = stype;
  a.itype = CHOLMOD_INT;
  a.xtype = CHOLMOD_PATTERN;
  a.dtype = CHOLMOD_DOUBLE;
  a.sorted = 1;
  a.packed = 1;
  return a;
}

/// The fill-reducing ordering(s) cholmod_analyze tries for `n` unknowns.
inline void chooseOrdering(cholmod_common& c, Ordering ordering, int n) {
  c.nmethods = 1;
  c.method[0].ordering = CHOLMOD_AMD;
  if (ordering == Ordering::Metis) c.method[0].ordering = CHOLMOD_METIS;
  if (ordering == Ordering::NestedDissection) c.method[0].ordering = CHOLMOD_NESDIS;
  if (ordering == Ordering::Auto && n >= kMetisFrom) {
    c.nmethods = 2;
    c.method[1].ordering = CHOLMOD_METIS;
  }
}

/// The columns' ordering of an ordering of supervariables: order[k] the k-th supervariable, first[g] .. first[g + 1]
/// the columns of supervariable g (first has one entry more than there are supervariables).
inline void expandToColumns(const int* order, int nodes, const std::vector<int>& first, std::vector<int>& perm) {
  perm.clear();
  for (int k = 0; k < nodes; ++k)
    for (int j = first[order[k]]; j < first[order[k] + 1]; ++j) perm.push_back(j);
}

/// The fill-reducing ordering (chooseOrdering for `a.nrow` unknowns) of the graph of a pattern's supervariables,
/// expanded to its columns. A supervariable is a run of consecutive columns with the same pattern (the diagonal
/// included): the two or three unknowns of a disc, the six of a sphere, whose rows and columns every contact
/// couples together. Ordered as one node, they stay together in the ordering, as AMD's and METIS's own
/// supervariable detection would keep them, and the ordering works on a graph with a third (a sixth) of the
/// nodes and a ninth of the edges: CHOLMOD's analysis of a 100,000-disc step (AMD and METIS both, their column
/// counts) took 0.65 s against 1.17 s, a 64,000-disc one 0.38 against 0.65 s, with 1.1-1.5 % more fill
/// (another METIS bisection; the same iterations). The work vectors are kept from one analysis to the next
/// (fresh memory costs a page fault per 4 kB page, assignKeepingStorage in Multifrontal.cpp). The multifrontal
/// factorisations take the supernodal analysis of the supervariables' graph itself (analyseCompressed) and
/// expand it, instead of analysing the columns again with the ordering: 1,500 discs 4.2 -> 3.0 ms of a 22 ms
/// step, 100,000 discs 1.03 -> 0.90 s (fill +0.2-0.6 %: the relaxed amalgamation counted in supervariables).
class SupervariableOrdering {
 public:
  /// The ordering of `a` (one triangle of a symmetric pattern) in `perm`; false, `perm` untouched, when no two
  /// columns merge (the ordering is then CHOLMOD's of `a` itself).
  bool order(const cholmod_sparse& a, cholmod_common& c, Ordering ordering, std::vector<int>& perm) {
    const int n = static_cast<int>(a.nrow);
    const int nodes = compress(a);
    if (nodes < 0) return false;
    cholmod_sparse b = patternView(nodes, colPtr_.data(), rowIdx_.data(), rowIdx_.size(), 1);
    chooseOrdering(c, ordering, n);  // the rule of the unknowns' count, not the nodes'
    const int supernodal = c.supernodal;
    c.supernodal = CHOLMOD_SIMPLICIAL;  // only the ordering is wanted
    cholmod_factor* f = cholmod_analyze(&b, &c);
    c.supernodal = supernodal;
    if (f == nullptr) return false;
    expandToColumns(static_cast<const int*>(f->Perm), nodes, first_, perm);
    cholmod_free_factor(&f, &c);
    return true;
  }

  /// CHOLMOD's supernodal analysis (as `c` is set: amalgamation, ordering by chooseOrdering for a.nrow
  /// unknowns) of the supervariables' graph itself, nrelax taken in supervariables (the columns' thresholds
  /// over the mean supervariable's width): its supernodes, rows and ordering are in supervariables, `first`
  /// holds each one's first column and a.nrow at the end. The factor of the whole pattern has the same
  /// structure with every supervariable expanded to its columns (they are indistinguishable). nullptr when
  /// no two columns merge.
  cholmod_factor* analyseCompressed(const cholmod_sparse& a, cholmod_common& c, Ordering ordering,
                                    std::vector<int>& first) {
    const int n = static_cast<int>(a.nrow);
    const int nodes = compress(a);
    if (nodes < 0) return nullptr;
    cholmod_sparse b = patternView(nodes, colPtr_.data(), rowIdx_.data(), rowIdx_.size(), 1);
    chooseOrdering(c, ordering, n);
    size_t nrelax[3];
    const double width = static_cast<double>(n) / nodes;
    for (int k = 0; k < 3; ++k) {
      nrelax[k] = c.nrelax[k];
      c.nrelax[k] = std::max<size_t>(1, static_cast<size_t>(std::lround(static_cast<double>(nrelax[k]) / width)));
    }
    cholmod_factor* f = cholmod_analyze(&b, &c);
    for (int k = 0; k < 3; ++k) c.nrelax[k] = nrelax[k];
    first = first_;
    return f;
  }

 private:
  // The supervariables of a (SupervariableOrdering) and the upper triangle of their graph in colPtr_,
  // rowIdx_; their number, or -1 when no two columns merge.
  int compress(const cholmod_sparse& a) {
    const int n = static_cast<int>(a.nrow);
    if (n < 2) return -1;
    symmetrise(a);
    node_.resize(n);
    first_.clear();
    mark_.assign(n, -1);
    for (int j = 0; j < n; ++j) {
      bool same = j > 0 && p_[j + 1] - p_[j] == p_[j] - p_[j - 1];
      if (same) {
        for (int e = p_[j - 1]; e < p_[j]; ++e) mark_[i_[e]] = j;
        for (int e = p_[j]; e < p_[j + 1] && same; ++e) same = mark_[i_[e]] == j;
      }
      if (!same) first_.push_back(j);
      node_[j] = static_cast<int>(first_.size()) - 1;
    }
    const int nodes = static_cast<int>(first_.size());
    if (nodes == n) return -1;
    first_.push_back(n);  // first_[g + 1]: the end of supervariable g's columns
    // The supervariables' graph, its upper triangle: the nodes of each one's first column.
    colPtr_.assign(static_cast<size_t>(nodes) + 1, 0);
    rowIdx_.clear();
    mark_.assign(n, -1);
    for (int g = 0; g < nodes; ++g) {
      for (int e = p_[first_[g]]; e < p_[first_[g] + 1]; ++e) {
        const int h = node_[i_[e]];
        if (h <= g && mark_[h] != g) {
          mark_[h] = g;
          rowIdx_.push_back(h);
        }
      }
      std::sort(rowIdx_.begin() + colPtr_[g], rowIdx_.end());
      colPtr_[g + 1] = static_cast<int>(rowIdx_.size());
    }
    return nodes;
  }

  // Both triangles of a's pattern (packed, compressed columns, int indices) and the diagonal, in p_, i_.
  void symmetrise(const cholmod_sparse& a) {
    const int n = static_cast<int>(a.nrow);
    const auto* ap = static_cast<const int*>(a.p);
    const auto* ai = static_cast<const int*>(a.i);
    p_.assign(static_cast<size_t>(n) + 1, 0);
    for (int j = 0; j < n; ++j) {
      ++p_[j + 1];  // the diagonal
      for (int e = ap[j]; e < ap[j + 1]; ++e)
        if (ai[e] != j) {
          ++p_[j + 1];
          ++p_[ai[e] + 1];
        }
    }
    for (int j = 0; j < n; ++j) p_[j + 1] += p_[j];
    i_.resize(static_cast<size_t>(p_[n]));
    fill_.assign(p_.begin(), p_.end() - 1);
    for (int j = 0; j < n; ++j) {
      i_[fill_[j]++] = j;
      for (int e = ap[j]; e < ap[j + 1]; ++e)
        if (ai[e] != j) {
          i_[fill_[j]++] = ai[e];
          i_[fill_[ai[e]]++] = j;
        }
    }
  }

  std::vector<int> p_, i_, fill_;     // the symmetric pattern
  std::vector<int> node_, first_;     // each column's supervariable, each supervariable's first column
  std::vector<int> mark_;
  std::vector<int> colPtr_, rowIdx_;  // the supervariables' graph
};

/// A kept ordering is used while its factor has at most this much more fill per entry of the matrix than
/// the fresh ordering it came from had.
constexpr double kKeptOrderingFill = 1.05;

/// The fill-reducing ordering kept from one symbolic analysis to the next (SolverSettings::reuseOrdering).
/// From step to step a contact pattern changes by a few pairs, and the ordering of the last pattern is
/// nearly as good for the next one: cholmod_analyze_p with it as the given permutation computes only the
/// elimination tree, the column counts and the supernodes (AMD and METIS took 0.2 s of a 26,000-disc step's
/// 2.5 s). The fill of the kept ordering is checked against kKeptOrderingFill times the fill per entry of the
/// fresh ordering it came from; beyond it, or for another number of unknowns, the ordering is computed
/// afresh (chooseOrdering).
class OrderingMemory {
 public:
  /// The supernodal or simplicial analysis (as `c` asks) of the symmetric matrix `a` (stype 1 or -1).
  cholmod_factor* analyse(cholmod_sparse& a, cholmod_common& c, Ordering ordering, bool reuse) {
    const double entries = static_cast<double>(cholmod_nnz(&a, &c));
    if (reuse && perm_.size() == a.nrow && a.nrow > 0) {
      cholmod_factor* f = analyseKept(a, c);
      if (f != nullptr) return f;
    }
    lastKept_ = false;
    cholmod_factor* f = nullptr;
    if (supervariables_.order(a, c, ordering, perm_)) {
      c.nmethods = 1;
      c.method[0].ordering = CHOLMOD_GIVEN;
      f = cholmod_analyze_p(&a, perm_.data(), nullptr, 0, &c);
    } else {
      chooseOrdering(c, ordering, static_cast<int>(a.nrow));
      f = cholmod_analyze(&a, &c);
    }
    if (f == nullptr) return nullptr;
    keep(f);
    fillPerEntry_ = c.lnz / std::max(entries, 1.0);
    return f;
  }
  /// As analyse(), for a caller that expands a supervariables' factor itself (Multifrontal.cpp): a kept
  /// ordering (reuse) is analysed on the columns as there (`compressed` false); a fresh one is the supernodal
  /// analysis of the supervariables' graph (SupervariableOrdering::analyseCompressed, `first` set, `compressed`
  /// true), its ordering expanded to the columns and its fill counted on them for the next kept ordering's
  /// check. A pattern whose columns do not merge is analysed as by analyse().
  cholmod_factor* analyseMerged(cholmod_sparse& a, cholmod_common& c, Ordering ordering, bool reuse,
                                std::vector<int>& first, bool& compressed) {
    compressed = false;
    if (reuse && perm_.size() == a.nrow && a.nrow > 0) {
      cholmod_factor* f = analyseKept(a, c);
      if (f != nullptr) return f;
    }
    lastKept_ = false;
    cholmod_factor* f = supervariables_.analyseCompressed(a, c, ordering, first);
    if (f == nullptr) return analyse(a, c, ordering, false);
    compressed = true;
    const auto* order = static_cast<const int*>(f->Perm);
    const auto* count = static_cast<const int*>(f->ColCount);
    expandToColumns(order, static_cast<int>(f->n), first, perm_);
    double lnz = 0.0;  // a node column of count k (itself included) and width w: w (k - 1) w + w (w + 1) / 2
    for (size_t k = 0; k < f->n; ++k) {
      const int w = first[order[k] + 1] - first[order[k]];
      lnz += static_cast<double>(w) * (count[k] - 1) * w + 0.5 * w * (w + 1.0);
    }
    fillPerEntry_ = lnz / std::max(static_cast<double>(cholmod_nnz(&a, &c)), 1.0);
    return f;
  }
  /// The last analysis took the kept ordering.
  bool lastKept() const { return lastKept_; }
  /// The columns' ordering of the last analysis (analyseMerged: the supervariables' expanded).
  const std::vector<int>& permutation() const { return perm_; }

 private:
  // The analysis of `a` on the kept ordering, or nullptr when its fill per entry exceeds kKeptOrderingFill
  // times the fresh ordering's it came from.
  cholmod_factor* analyseKept(cholmod_sparse& a, cholmod_common& c) {
    const double entries = static_cast<double>(cholmod_nnz(&a, &c));
    c.nmethods = 1;
    c.method[0].ordering = CHOLMOD_GIVEN;
    cholmod_factor* f = cholmod_analyze_p(&a, perm_.data(), nullptr, 0, &c);
    if (f != nullptr && c.lnz <= kKeptOrderingFill * fillPerEntry_ * entries) {
      keep(f);
      lastKept_ = true;
      return f;
    }
    cholmod_free_factor(&f, &c);
    return nullptr;
  }
  void keep(const cholmod_factor* f) {
    const auto* perm = static_cast<const int*>(f->Perm);
    perm_.assign(perm, perm + f->n);
  }
  std::vector<int> perm_;
  SupervariableOrdering supervariables_;
  double fillPerEntry_ = 0.0;
  bool lastKept_ = false;
};

}  // namespace gcd::cholmod_settings
