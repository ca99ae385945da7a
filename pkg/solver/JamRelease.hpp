// Releasing a jammed contact of a force-form step (docs/formulation.md, "Coulomb friction: what converges").
//
// A non-associated step that stalls (or ends almost solved) is, measured on the stored programs that stall,
// well centred everywhere but at one or a few contacts: one complementarity pair collapses to the boundary
// (its product z_r kappa_r 10^-6 of the mean while the next is 0.14) while its Newton direction grows, and the
// step to the boundary collapses for every row. The contact is jammed between two modes (a disc squeezed
// between two others: sliding backwards at one contact, sticking at 0.99 of the cone at the other). A
// softer tangential spring at that contact alone, the same step re-solved, lets the interior point through:
// the 26,000-disc settled packing with nu = 0 (gcd-bench --dilation 0), stalled at 8.4e-4 after 20 iterations
// as one step (2.0e-5 after 205 iterations in four substeps), is solved to 7.7e-7 in 30 more with the spring
// of its one jammed contact (of 70,000) three times softer; twice as soft is enough, 1.1 times or stiffer is
// not.
//
// The spring is the model's own (StepSettings::tangentialCompliance, R_t = eps_t W_tt): only its stiffness at
// the jammed contacts changes, for that step, and its elastic slip there is recoverable as everywhere.
#pragma once

#include "solver/InteriorPointSolver.hpp"
#include "solver/LcpProblem.hpp"

#include <Eigen/Core>

namespace gcd {

/// A pair (or a cone) whose complementarity product is below this fraction of the mean is jammed.
constexpr double kJammedProduct = 1e-3;
/// Each round multiplies the compliance of the jammed contacts by this.
constexpr double kJamSoftening = 3.0;
/// At most this fraction of the blocks (and at least kJamMinimum) may be softened in one round: a stalled
/// step with more jammed contacts is not a local jam, and is left to the step splitting.
constexpr double kJamFraction = 0.01;
constexpr int kJamMinimum = 10;

/// The blocks of `pb` with a compliance (the spring) and a jammed pair or cone at `sol`.
std::vector<int> jammedBlocks(const LcpProblem& pb, const LcpSolution& sol);

/// Multiplies the compliance of block b's springy force components by `factor`, and their kinematic offsets
/// with it: c_k + springOffset_k (the rigid offset) and springOffset_k / compliance_k (q_prev) are kept, so the
/// elastic slip stays R (q - q_prev).
void softenSpring(LcpProblem& pb, Eigen::VectorXd& springOffset, int block, double factor);

/// Solves `pb`; while the solve fails (Stalled or MaxIterations: above the acceptable tolerance), for at most
/// `rounds` rounds,
/// softens the springs of the jammed contacts (compliance times kJamSoftening, and the offset of the
/// elastic reference with it: `springOffset`, per force component R q_prev in scaled units, the part of pb.c
/// that the spring subtracted) and solves again. A round is kept when it solves the step (Solved or
/// AlmostSolved) or lowers the residual, otherwise the program and the solution are restored and the rounds
/// end. Returns the kept
/// solve's statistics with the cost of every solve, softenedContacts counting the contacts softened in the
/// kept rounds.
/// With `almostSolvedToo` an AlmostSolved solve is released the same way (the step driver's last level:
/// StepSettings::releaseJams).
SolveInfo solveReleasingJams(InteriorPointSolver& solver, LcpProblem& pb, Eigen::VectorXd& springOffset,
                             LcpSolution& sol, int rounds, bool almostSolvedToo = false);

}  // namespace gcd
