// Helpers shared by the 3D core tests: small scenes, settled packings, and an independent check of a step's
// optimality conditions computed from the scene and the reported contact forces only.
#pragma once

#include "SphereDynamics.hpp"
#include "StepCheck.hpp"
#include "util/Packing.hpp"
#include "util/SpherePacking.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace gcd::test {

constexpr double kPi3 = 3.14159265358979323846;

/// A solid sphere (m = density 4/3 pi r^3, J = 2/5 m r^2).
inline Sphere makeSphere(int id, const Vec3& pos, double radius, double density = 1.0, double frictionAngle = 0.5) {
  Sphere s;
  s.id = id;
  s.pos = pos;
  s.radius = radius;
  s.mass = density * 4.0 / 3.0 * kPi3 * radius * radius * radius;
  s.inertia = 0.4 * s.mass * radius * radius;
  s.frictionAngle = frictionAngle;
  return s;
}

inline Plane makePlane(int id, const Vec3& point, const Vec3& normal, double frictionAngle = 0.5) {
  Plane w;
  w.id = id;
  w.point = point;
  w.normal = normal;
  w.frictionAngle = frictionAngle;
  return w;
}

/// A settled deposit of n spheres in a box with random velocities of amplitude `speed` (so that some contacts
/// open and some slide) and spins.
inline SphereScene randomSpherePacking(int n, std::uint64_t seed, double speed, double frictionAngle = 0.5) {
  SphereDepositionSpec spec;
  spec.count = n;
  spec.width = spec.depth = std::cbrt(static_cast<double>(n)) * 2.2;
  spec.frictionAngle = frictionAngle;
  spec.seed = seed;
  SphereScene scene = depositedSphereBox(spec);
  UniformRandom rnd(seed * 7919 + 3);
  for (Sphere& s : scene.spheres) {
    for (int k = 0; k < 3; ++k) s.vel[k] = speed * (2 * rnd.next() - 1);
    for (int k = 0; k < 3; ++k) s.angVel[k] = speed * (2 * rnd.next() - 1) / s.radius;
  }
  return scene;
}

/// The dynamic 3D step of the packing tests: dt = 0.08 s, gravity -z.
inline StepSettings sphereStep() {
  StepSettings s;
  s.dt = 0.08;
  s.gravity = Vec3(0, 0, -9.81);
  return s;
}


}  // namespace gcd::test
