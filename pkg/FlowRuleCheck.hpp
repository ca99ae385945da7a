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

/// Sets result.flowRuleResidual, penetration and coneResidual from result.contacts (forces, closing, slip
/// and states already filled). `dilation` as StepSettings::dilation (negative: associated, nu = mu).
template <class Result>
void checkFlowRule(double dilation, Result& result) {
  const double L = result.lengthScale;
  double pMax = 0.0;
  for (const auto& c : result.contacts) pMax = std::max(pMax, c.p);
  for (const auto& c : result.contacts) {
    const double nu = dilation >= 0 ? std::min(dilation, c.mu) : c.mu;
    const double slip = magnitude(c.slip - c.elasticSlip);  // the plastic flow
    const double open = (c.gap - c.closing - nu * slip) / L;  // >= 0; zero where a force acts
    result.penetration = std::max(result.penetration, -open);
    if (pMax <= 0) continue;
    // Complementarity weighted by the forces (the solver's measure): a gap under a normal force, a slip
    // under a tangential force inside the cone.
    const double inside = std::max(0.0, c.mu * c.p - magnitude(c.q)) / pMax;
    result.flowRuleResidual = std::max(result.flowRuleResidual, c.p / pMax * std::abs(open) + inside * slip / L);
    result.coneResidual = std::max(result.coneResidual, (magnitude(c.q) - c.mu * c.p) / pMax);
  }
}

}  // namespace gcd
