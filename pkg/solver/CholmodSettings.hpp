// CHOLMOD settings shared by CHOLMOD's Cholesky (CholmodSolver.cpp) and gcd's multifrontal factorisations
// (Multifrontal.cpp), which both take CHOLMOD's supernodal analysis. Included by those two sources only (it
// needs cholmod.h).
#pragma once

#include "solver/SolverSettings.hpp"

#include <cholmod.h>

#include <algorithm>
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
      c.nmethods = 1;
      c.method[0].ordering = CHOLMOD_GIVEN;
      cholmod_factor* f = cholmod_analyze_p(&a, perm_.data(), nullptr, 0, &c);
      if (f != nullptr && c.lnz <= kKeptOrderingFill * fillPerEntry_ * entries) {
        keep(f);
        lastKept_ = true;
        return f;
      }
      cholmod_free_factor(&f, &c);
    }
    lastKept_ = false;
    chooseOrdering(c, ordering, static_cast<int>(a.nrow));
    cholmod_factor* f = cholmod_analyze(&a, &c);
    if (f == nullptr) return nullptr;
    keep(f);
    fillPerEntry_ = c.lnz / std::max(entries, 1.0);
    return f;
  }
  /// The last analysis took the kept ordering.
  bool lastKept() const { return lastKept_; }

 private:
  void keep(const cholmod_factor* f) {
    const auto* perm = static_cast<const int*>(f->Perm);
    perm_.assign(perm, perm + f->n);
  }
  std::vector<int> perm_;
  double fillPerEntry_ = 0.0;
  bool lastKept_ = false;
};

}  // namespace gcd::cholmod_settings
