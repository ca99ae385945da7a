// Bad input is rejected with an exception naming the body, the parameter and its allowed range.
#include "TestScenes.hpp"

#include "InputError.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>

namespace gcd::test {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

Scene twoDiscs() {
  Scene scene;
  scene.discs.push_back(makeDisc(7, Vec2(0, 1), 1.0));
  scene.discs.push_back(makeDisc(42, Vec2(3, 1), 1.0));
  scene.walls.push_back(makeWall(99, Vec2(0, 0), Vec2(0, 1)));
  return scene;
}

StepSettings basic() {
  StepSettings s;
  s.dt = 0.01;
  return s;
}

// Runs a step and returns the InputError message ("" if none was thrown).
std::string errorOf(const Scene& scene, const StepSettings& s = basic()) {
  try {
    ContactDynamics dyn(s);
    dyn.step(scene);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

void expectMentions(const std::string& message, std::initializer_list<const char*> words) {
  ASSERT_FALSE(message.empty()) << "no InputError thrown";
  for (const char* w : words) EXPECT_NE(message.find(w), std::string::npos) << "'" << w << "' not in: " << message;
}

TEST(Validation, RejectsNonFiniteValuesNamingTheDisc) {
  Scene a = twoDiscs();
  a.discs[1].pos.y() = kNaN;
  expectMentions(errorOf(a), {"disc 42", "pos[1]", "nan"});
  Scene b = twoDiscs();
  b.discs[0].vel.x() = kInf;
  expectMentions(errorOf(b), {"disc 7", "vel[0]", "inf"});
  Scene c = twoDiscs();
  c.discs[1].torque = kNaN;
  expectMentions(errorOf(c), {"disc 42", "torque"});
}

TEST(Validation, RejectsNonPositiveRadiusMassInertia) {
  Scene a = twoDiscs();
  a.discs[1].radius = 0.0;
  expectMentions(errorOf(a), {"disc 42", "radius = 0", "(0, inf)"});
  Scene b = twoDiscs();
  b.discs[0].mass = -2.0;
  expectMentions(errorOf(b), {"disc 7", "mass = -2", "(0, inf)"});
  Scene c = twoDiscs();
  c.discs[0].inertia = 0.0;
  expectMentions(errorOf(c), {"disc 7", "inertia"});
  Scene d = twoDiscs();
  d.discs[0].frictionAngle = 2.0;
  expectMentions(errorOf(d), {"disc 7", "frictionAngle", "[0, pi/2)"});
}

TEST(Validation, RejectsThetaAndTimeStepOutsideTheirRange) {
  StepSettings s = basic();
  s.theta = 0.4;
  expectMentions(errorOf(twoDiscs(), s), {"theta = 0.4", "[0.5, 1]"});
  s.theta = 1.01;
  expectMentions(errorOf(twoDiscs(), s), {"theta = 1.01"});
  s = basic();
  s.dt = 0.0;
  expectMentions(errorOf(twoDiscs(), s), {"dt = 0", "(0, inf)"});
  s.dt = -1.0;
  expectMentions(errorOf(twoDiscs(), s), {"dt = -1"});
  s = basic();
  s.solver.tolerance = 0.0;
  expectMentions(errorOf(twoDiscs(), s), {"tolerance = 0", "(0, 1)"});
}

TEST(Validation, RejectsDeepOverlapsNamingBothDiscs) {
  Scene a = twoDiscs();
  a.discs[1].pos = Vec2(0.9, 1.0);  // overlap 1.1 > radius 1
  expectMentions(errorOf(a), {"disc 7", "disc 42", "overlap by 1.1", "smaller radius"});
  Scene b = twoDiscs();
  b.discs[1].pos = Vec2(1.5, 1.0);  // overlap 0.5 <= radius: accepted
  EXPECT_EQ(errorOf(b), "");
  Scene c = twoDiscs();
  c.discs[0].pos = Vec2(0, -0.2);  // crosses the floor by 1.2
  expectMentions(errorOf(c), {"disc 7", "wall 99"});
}

TEST(Validation, RejectsBadWalls) {
  Scene a = twoDiscs();
  a.walls[0].normal = Vec2(0, 0);
  expectMentions(errorOf(a), {"wall 99", "|normal|"});
  Scene b = twoDiscs();
  b.walls[0].vel.y() = kNaN;
  expectMentions(errorOf(b), {"wall 99", "vel[1]"});
}

TEST(Validation, NothingIsComputedFromRejectedInput) {
  Scene a = twoDiscs();
  a.discs[1].mass = kNaN;
  const Scene before = a;
  EXPECT_THROW(
      {
        ContactDynamics dyn(basic());
        dyn.step(a);
      },
      InputError);
  EXPECT_EQ(a.discs[0].pos, before.discs[0].pos);
}

}  // namespace
}  // namespace gcd::test
