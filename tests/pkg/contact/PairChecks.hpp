// Checks shared by the 2D and 3D potential-contact tests: a search's pairs against brute force's, with their
// geometry, and two searches' lists against each other.
#pragma once

#include <gtest/gtest.h>

#include <set>
#include <tuple>
#include <vector>

namespace gcd::test {

using PairKey = std::tuple<int, int, int>;  // (i, j, wall)

template <class Contact>
std::set<PairKey> pairKeys(const std::vector<Contact>& cs) {
  std::set<PairKey> out;
  for (const Contact& c : cs) out.emplace(c.i, c.j, c.wall);
  return out;
}

/// `found` holds exactly the pairs of `brute`, each once, every grain pair with the gap and normal of the
/// grains' positions and radii.
template <class Contact, class Grain>
void expectSamePairs(const std::vector<Contact>& found, const std::vector<Contact>& brute,
                     const std::vector<Grain>& grains) {
  const std::set<PairKey> a = pairKeys(found), b = pairKeys(brute);
  EXPECT_EQ(a.size(), found.size()) << "duplicates";
  for (const PairKey& k : b)
    EXPECT_TRUE(a.count(k)) << "missed pair (" << std::get<0>(k) << ", " << std::get<1>(k) << ", wall "
                            << std::get<2>(k) << ")";
  for (const PairKey& k : a) EXPECT_TRUE(b.count(k)) << "pair outside the criterion";
  for (const Contact& p : found) {
    if (p.wall >= 0) continue;
    const auto d = (grains[p.j].pos - grains[p.i].pos).eval();
    EXPECT_NEAR(p.gap, d.norm() - grains[p.i].radius - grains[p.j].radius, 1e-12);
    EXPECT_NEAR((p.normal - d.normalized()).norm(), 0.0, 1e-12);
  }
}

/// Two searches returned the same list, in the same order, with the same geometry bit for bit.
template <class Contact>
void expectIdenticalLists(const std::vector<Contact>& a, const std::vector<Contact>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t c = 0; c < a.size(); ++c) {
    EXPECT_TRUE(a[c].i == b[c].i && a[c].j == b[c].j && a[c].wall == b[c].wall) << c;
    EXPECT_EQ(a[c].gap, b[c].gap);
    EXPECT_EQ(a[c].normal, b[c].normal);
  }
}

}  // namespace gcd::test
