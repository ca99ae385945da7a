// Contact geometry written once for discs (2D) and spheres (3D): grains with `pos` and `radius`, walls
// (lines, planes) with `point` and `normal`, pairs with i, j, wall, normal and gap.
#pragma once

#include "InputError.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

namespace gcd {

/// The grains that set a step's units - the mean radius (the length scale and the contact criterion's floor)
/// and the assemblers' force scale (their mean inertia and load): those with a translation of their own
/// (`translates`, Scene.hpp / SphereScene.hpp), or all of them when none has one. A fixed or kinematic grain's
/// size and mass do not enter its step: a drum, a boulder or a large fixed obstacle would otherwise set the
/// units of the grains that move (a 1 mm disc rolling on a fixed 1 m disc was stopped dead in one step: in the
/// units of the fixed disc's mass and radius its inertia fell below the solver's regularisation).
/// Calls f(grain) for each of them and returns their number.
template <class Grain, class F>
int scaleGrains(const std::vector<Grain>& grains, F&& f) {
  bool anyTranslates = false;
  for (const Grain& g : grains) anyTranslates = anyTranslates || translates(g);
  int count = 0;
  for (const Grain& g : grains)
    if (!anyTranslates || translates(g)) {
      f(g);
      ++count;
    }
  return count;
}

/// Mean radius of the grains that set the step's units (scaleGrains; 1 when there are none).
template <class Grain>
double meanRadiusOf(const std::vector<Grain>& grains) {
  double sum = 0.0;
  const int count = scaleGrains(grains, [&](const Grain& g) { sum += g.radius; });
  return count > 0 ? sum / count : 1.0;
}

/// The length unit of a step's program (StepSettings::loadLengthFactor, docs/formulation.md "Scaling"): the
/// mean radius rMean, or factor * theta dt^2 * meanForce / meanMass when that is shorter (a dynamic step in
/// which the loads move the grains by less than rMean / factor). rMean when there is no load or factor is 0.
inline double programLengthUnit(double rMean, double meanMass, double meanForce, double theta, double dt,
                                double factor) {
  if (!(factor > 0) || !(dt > 0) || !(meanForce > 0) || !(meanMass > 0)) return rMean;
  const double loadStep = factor * theta * dt * dt * meanForce / meanMass;
  return std::isfinite(loadStep) && loadStep < rMean ? loadStep : rMean;
}

/// The units of a step's program (docs/formulation.md, "Scaling"), from the grains that move (scaleGrains):
/// stepUnits (2D), sphereStepUnits (3D).
struct StepUnits {
  double meanRadius = 1.0;  ///< R
  double length = 1.0;      ///< L: R, or in a short dynamic step the loads' motion (programLengthUnit)
  double meanForce = 0.0;   ///< the mean external force of a grain, or a platen's per contact if larger
  double force = 1.0;       ///< F: the larger of the mean M-bar L and meanForce (static: meanForce; 1 if 0)
  int counted = 0;          ///< the grains the means are over
};

/// StepUnits of `grains` whose external force is load(grain) [N] (weight included), a platen's force per
/// contact `platenForce`, StepSettings' mode, theta, dt and loadLengthFactor; M-bar = M / (theta dt^2).
template <class Grain, class Load>
StepUnits stepUnitsOf(const std::vector<Grain>& grains, Load&& load, double platenForce, bool dynamic, double theta,
                      double dt, double factor) {
  StepUnits u;
  u.meanRadius = meanRadiusOf(grains);
  double meanMass = 0.0, meanForce = 0.0;
  u.counted = scaleGrains(grains, [&](const Grain& g) {  // the grains that move
    meanMass += g.mass;
    meanForce += load(g);
  });
  if (u.counted > 0) {
    meanMass /= u.counted;
    meanForce /= u.counted;
  }
  u.meanForce = std::max(meanForce, platenForce);
  u.length = dynamic ? programLengthUnit(u.meanRadius, meanMass, u.meanForce, theta, dt, factor) : u.meanRadius;
  double force = u.meanForce;
  if (dynamic) {
    const double hFactor = 1.0 / (theta * dt * dt);
    double meanMbarL = 0.0;
    scaleGrains(grains, [&](const Grain& g) { meanMbarL += g.mass * hFactor * u.length; });
    if (u.counted > 0) meanMbarL /= u.counted;
    force = std::max(meanMbarL, force);
  }
  u.force = force > 0 && std::isfinite(force) ? force : 1.0;
  return u;
}

/// The gap criterion of a pair whose members move by ui and uj over the step (PotentialContacts.hpp):
/// reachFactor |ui - uj| + absoluteReach (|ui| + |uj|) + minGap rMean.
template <class Reach, class Vec>
double gapCriterion(const Reach& reach, double rMean, const Vec& ui, const Vec& uj) {
  return reach.reachFactor * (ui - uj).norm() + reach.absoluteReach * (ui.norm() + uj.norm()) +
         reach.minGap * rMean;
}

/// The grain-grain pairs a search of `grains` grains may return (ContactSettings::maxPairsPerGrain).
inline long pairLimit(int grains, int maxPairsPerGrain) {
  return static_cast<long>(grains) * maxPairsPerGrain;
}

/// The InputError of a search that found more than pairLimit pairs: it names the grain of the longest free
/// flight (`reach`, per grain), in mean radii, and the setting. `kind`: "disc" or "sphere".
template <class Grain, class Vec>
[[noreturn]] void throwTooManyPairs(const char* kind, const std::vector<Grain>& grains, const std::vector<Vec>& reach,
                                    double rMean, int maxPairsPerGrain) {
  size_t fastest = 0;
  for (size_t i = 1; i < reach.size(); ++i)
    if (reach[i].norm() > reach[fastest].norm()) fastest = i;
  std::ostringstream os;
  os.precision(3);
  os << "the time step is too long for this scene: more than " << maxPairsPerGrain << " potential contacts per "
     << kind << " (" << pairLimit(static_cast<int>(grains.size()), maxPairsPerGrain) << " for these "
     << grains.size() << " " << kind << "s; contacts.maxPairsPerGrain = " << maxPairsPerGrain
     << ", allowed range [1, inf)) lie within the " << kind << "s' free flight over one step; the longest, of "
     << kind << " " << grains[fastest].id << " (index " << fastest << "), is " << reach[fastest].norm() / rMean
     << " mean radii. Shorten the time step (dt), or raise maxPairsPerGrain";
  throw InputError(os.str());
}

/// `pair` (grain i with grain j or wall w) with its normal and gap recomputed from the positions in
/// `grains` and `walls` (coincident centres: the normal is the first axis).
template <class Contact, class Grain, class Wall>
Contact withGeometry(Contact pair, const std::vector<Grain>& grains, const std::vector<Wall>& walls) {
  const Grain& a = grains[pair.i];
  if (pair.wall >= 0) {
    const Wall& w = walls[pair.wall];
    pair.normal = w.normal.normalized();
    pair.gap = pair.normal.dot(a.pos - w.point) - a.radius;
  } else {
    const decltype(a.pos) d = grains[pair.j].pos - a.pos;
    const double dist = d.norm();
    pair.normal = dist > 0 ? decltype(a.pos)(d / dist) : decltype(a.pos)::UnitX();
    pair.gap = dist - a.radius - grains[pair.j].radius;
  }
  return pair;
}

/// The grain-grain pair (i, j) with its geometry.
template <class Contact, class Grain, class Wall>
Contact grainPair(int i, int j, const std::vector<Grain>& grains, const std::vector<Wall>& walls) {
  Contact c;
  c.i = i;
  c.j = j;
  c.wall = -1;
  return withGeometry(c, grains, walls);
}

/// Appends a grain-wall pair (normal, gap) for every grain whose gap to a wall is at most cutoff(i, w).
template <class Contact, class Grain, class Wall, class Cutoff>
void appendWallPairs(const std::vector<Grain>& grains, const std::vector<Wall>& walls, Cutoff cutoff,
                     std::vector<Contact>& out) {
  for (int w = 0; w < static_cast<int>(walls.size()); ++w) {
    const auto normal = walls[w].normal.normalized().eval();
    for (int i = 0; i < static_cast<int>(grains.size()); ++i) {
      const Grain& g = grains[i];
      const double gap = normal.dot(g.pos - walls[w].point) - g.radius;
      if (gap > cutoff(i, w)) continue;
      Contact c;
      c.i = i;
      c.wall = w;
      c.normal = normal;
      c.gap = gap;
      out.push_back(c);
    }
  }
}

}  // namespace gcd
