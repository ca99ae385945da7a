// The --ordering, --cholesky, --lu and --pair-search options of the benchmark tools (gcd-bench, gcd-solve): each a table of
// names and values, read and written by the same three functions.
#pragma once

#include "contact/PotentialContacts.hpp"
#include "solver/SolverSettings.hpp"

#include <cstddef>
#include <optional>
#include <string>

namespace gcd::bench {

template <class E>
struct Choice {
  const char* name;
  E value;
};

inline constexpr Choice<Ordering> kOrderings[] = {
    {"auto", Ordering::Auto}, {"amd", Ordering::Amd}, {"metis", Ordering::Metis},
    {"nesdis", Ordering::NestedDissection}};
inline constexpr Choice<ConicCholesky> kConicCholeskys[] = {
    {"auto", ConicCholesky::Auto}, {"multifrontal", ConicCholesky::Multifrontal},
    {"cholmod", ConicCholesky::Cholmod}};
inline constexpr Choice<ForceFormLu> kForceFormLus[] = {
    {"supernodal", ForceFormLu::Supernodal}, {"klu", ForceFormLu::Klu}, {"umfpack", ForceFormLu::Umfpack}};
inline constexpr Choice<PairSearch> kPairSearches[] = {
    {"auto", PairSearch::Auto}, {"triangulation", PairSearch::Triangulation}, {"grid", PairSearch::Grid}};

/// The value named `name` in `table`, or none for an unknown name.
template <class E, std::size_t N>
std::optional<E> parseChoice(const Choice<E> (&table)[N], const std::string& name) {
  for (const Choice<E>& c : table)
    if (name == c.name) return c.value;
  return std::nullopt;
}

/// The name of `value` in `table`.
template <class E, std::size_t N>
const char* choiceName(const Choice<E> (&table)[N], E value) {
  for (const Choice<E>& c : table)
    if (c.value == value) return c.name;
  return "?";
}

/// The names of `table` as a sentence: "a, b or c".
template <class E, std::size_t N>
std::string choiceList(const Choice<E> (&table)[N]) {
  std::string out;
  for (std::size_t k = 0; k < N; ++k) out += std::string(k == 0 ? "" : k + 1 == N ? " or " : ", ") + table[k].name;
  return out;
}

}  // namespace gcd::bench
