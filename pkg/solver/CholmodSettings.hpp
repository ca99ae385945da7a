// CHOLMOD settings shared by CHOLMOD's Cholesky (CholmodSolver.cpp) and gcd's multifrontal factorisations
// (Multifrontal.cpp), which both take CHOLMOD's supernodal analysis. Included by those two sources only (it
// needs cholmod.h).
#pragma once

#include "solver/SolverSettings.hpp"

#include <cholmod.h>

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

}  // namespace gcd::cholmod_settings
