// The a-posteriori contact check (ContactSettings::verifyRounds), 2D and 3D alike: pairs that overlap in the
// configuration a solve produced, or passed through each other on the way there, but were not potential
// contacts.
#pragma once

#include "contact/GrainGeometry.hpp"

#include <algorithm>
#include <vector>

namespace gcd {

/// Appends to `contacts` every pair of `overlaps` (the touching pairs of the moved configuration: grain i
/// with grain j or wall w) that overlaps by more than `threshold` and is not in `contacts` yet, with its
/// geometry at the start of the step (the positions in `grains`, `walls`); only when `add`. Returns how
/// many were added; `maxOverlap` receives the largest overlap of the moved configuration (length units).
/// `keys`: workspace.
template <class Contact, class Grain, class Wall>
int appendMissedContacts(std::vector<Contact>& contacts, const std::vector<Contact>& overlaps,
                         const std::vector<Grain>& grains, const std::vector<Wall>& walls, double threshold, bool add,
                         std::vector<long>& keys, double& maxOverlap) {
  const long n = static_cast<long>(grains.size()), stride = n + static_cast<long>(walls.size());
  const auto key = [n, stride](const Contact& c) { return c.i * stride + (c.wall >= 0 ? n + c.wall : c.j); };
  keys.clear();
  for (const Contact& c : contacts) keys.push_back(key(c));
  std::sort(keys.begin(), keys.end());
  maxOverlap = 0.0;
  int added = 0;
  for (const Contact& c : overlaps) {
    maxOverlap = std::max(maxOverlap, -c.gap);
    if (!add || -c.gap <= threshold || std::binary_search(keys.begin(), keys.end(), key(c))) continue;
    contacts.push_back(withGeometry(c, grains, walls));  // a missed pair enters with its initial geometry
    ++added;
  }
  return added;
}

/// A reserve smaller than this share of the potential set stays in the program: it would spare the solves
/// too little for the re-solve it costs whenever a pair of it is violated. On the 1,500-disc column (paper 5.1)
/// at 100 steps the reserve would be 5-10 % of the pairs, and a pair of it (pushed by a collision within the
/// step, which the free flight does not predict) is violated on a third of the steps; at 25 steps it is three
/// quarters of the pairs.
constexpr double kReserveMinimumShare = 0.5;

/// The reserve (ContactSettings::programReach): moves every pair of `contacts` whose initial gap exceeds
/// `cutoff(pair)` (the program's criterion) to `reserve`, both in their order, when they are at least
/// kReserveMinimumShare of them; otherwise `contacts` is left as it is and `reserve` empty.
template <class Contact, class Cutoff>
void splitReserve(std::vector<Contact>& contacts, std::vector<Contact>& reserve, Cutoff cutoff) {
  reserve.clear();
  std::vector<char> out(contacts.size());
  size_t count = 0;
  for (size_t k = 0; k < contacts.size(); ++k) count += out[k] = contacts[k].gap > cutoff(contacts[k]);
  if (count == 0 || static_cast<double>(count) < kReserveMinimumShare * static_cast<double>(contacts.size())) return;
  size_t kept = 0;
  for (size_t k = 0; k < contacts.size(); ++k) {
    if (out[k])
      reserve.push_back(contacts[k]);
    else
      contacts[kept++] = contacts[k];
  }
  contacts.resize(kept);
}

/// splitReserve with the program's criterion (ContactSettings::programReach): the step's gap criterion
/// (`reach`: reachFactor, minGap; the grains' and walls' free flights) with absoluteReach replaced by
/// `programReach`; `rMean` as for the search.
template <class Contact, class Reach, class Vec>
void splitReserve(std::vector<Contact>& contacts, std::vector<Contact>& reserve, const Reach& reach,
                  const std::vector<Vec>& grainReach, const std::vector<Vec>& wallReach, double programReach,
                  double rMean) {
  const struct {
    double reachFactor, absoluteReach, minGap;
  } program{reach.reachFactor, programReach, reach.minGap};
  splitReserve(contacts, reserve, [&](const Contact& c) {
    return gapCriterion(program, rMean, grainReach[c.i], c.wall >= 0 ? wallReach[c.wall] : grainReach[c.j]);
  });
}

/// How close to violated (in units of the program's length) a reserve pair must be to join a re-solve that a
/// violated one causes: the re-solve moves the grains near the violated pairs, and their neighbours' pairs
/// with them. On the 3,000-sphere column at dt-bar = 0.16 the re-solve with only the violated pairs (14) left
/// one more violated, which cost a third solve; with those within 0.1 L (31), none.
constexpr double kReserveMargin = 0.1;

/// The reserve's pairs after a solve (when `add`): if any pair's constraint is violated by more than
/// `threshold` — `violation(pair)` (length units) is how far the pair's linearised gap after the step falls
/// short of what a pair without force must keep (nu |slip|, eq. 8 with the flow rule), or a negative number for
/// a pair the program cannot move — every pair within `margin` of violation (violation > -margin) is moved to
/// `contacts`; with `whole`, the whole reserve is (the last re-solve the check may take is then the whole
/// potential set's, and no violation can be left). Returns how many were moved.
template <class Contact, class Violation>
int appendViolatedReserve(std::vector<Contact>& contacts, std::vector<Contact>& reserve, double threshold,
                          double margin, bool add, bool whole, Violation violation) {
  if (!add) return 0;
  std::vector<double> v(reserve.size());
  bool any = false;
  for (size_t k = 0; k < reserve.size(); ++k) any = (v[k] = violation(reserve[k])) > threshold || any;
  if (!any) return 0;
  if (whole) {
    const int added = static_cast<int>(reserve.size());
    contacts.insert(contacts.end(), reserve.begin(), reserve.end());
    reserve.clear();
    return added;
  }
  int added = 0;
  size_t kept = 0;
  for (size_t k = 0; k < reserve.size(); ++k) {
    if (v[k] > -margin) {
      contacts.push_back(reserve[k]);
      ++added;
      continue;
    }
    reserve[kept++] = reserve[k];
  }
  reserve.resize(kept);
  return added;
}

/// False when no pair outside the program can have met during the step: every pair that is not a potential
/// contact has an initial gap above minGap rMean (`minGapLength`, the criterion's floor), and a pair can meet
/// only if its gap is within its relative displacement, at most twice the largest `displacement`. Then the
/// search of appendSweptOverlaps' candidates can be skipped (a settled or quasi-static packing).
template <class Vec>
bool mayMeetOutsideProgram(const std::vector<Vec>& displacement, double minGapLength) {
  double largest = 0.0;
  for (const Vec& d : displacement) largest = std::max(largest, d.norm());
  return 2.0 * largest >= minGapLength;
}

/// Appends to `out` every grain-grain pair of `candidates` (pairs of the initial configuration whose gap is
/// at most their relative displacement, the only ones that can meet during the step) that overlaps on the way:
/// the grains move along straight lines by `displacement` (the theta-method's increment), so the centres'
/// distance |a + t b| (a the initial separation, b the relative displacement) is smallest at
/// t* = clamp(-a.b / b.b, 0, 1). A pair is appended, gap = -(the largest overlap), when it comes closest
/// before the end (t* < 1: at the end the moved configuration's own search sees it) and overlaps there: a pair
/// that tunnels through another within one step and ends apart. Grain-wall pairs are closest at an end point.
template <class Contact, class Grain, class Vec>
void appendSweptOverlaps(const std::vector<Contact>& candidates, const std::vector<Grain>& grains,
                         const std::vector<Vec>& displacement, std::vector<Contact>& out) {
  for (const Contact& c : candidates) {
    if (c.wall >= 0 || c.j < 0) continue;
    const Vec a = grains[c.j].pos - grains[c.i].pos;
    const Vec b = displacement[c.j] - displacement[c.i];
    const double bb = b.squaredNorm();
    if (!(bb > 0.0)) continue;
    const double t = std::clamp(-a.dot(b) / bb, 0.0, 1.0);
    if (t >= 1.0) continue;
    const double overlap = grains[c.i].radius + grains[c.j].radius - (a + t * b).norm();
    if (overlap <= 0.0) continue;
    Contact swept = c;
    swept.gap = -overlap;
    out.push_back(swept);
  }
}

}  // namespace gcd
