#include "scene/Validation.hpp"

#include "InputError.hpp"

#include <cmath>
#include <map>
#include <sstream>

namespace gcd {
namespace {

const double kPi = 3.14159265358979323846;

std::string discName(const Scene& scene, int index) {
  std::ostringstream os;
  os << "disc " << scene.discs[index].id << " (index " << index << ")";
  return os.str();
}

std::string wallName(const Scene& scene, int index) {
  std::ostringstream os;
  os << "wall " << scene.walls[index].id << " (index " << index << ")";
  return os.str();
}

std::string sphereName(const SphereScene& scene, int index) {
  std::ostringstream os;
  os << "sphere " << scene.spheres[index].id << " (index " << index << ")";
  return os.str();
}

std::string planeName(const SphereScene& scene, int index) {
  std::ostringstream os;
  os << "wall " << scene.walls[index].id << " (index " << index << ")";
  return os.str();
}

[[noreturn]] void fail(const std::string& who, const char* parameter, double value, const char* range) {
  std::ostringstream os;
  os.precision(17);
  os << who << ": " << parameter << " = " << value << " is outside its allowed range " << range;
  throw InputError(os.str());
}

void requireFinite(const std::string& who, const char* parameter, double value) {
  if (!std::isfinite(value)) fail(who, parameter, value, "(finite values)");
}

template <int N>
void requireFinite(const std::string& who, const char* parameter, const Eigen::Matrix<double, N, 1>& v) {
  for (int k = 0; k < N; ++k)
    if (!std::isfinite(v[k])) {
      std::ostringstream os;
      os << parameter << "[" << k << "]";
      fail(who, os.str().c_str(), v[k], "(finite values)");
    }
}

void requireFrictionAngle(const std::string& who, double phi) {
  if (!(phi >= 0.0 && phi < kPi / 2)) fail(who, "frictionAngle", phi, "[0, pi/2)");
}

void requireRollingResistance(const std::string& who, double eta) {
  if (!(eta >= 0.0 && eta <= kMaxRollingResistance)) fail(who, "rollingResistance", eta, "[0, 100]");
}

// A wall's point, normal, velocity, friction, force and mass (2D and 3D alike).
template <class WallT>
void validateWall(const WallT& wall, const std::string& who) {
  requireFinite(who, "point", wall.point);
  requireFinite(who, "normal", wall.normal);
  requireFinite(who, "vel", wall.vel);
  const double len = wall.normal.norm();
  if (!(len > 0)) fail(who, "|normal|", len, "(0, inf)");
  requireFrictionAngle(who, wall.frictionAngle);
  requireRollingResistance(who, wall.rollingResistance);
  requireFinite(who, "force", wall.force);
  if (!(std::isfinite(wall.mass) && wall.mass >= 0)) fail(who, "mass", wall.mass, "[0, inf)");
}

// The overlap limits of validateOverlaps (2D and 3D alike): radius(i), name(i), wallName(w).
template <class ContactT, class Radius, class Name, class WallName>
void checkOverlaps(const std::vector<ContactT>& contacts, Radius radius, Name name, WallName wallName) {
  for (const ContactT& c : contacts) {
    if (c.wall >= 0) {
      if (-c.gap > radius(c.i)) {
        std::ostringstream os;
        os.precision(17);
        os << name(c.i) << " crosses " << wallName(c.wall) << " by " << -c.gap << ", more than its radius "
           << radius(c.i) << " (allowed overlap: [0, radius])";
        throw InputError(os.str());
      }
      continue;
    }
    const double rMin = std::min(radius(c.i), radius(c.j));
    if (-c.gap > rMin) {
      std::ostringstream os;
      os.precision(17);
      os << name(c.i) << " and " << name(c.j) << " overlap by " << -c.gap << ", more than the smaller radius "
         << rMin << " (allowed overlap: [0, smaller radius])";
      throw InputError(os.str());
    }
  }
}

}  // namespace

void validateSettings(const StepSettings& s) {
  const std::string who = "step settings";
  if (!(std::isfinite(s.dt) && s.dt > 0)) fail(who, "dt", s.dt, "(0, inf)");
  if (!(s.theta >= 0.5 && s.theta <= 1.0)) fail(who, "theta", s.theta, "[0.5, 1]");
  requireFinite(who, "gravity", s.gravity);
  if (!(s.contacts.reachFactor >= 0 && std::isfinite(s.contacts.reachFactor)))
    fail(who, "contacts.reachFactor", s.contacts.reachFactor, "[0, inf)");
  if (!(s.contacts.absoluteReach >= 0 && std::isfinite(s.contacts.absoluteReach)))
    fail(who, "contacts.absoluteReach", s.contacts.absoluteReach, "[0, inf)");
  if (!(s.contacts.programReach >= 0 && std::isfinite(s.contacts.programReach)))
    fail(who, "contacts.programReach", s.contacts.programReach, "[0, inf)");
  if (!(s.contacts.minGap >= 0 && std::isfinite(s.contacts.minGap)))
    fail(who, "contacts.minGap", s.contacts.minGap, "[0, inf)");
  if (!(s.contacts.verifyRounds >= 0)) fail(who, "contacts.verifyRounds", s.contacts.verifyRounds, "[0, inf)");
  if (!(s.contacts.maxPairsPerGrain >= 1))
    fail(who, "contacts.maxPairsPerGrain", s.contacts.maxPairsPerGrain, "[1, inf)");
  if (!(s.contacts.verifyOverlap >= 0 && std::isfinite(s.contacts.verifyOverlap)))
    fail(who, "contacts.verifyOverlap", s.contacts.verifyOverlap, "[0, inf)");
  if (!std::isfinite(s.dilation))
    fail(who, "dilation", s.dilation, "[0, inf) for non-associated sliding, or negative for associated sliding");
  if (!(s.tangentialCompliance >= 0 && s.tangentialCompliance <= 10))
    fail(who, "tangentialCompliance", s.tangentialCompliance, "[0, 10]");
  if (!(s.loadLengthFactor >= 0 && s.loadLengthFactor <= 1e6))
    fail(who, "loadLengthFactor", s.loadLengthFactor, "[0, 1e6]");
  if (!(s.staticRegularization >= 0 && s.staticRegularization <= 1e-2))
    fail(who, "staticRegularization", s.staticRegularization, "[0, 1e-2]");
  if (!(s.mechanismBound > 0)) fail(who, "mechanismBound", s.mechanismBound, "(0, inf)");
  if (!(s.maxSplits >= 0 && s.maxSplits <= 10)) fail(who, "maxSplits", s.maxSplits, "[0, 10]");
  if (!(s.splitAlmostSolved >= 0 && s.splitAlmostSolved <= 10))
    fail(who, "splitAlmostSolved", s.splitAlmostSolved, "[0, 10]");
  if (!(s.halvesAfterSplit >= 0 && s.halvesAfterSplit <= 1000))
    fail(who, "halvesAfterSplit", s.halvesAfterSplit, "[0, 1000]");
  if (!(s.releaseJams >= 0 && s.releaseJams <= 10)) fail(who, "releaseJams", s.releaseJams, "[0, 10]");
  validate(s.solver);
}

namespace {

// Distinct ids among `count` bodies of one kind (the tangential spring's pair keys).
template <class Id, class Name>
void requireUniqueIds(const char* kind, int count, Id id, Name name) {
  std::map<int, int> seen;
  for (int i = 0; i < count; ++i) {
    const auto [it, fresh] = seen.emplace(id(i), i);
    if (!fresh)
      throw InputError(name(it->second) + " and " + name(i) + " share the " + kind +
                       " id: the tangential spring (tangentialCompliance > 0) keys each contact by its bodies' "
                       "ids; give every " + kind + " its own id, or set tangentialCompliance = 0");
  }
}

}  // namespace

void validateUniqueIds(const Scene& scene) {
  requireUniqueIds("disc", static_cast<int>(scene.discs.size()), [&](int i) { return scene.discs[i].id; },
                   [&](int i) { return discName(scene, i); });
  requireUniqueIds("wall", static_cast<int>(scene.walls.size()), [&](int i) { return scene.walls[i].id; },
                   [&](int i) { return wallName(scene, i); });
}

void validateUniqueIds(const SphereScene& scene) {
  requireUniqueIds("sphere", static_cast<int>(scene.spheres.size()), [&](int i) { return scene.spheres[i].id; },
                   [&](int i) { return sphereName(scene, i); });
  requireUniqueIds("wall", static_cast<int>(scene.walls.size()), [&](int i) { return scene.walls[i].id; },
                   [&](int i) { return planeName(scene, i); });
}

void validateScene(const Scene& scene) {
  for (int i = 0; i < static_cast<int>(scene.discs.size()); ++i) {
    const Disc& d = scene.discs[i];
    const std::string who = discName(scene, i);
    requireFinite(who, "pos", d.pos);
    requireFinite(who, "angle", d.angle);
    requireFinite(who, "vel", d.vel);
    requireFinite(who, "angVel", d.angVel);
    requireFinite(who, "force", d.force);
    requireFinite(who, "torque", d.torque);
    if (!(std::isfinite(d.radius) && d.radius > 0)) fail(who, "radius", d.radius, "(0, inf)");
    if (!(std::isfinite(d.mass) && d.mass > 0)) fail(who, "mass", d.mass, "(0, inf)");
    if (!(std::isfinite(d.inertia) && d.inertia > 0)) fail(who, "inertia", d.inertia, "(0, inf)");
    requireFrictionAngle(who, d.frictionAngle);
    requireRollingResistance(who, d.rollingResistance);
    if (d.blocked > kDofAll) fail(who, "blocked", d.blocked, "[0, 7] (bits x=1, y=2, rotation=4)");
  }
  for (int w = 0; w < static_cast<int>(scene.walls.size()); ++w) validateWall(scene.walls[w], wallName(scene, w));
}

void validateOverlaps(const Scene& scene, const std::vector<PotentialContact>& contacts) {
  checkOverlaps(
      contacts, [&](int i) { return scene.discs[i].radius; }, [&](int i) { return discName(scene, i); },
      [&](int w) { return wallName(scene, w); });
}

void validateScene(const SphereScene& scene) {
  for (int i = 0; i < static_cast<int>(scene.spheres.size()); ++i) {
    const Sphere& sp = scene.spheres[i];
    const std::string who = sphereName(scene, i);
    requireFinite(who, "pos", sp.pos);
    requireFinite(who, "ori", sp.ori.coeffs());
    if (!(std::abs(sp.ori.norm() - 1.0) < 1e-6)) fail(who, "|ori|", sp.ori.norm(), "1 +- 1e-6 (a unit quaternion)");
    requireFinite(who, "vel", sp.vel);
    requireFinite(who, "angVel", sp.angVel);
    requireFinite(who, "force", sp.force);
    requireFinite(who, "torque", sp.torque);
    if (!(std::isfinite(sp.radius) && sp.radius > 0)) fail(who, "radius", sp.radius, "(0, inf)");
    if (!(std::isfinite(sp.mass) && sp.mass > 0)) fail(who, "mass", sp.mass, "(0, inf)");
    if (!(std::isfinite(sp.inertia) && sp.inertia > 0)) fail(who, "inertia", sp.inertia, "(0, inf)");
    requireFrictionAngle(who, sp.frictionAngle);
    requireRollingResistance(who, sp.rollingResistance);
    if (sp.blocked > kSphereDofAll)
      fail(who, "blocked", sp.blocked, "[0, 63] (bits x=1, y=2, z=4, rotations about x, y, z = 8, 16, 32)");
  }
  for (int w = 0; w < static_cast<int>(scene.walls.size()); ++w) validateWall(scene.walls[w], planeName(scene, w));
}

void validateOverlaps(const SphereScene& scene, const std::vector<SphereContact>& contacts) {
  checkOverlaps(
      contacts, [&](int i) { return scene.spheres[i].radius; }, [&](int i) { return sphereName(scene, i); },
      [&](int w) { return planeName(scene, w); });
}

}  // namespace gcd
