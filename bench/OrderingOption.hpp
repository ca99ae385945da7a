// The --ordering, --cholesky and --lu options of the benchmark tools (gcd-bench, gcd-solve): auto, amd, metis,
// nesdis; auto, multifrontal, cholmod; supernodal, klu, umfpack.
#pragma once

#include "solver/SolverSettings.hpp"

#include <optional>
#include <string>

namespace gcd::bench {

/// The ordering named `name`, or none for an unknown name.
inline std::optional<Ordering> parseOrdering(const std::string& name) {
  if (name == "auto") return Ordering::Auto;
  if (name == "amd") return Ordering::Amd;
  if (name == "metis") return Ordering::Metis;
  if (name == "nesdis") return Ordering::NestedDissection;
  return std::nullopt;
}

/// The option's name of `o`.
inline const char* orderingName(Ordering o) {
  switch (o) {
    case Ordering::Auto: return "auto";
    case Ordering::Amd: return "amd";
    case Ordering::Metis: return "metis";
    case Ordering::NestedDissection: return "nesdis";
  }
  return "?";
}

/// The conic Cholesky named `name` (auto, multifrontal, cholmod), or none for an unknown name.
inline std::optional<ConicCholesky> parseConicCholesky(const std::string& name) {
  if (name == "auto") return ConicCholesky::Auto;
  if (name == "multifrontal") return ConicCholesky::Multifrontal;
  if (name == "cholmod") return ConicCholesky::Cholmod;
  return std::nullopt;
}

/// The option's name of `c`.
inline const char* conicCholeskyName(ConicCholesky c) {
  switch (c) {
    case ConicCholesky::Auto: return "auto";
    case ConicCholesky::Multifrontal: return "multifrontal";
    case ConicCholesky::Cholmod: return "cholmod";
  }
  return "?";
}

/// The force form's LU named `name` (supernodal, klu, umfpack), or none for an unknown name.
inline std::optional<ForceFormLu> parseForceFormLu(const std::string& name) {
  if (name == "supernodal") return ForceFormLu::Supernodal;
  if (name == "klu") return ForceFormLu::Klu;
  if (name == "umfpack") return ForceFormLu::Umfpack;
  return std::nullopt;
}

/// The option's name of `lu`.
inline const char* forceFormLuName(ForceFormLu lu) {
  switch (lu) {
    case ForceFormLu::Supernodal: return "supernodal";
    case ForceFormLu::Klu: return "klu";
    case ForceFormLu::Umfpack: return "umfpack";
  }
  return "?";
}

}  // namespace gcd::bench
