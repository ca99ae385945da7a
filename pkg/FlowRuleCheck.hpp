// The sliding rule checked contact by contact on a step's answer (StepResult::flowRuleResidual and its
// companions; docs/formulation.md, "Checking a step"), for the 2D and the 3D contacts alike.
#pragma once

#include "StepResult.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>

namespace gcd {

inline double magnitude(double v) { return std::abs(v); }
template <class Derived>
double magnitude(const Eigen::MatrixBase<Derived>& v) {
  return v.norm();
}
inline double dot(double a, double b) { return a * b; }
template <class A, class B>
double dot(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  return a.dot(b);
}
/// |a x b|: how far two tangential vectors are from parallel, linear in the angle (zero for 2D scalars).
inline double crossMagnitude(double, double) { return 0.0; }
template <class A, class B>
double crossMagnitude(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  return a.cross(b).norm();
}

/// Sets result.flowRuleResidual, penetration and coneResidual from result.contacts (forces, closing, slip
/// and states already filled). `dilation` as StepSettings::dilation (negative: associated, nu = mu).
template <class Result>
void checkFlowRule(double dilation, Result& result) {
  const double L = result.lengthScale;
  double pMax = 0.0;
  for (const auto& c : result.contacts) pMax = std::max(pMax, c.p);
  for (const auto& c : result.contacts) {
    const double nu = dilation >= 0 ? std::min(dilation, c.mu) : c.mu;
    const auto plastic = c.slip - c.elasticSlip;  // the plastic flow
    const double slip = magnitude(plastic);
    const double open = (c.gap - c.closing - nu * slip) / L;  // >= 0; zero where a force acts
    result.penetration = std::max(result.penetration, -open);
    if (pMax <= 0) continue;
    // Complementarity weighted by the forces (the solver's measure): a gap under a normal force, a slip
    // under a tangential force inside the cone.
    const double inside = std::max(0.0, c.mu * c.p - magnitude(c.q)) / pMax;
    // ... a slip against the force (friction dissipates: q . slip >= 0), and in 3D a slip not along the force
    // (|q x slip|, linear in the angle between them, where q . slip is quadratic).
    const double against = (std::max(0.0, -dot(c.q, plastic)) + crossMagnitude(c.q, plastic)) / (pMax * L);
    // Rolling resistance: relative rolling only at the moment's limit, and against the moment.
    const double roll = magnitude(c.rolling);
    const double rollInside = c.rollingLimit > 0 ? std::max(0.0, c.rollingLimit * c.p - magnitude(c.m)) / pMax : 0.0;
    const double rollAgainst = (std::max(0.0, -dot(c.m, c.rolling)) + crossMagnitude(c.m, c.rolling)) / (pMax * L);
    result.flowRuleResidual = std::max(result.flowRuleResidual, c.p / pMax * std::abs(open) + inside * slip / L +
                                                                    against + rollInside * roll / L + rollAgainst);
    result.coneResidual = std::max(result.coneResidual, (magnitude(c.q) - c.mu * c.p) / pMax);
    result.coneResidual = std::max(result.coneResidual, (magnitude(c.m) - c.rollingLimit * c.p) / (pMax * L));
  }
}

}  // namespace gcd
