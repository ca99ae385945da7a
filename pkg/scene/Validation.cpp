#include "scene/Validation.hpp"

#include "InputError.hpp"

#include <cmath>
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

[[noreturn]] void fail(const std::string& who, const char* parameter, double value, const char* range) {
  std::ostringstream os;
  os.precision(17);
  os << who << ": " << parameter << " = " << value << " is outside its allowed range " << range;
  throw InputError(os.str());
}

void requireFinite(const std::string& who, const char* parameter, double value) {
  if (!std::isfinite(value)) fail(who, parameter, value, "(finite values)");
}

void requireFinite(const std::string& who, const char* parameter, const Vec2& v) {
  for (int k = 0; k < 2; ++k)
    if (!std::isfinite(v[k])) {
      std::ostringstream os;
      os << parameter << "[" << k << "]";
      fail(who, os.str().c_str(), v[k], "(finite values)");
    }
}

void requireFrictionAngle(const std::string& who, double phi) {
  if (!(phi >= 0.0 && phi < kPi / 2)) fail(who, "frictionAngle", phi, "[0, pi/2)");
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
  if (!(s.contacts.minGap >= 0 && std::isfinite(s.contacts.minGap)))
    fail(who, "contacts.minGap", s.contacts.minGap, "[0, inf)");
  if (!(s.contacts.verifyRounds >= 0)) fail(who, "contacts.verifyRounds", s.contacts.verifyRounds, "[0, inf)");
  if (!(s.contacts.verifyOverlap >= 0 && std::isfinite(s.contacts.verifyOverlap)))
    fail(who, "contacts.verifyOverlap", s.contacts.verifyOverlap, "[0, inf)");
  if (!std::isfinite(s.dilation))
    fail(who, "dilation", s.dilation, "[0, inf) for non-associated sliding, or negative for associated sliding");
  if (!(s.staticRegularization >= 0 && s.staticRegularization <= 1e-2))
    fail(who, "staticRegularization", s.staticRegularization, "[0, 1e-2]");
  if (!(s.mechanismBound > 0)) fail(who, "mechanismBound", s.mechanismBound, "(0, inf)");
  if (!(s.maxSplits >= 0 && s.maxSplits <= 10)) fail(who, "maxSplits", s.maxSplits, "[0, 10]");
  validate(s.solver);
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
    if (d.blocked > kDofAll) fail(who, "blocked", d.blocked, "[0, 7] (bits x=1, y=2, rotation=4)");
  }
  for (int w = 0; w < static_cast<int>(scene.walls.size()); ++w) {
    const Wall& wall = scene.walls[w];
    const std::string who = wallName(scene, w);
    requireFinite(who, "point", wall.point);
    requireFinite(who, "normal", wall.normal);
    requireFinite(who, "vel", wall.vel);
    const double len = wall.normal.norm();
    if (!(len > 0)) fail(who, "|normal|", len, "(0, inf)");
    requireFrictionAngle(who, wall.frictionAngle);
    requireFinite(who, "force", wall.force);
    if (!(std::isfinite(wall.mass) && wall.mass >= 0)) fail(who, "mass", wall.mass, "[0, inf)");
  }
}

void validateOverlaps(const Scene& scene, const std::vector<PotentialContact>& contacts) {
  for (const PotentialContact& c : contacts) {
    const Disc& a = scene.discs[c.i];
    if (c.wall >= 0) {
      if (-c.gap > a.radius) {
        std::ostringstream os;
        os.precision(17);
        os << discName(scene, c.i) << " crosses " << wallName(scene, c.wall) << " by " << -c.gap
           << ", more than its radius " << a.radius << " (allowed overlap: [0, radius])";
        throw InputError(os.str());
      }
      continue;
    }
    const Disc& b = scene.discs[c.j];
    const double rMin = std::min(a.radius, b.radius);
    if (-c.gap > rMin) {
      std::ostringstream os;
      os.precision(17);
      os << discName(scene, c.i) << " and " << discName(scene, c.j) << " overlap by " << -c.gap
         << ", more than the smaller radius " << rMin << " (allowed overlap: [0, smaller radius])";
      throw InputError(os.str());
    }
  }
}

}  // namespace gcd
