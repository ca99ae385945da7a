// The --ordering option of the benchmark tools (gcd-bench, gcd-solve): auto, amd, metis, nesdis.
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

}  // namespace gcd::bench
